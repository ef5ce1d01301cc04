// The model hypotheses of the diagnosis and their tools (hypotheses.hpp).
#include "vedem/diagnose/hypotheses.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <nlopt.hpp>
#include <set>

#include "vedem/calibrate/nnls.hpp"
#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"

namespace vedem::diagnose {

// ---- tools

const calibrate::FitResult& DiagnosisContext::gk_fit() const {
  if (!gk_fit_) {
    calibrate::FitOptions fg = baseline_fit;
    fg.model = "gk";
    gk_fit_ = calibrate::fit_material(*data, fg);
  }
  return *gk_fit_;
}

namespace {

bool liquid(const ExtendedModel& m) { return m.shear.has_free_dashpot(); }

// Total excess of chi2 over its expectation 2n - k.
double excess(const FitQuality& q) { return q.chi2_G + q.chi2_phase - (2.0 * q.n - q.k); }

}  // namespace

void evaluate_extension(const DiagnosisContext& cx, const Step& step, Hypothesis& h,
                        const std::vector<ExtendedModel>& starts) {
  for (const auto& s : starts) {
    ExtendedFit f = fit_extended(*cx.points, s, cx.noise, cx.options.fit_options);
    if (!h.fit || f.quality.bic < h.fit->quality.bic) h.fit = f;
  }
  if (!h.fit) return;
  h.evaluated = true;
  h.delta_bic = step.quality.bic - h.fit->quality.bic;
  const double e0 = excess(step.quality), e1 = excess(h.fit->quality);
  h.explained =
      e0 > 0 ? std::min(1.0, (e0 - std::max(0.0, e1)) / e0) : (h.delta_bic > 0 ? 1.0 : 0.0);
}

GKModel with_kelvin_elements(const GKModel& law, const std::vector<double>& taus) {
  std::vector<KelvinElement> k = law.kelvin();
  for (double tau : taus) {
    const double J = 0.05 * std::abs(law.compliance(1.0 / tau));
    k.push_back(KelvinElement{1.0 / J, tau / J});
  }
  return GKModel(law.free_spring(), law.free_dashpot(), k);
}

GKModel gk_by_bic_at_shifts(const std::vector<DataPoint>& pts, const ExtendedModel& cur,
                            const NoiseModel& noise, calibrate::ModulusKind kind) {
  std::vector<calibrate::MasterPoint> mp;
  for (const auto& p : pts)
    if (p.kind == kind) {
      const std::size_t g = static_cast<std::size_t>(p.group);
      const double bT = cur.vertical ? std::pow(10.0, cur.log10_bT[g]) : 1.0;
      double f = 1.0;
      auto it = cur.replicate_factor.find({p.rep, p.group});
      if (it != cur.replicate_factor.end()) f = it->second;
      mp.push_back({std::pow(10.0, cur.log10_aT[g]) * p.omega_rad_s, p.modulus_Pa / bT / f,
                    std::min(p.phase_deg, 90.0)});
    }
  return calibrate::select_gk(mp, 0, noise.sigma_lnG, noise.sigma_phase_rad).best.model;
}

Where where_of(const ResidualAnalysis& ra) {
  Where w;
  for (std::size_t i = 0; i < ra.frequency_bands.size(); ++i) {
    const auto& b = ra.frequency_bands[i];
    if (!b.significant) continue;
    if (i > 0 && ra.frequency_bands[i - 1].significant && !w.reduced_freq_Hz.empty())
      w.reduced_freq_Hz.back().second = b.hi;  // adjacent significant bands: one range
    else
      w.reduced_freq_Hz.push_back({b.lo, b.hi});
  }
  for (const auto& b : ra.temperature_bands)
    if (b.significant) w.T_C.push_back(b.lo);
  w.text = ra.where();
  return w;
}

std::pair<double, double> reduced_omega_range(const std::vector<DataPoint>& pts,
                                              const ExtendedModel& m) {
  double lo = 1e300, hi = 0;
  for (const auto& p : pts) {
    const double wr = std::pow(10.0, m.log10_aT[static_cast<std::size_t>(p.group)]) * p.omega_rad_s;
    lo = std::min(lo, wr);
    hi = std::max(hi, wr);
  }
  return {lo, hi};
}

namespace {

// ---- missing_retardation_modes: structured misfit in reduced-frequency bands; more Kelvin
// elements placed in those bands (or N by BIC on the grid).

// The starts: 1 .. max_added_elements elements log-spaced over [flo, fhi] (reduced Hz) in the
// shear chain (and in the axial one); for a liquid also GK with N by BIC re-spread at the current
// shifts and calibrate's GK on model-free shifts, when they are wider than the current law.
std::vector<ExtendedModel> starts_with_more_modes(const DiagnosisContext& cx, const Step& st,
                                                  double flo, double fhi) {
  const ExtendedModel& cur = st.current;
  std::vector<ExtendedModel> starts;
  for (int k = 1; k <= cx.options.max_added_elements; ++k) {
    std::vector<double> taus;
    for (int j = 0; j < k; ++j) {
      const double lf = k == 1
                            ? 0.5 * (std::log10(flo) + std::log10(fhi))
                            : std::log10(flo) + (std::log10(fhi) - std::log10(flo)) * (j + 0.5) / k;
      taus.push_back(1.0 / (2 * kPi * std::pow(10.0, lf)));
    }
    ExtendedModel s = cur;
    s.shear = with_kelvin_elements(cur.shear, taus);
    starts.push_back(s);
    if (cur.axial) {  // the separate axial chain may be the one that is too narrow
      ExtendedModel t = cur;
      t.axial = with_kelvin_elements(*cur.axial, taus);
      starts.push_back(t);
    }
  }
  if (liquid(cur) && cur.T_C.size() >= 1) {
    // N by BIC on the grid (calibrate), at the current shifts: the same law, re-spread.
    const GKModel sel = gk_by_bic_at_shifts(*cx.points, cur, cx.noise, cx.primary);
    // And GK with N by BIC on model-free shifts: the current shifts may have been bent to make up
    // for a spectrum that was too narrow.
    const calibrate::FitResult& cal_gk = cx.gk_fit();
    const std::vector<double>& temps = cx.T_C;
    if (cal_gk.model.kelvin_count() > cur.shear.kelvin_count()) {
      ExtendedModel s = cur;
      s.shear = cal_gk.model;
      const std::size_t ref = static_cast<std::size_t>(cur.ref_group);
      for (std::size_t g = 0; g < temps.size(); ++g)
        s.log10_aT[g] = temps.size() > 1 ? cal_gk.shift.log10_aT(temps[g]) -
                                               cal_gk.shift.log10_aT(temps[ref]) + cur.log10_aT[ref]
                                         : 0.0;
      starts.push_back(s);
    }
    if (sel.kelvin_count() > cur.shear.kelvin_count()) {
      ExtendedModel s = cur;
      s.shear = sel;
      starts.push_back(s);
    }
  }
  return starts;
}

std::optional<Hypothesis> test_missing_retardation_modes(const DiagnosisContext& cx,
                                                         const Step& st) {
  const ResidualAnalysis& ra = st.residuals;
  if (ra.within_noise) return std::nullopt;
  const ExtendedModel& cur = st.current;
  Hypothesis h;
  std::vector<std::pair<double, double>> bands;
  for (const auto& b : ra.frequency_bands)
    if (b.significant) bands.push_back({b.lo, b.hi});
  // Misfit beyond the noise but in no single band: spread over the whole reduced range.
  if (bands.empty() && ra.size_beyond_noise && !ra.frequency_bands.empty())
    bands.push_back({ra.frequency_bands.front().lo, ra.frequency_bands.back().hi});
  h.signature = (ra.structured || ra.size_beyond_noise) && !bands.empty();
  h.evidence = h.signature ? "misfit of one sign follows reduced frequency (runs z " +
                                 format_significant(ra.runs_z_G, 3) + " / " +
                                 format_significant(ra.runs_z_phase, 3) + ") in " + ra.where()
                           : "no reduced-frequency band with structured misfit";
  if (!h.signature) return h;
  const double flo = bands.front().first, fhi = bands.back().second;
  evaluate_extension(cx, st, h, starts_with_more_modes(cx, st, flo, fhi));
  const bool axial_grew =
      cur.axial && h.fit->model.axial->kelvin_count() > cur.axial->kelvin_count();
  const GKModel& before = axial_grew ? *cur.axial : cur.shear;
  const GKModel& after = axial_grew ? *h.fit->model.axial : h.fit->model.shear;
  const int added =
      static_cast<int>(after.kelvin_count()) - static_cast<int>(before.kelvin_count());
  h.extension = std::to_string(added) + " more Kelvin element(s) in the " +
                (axial_grew ? "axial" : "shear") + " chain (" + before.kind() +
                " N = " + std::to_string(before.kelvin_count()) + " -> " +
                std::to_string(after.kelvin_count()) + "), placed where the misfit lives (aT f " +
                format_significant(flo, 3) + "-" + format_significant(fhi, 3) + " Hz)";
  return h;
}

// ---- no_terminal_flow: the phase falls toward low frequency on the warmest sweep; the free
// dashpot dropped (solid GK).

std::optional<Hypothesis> test_no_terminal_flow(const DiagnosisContext& cx, const Step& st) {
  const ExtendedModel& cur = st.current;
  if (!(liquid(cur) && cur.shear.has_free_spring())) return std::nullopt;
  const PhysicalChecks& ck = cx.checks;
  Hypothesis h;
  h.signature = ck.plateau;
  h.evidence = "phase on the warmest sweep (" + format_significant(ck.plateau_T_C, 3) + " C) " +
               (ck.plateau_slope_deg_per_decade > 0 ? "falls" : "rises") +
               " toward low frequency by " +
               format_significant(std::abs(ck.plateau_slope_deg_per_decade), 3) +
               " deg per decade (z " + format_significant(ck.plateau_z, 3) + ")";
  if (!h.signature) return h;
  const double wlo = reduced_omega_range(*cx.points, cur).first;
  // The dashpot dropped, and the dashpot turned into a Kelvin element at the lowest reduced
  // frequency (its compliance there kept, at least 1e-3 of the law's).
  ExtendedModel a = cur, b = cur;
  a.shear = GKModel::solid(cur.shear.Em_Pa(), cur.shear.kelvin());
  const double Fm = 1.0 / cur.shear.Cm_Pa_s();
  const double J = std::max(Fm / wlo, 1e-3 * std::abs(cur.shear.compliance(wlo)));
  std::vector<KelvinElement> k = cur.shear.kelvin();
  k.push_back(KelvinElement{1.0 / J, (1.0 / wlo) / J});
  b.shear = GKModel::solid(cur.shear.Em_Pa(), k);
  evaluate_extension(cx, st, h, {a, b});
  h.extension =
      "free dashpot dropped (solid GK, N = " + std::to_string(h.fit->model.shear.kelvin_count()) +
      ", equilibrium modulus " +
      format_significant(h.fit->model.shear.equilibrium_modulus_Pa(), 3) + " Pa)";
  return h;
}

// The lowest reduced frequencies, on the warmest sweep.
Where locate_no_terminal_flow(const DiagnosisContext& cx, const Step& st, const Hypothesis&) {
  const auto [wlo, whi] = reduced_omega_range(*cx.points, st.current);
  Where w;
  w.T_C = {cx.checks.plateau_T_C};
  w.reduced_freq_Hz = {{wlo / (2 * kPi), std::min(whi, wlo * 100.0) / (2 * kPi)}};
  w.text = "lowest reduced frequencies (the warmest sweep, " +
           format_significant(cx.checks.plateau_T_C, 3) + " C)";
  return w;
}

// ---- tts_vertical_shift: isotherms disagree in phase at equal |G*| (van Gurp-Palmen); vertical
// shift factors bT, accepted only when they change monotonically with temperature and make the
// isotherms overlap.

std::optional<Hypothesis> test_tts_vertical_shift(const DiagnosisContext& cx, const Step& st) {
  const ExtendedModel& cur = st.current;
  const std::vector<double>& temps = cx.T_C;
  if (!(temps.size() >= 2 && !cur.vertical)) return std::nullopt;
  Hypothesis h;
  h.signature = !cx.checks.vgp_ok;
  h.evidence = cx.checks.vgp ? cx.checks.vgp->verdict : "one isotherm";
  if (!h.signature) return h;
  ExtendedModel s = cur;
  s.vertical = true;
  evaluate_extension(cx, st, h, {s});
  std::string b;
  for (std::size_t g = 0; g < temps.size(); ++g)
    b += (b.empty() ? "" : ", ") + format_significant(temps[g], 3) +
         " C: " + format_significant(std::pow(10.0, h.fit->model.log10_bT[g]), 3);
  h.extension = "vertical shift factors bT per temperature (" + b + ")";
  // Physical vertical shifts change smoothly with temperature (monotone, within the fit's noise)
  // and make the isotherms overlap in phase at equal |G*| / bT; factors that do neither absorb
  // something else.
  const auto& lb = h.fit->model.log10_bT;
  bool up = true, down = true;
  for (std::size_t g = 1; g < lb.size(); ++g) {
    up = up && lb[g] >= lb[g - 1] - 0.01;
    down = down && lb[g] <= lb[g - 1] + 0.01;
  }
  const calibrate::VgpCheck after =
      vgp_after_vertical(*cx.points, temps, lb, cx.checks.vgp->tolerance_deg);
  h.evidence += "; after the vertical shifts: " + after.verdict;
  if (!(up || down) || !after.acceptable) {
    h.signature = false;
    h.verdict = std::string("rejected: the fitted factors ") +
                (!(up || down) ? "do not change monotonically with temperature"
                               : "leave the isotherms apart in phase at equal " +
                                     modulus_symbol(*cx.points) + " (van Gurp-Palmen rms " +
                                     format_significant(after.worst_rms_deg, 3) + " deg)") +
                ", so they absorb another effect (BIC gain " + format_significant(h.delta_bic, 3) +
                ")";
  }
  return h;
}

// The isotherms whose vertical factor differs from 1.
Where locate_tts_vertical_shift(const DiagnosisContext& cx, const Step&, const Hypothesis& h) {
  Where w;
  double bmax = 0;
  for (std::size_t g = 0; g < cx.T_C.size(); ++g) {
    const double b = h.fit->model.log10_bT[g];
    if (std::abs(b) > 0.005) w.T_C.push_back(cx.T_C[g]);
    bmax = std::max(bmax, std::abs(b));
  }
  w.text = "isotherms away from Tref (|log10 bT| up to " + format_significant(bmax, 3) + ")";
  return w;
}

// ---- inertia: G' falls with frequency (or phase > 90 deg), or the weaker signature below;
// G*_measured = G*_material - K w^2.

// The weaker signature, before G' visibly falls: on the softest sweep (the lowest |G*| at its
// highest frequency, where K w^2 / |G*| is largest) the measured phase at the top storage_window
// frequencies lies above the current law's (the law's trend from the other isotherms), beyond the
// noise: G*_meas = G* - K w^2 lowers G' and leaves G'', so the phase rises there first. When it
// is seen: signature, evidence and signature_where set.
void weaker_inertia_signature(const DiagnosisContext& cx, const Step& st, Hypothesis& h) {
  const ResidualAnalysis& ra = st.residuals;
  std::map<double, std::pair<double, double>> top;  // T -> (highest w, |G*| there)
  for (const auto& p : *cx.points)
    if (p.kind == calibrate::ModulusKind::shear) {
      auto it = top.find(p.T_C);
      if (it == top.end() || p.omega_rad_s > it->second.first)
        top[p.T_C] = {p.omega_rad_s, p.modulus_Pa};
    }
  double Tsoft = 0, Gsoft = 1e300;
  for (const auto& [T, v] : top)
    if (v.second < Gsoft) {
      Gsoft = v.second;
      Tsoft = T;
    }
  std::set<double> ws;
  for (const auto& r : ra.points)
    if (r.kind == calibrate::ModulusKind::shear && r.T_C == Tsoft) ws.insert(r.freq_Hz);
  if (ws.empty()) return;
  auto it = ws.rbegin();
  for (int i = 1; i < cx.options.check_options.storage_window && std::next(it) != ws.rend(); ++i)
    ++it;
  const double flo = *it;
  double zs = 0, dp = 0;
  int n = 0;
  for (const auto& r : ra.points)
    if (r.kind == calibrate::ModulusKind::shear && r.T_C == Tsoft && r.freq_Hz >= flo) {
      zs += r.z_phase;
      dp += r.d_phase_deg;
      ++n;
    }
  const double z = n ? zs / std::sqrt(static_cast<double>(n)) : 0.0;
  if (!(n && z < -cx.options.residual_options.z_critical)) return;
  h.signature = true;
  h.evidence += "; but on the softest sweep (" + format_significant(Tsoft, 3) +
                " C) the phase at the top " + std::to_string(n) + " point(s) (" +
                format_significant(flo, 3) + "-" + format_significant(*ws.rbegin(), 3) +
                " Hz) lies " + format_significant(-dp / n, 3) + " deg above the law's trend (z " +
                format_significant(-z, 3) + "): G' bends before it falls";
  Where& w = h.signature_where;
  w.T_C.push_back(Tsoft);
  w.freq_Hz.push_back({flo, *ws.rbegin()});
  w.text = "the phase rises above the trend at " + format_significant(Tsoft, 3) + " C, " +
           format_significant(flo, 3) + "-" + format_significant(*ws.rbegin(), 3) +
           " Hz (the softest sweep at its highest frequencies; G' bends but does not fall)";
}

std::optional<Hypothesis> test_inertia(const DiagnosisContext& cx, const Step& st) {
  const ExtendedModel& cur = st.current;
  if (!(!cur.inertia && cx.primary == calibrate::ModulusKind::shear)) return std::nullopt;
  Hypothesis h;
  h.signature = !cx.checks.storage_ok || cx.inertia_flagged > 0;
  h.evidence = cx.checks.lines.front();
  if (!h.signature) weaker_inertia_signature(cx, st, h);
  if (!h.signature) return h;
  double kmin = 1e300;
  for (const auto& p : *cx.points)
    if (p.kind == calibrate::ModulusKind::shear)
      kmin = std::min(kmin, p.modulus_Pa / (p.omega_rad_s * p.omega_rad_s));
  std::vector<ExtendedModel> starts;
  for (double f : {0.003, 0.03, 0.3}) {
    ExtendedModel s = cur;
    s.inertia = true;
    s.inertia_Pa_s2 = f * kmin;
    starts.push_back(s);
  }
  evaluate_extension(cx, st, h, starts);
  h.extension =
      "inertia term in the measured torque, G*_measured = G*_material - K w^2, K = 2 h I / "
      "(pi R^4) = " +
      format_significant(h.fit->model.inertia_Pa_s2, 3) + " Pa s^2 (fitted)";
  return h;
}

// Where G' falls (the softest sweeps at the highest frequencies), else where the phase rose.
Where locate_inertia(const DiagnosisContext& cx, const Step&, const Hypothesis& h) {
  Where w;
  for (const auto& f : cx.checks.storage_falls) {
    w.T_C.push_back(f.T_C);
    w.freq_Hz.push_back({f.f_lo_Hz, f.f_hi_Hz});
    w.text += (w.text.empty() ? "" : "; ") + format_significant(f.T_C, 3) + " C, " +
              format_significant(f.f_lo_Hz, 3) + "-" + format_significant(f.f_hi_Hz, 3) + " Hz";
  }
  if (w.T_C.empty() && !h.signature_where.T_C.empty()) return h.signature_where;
  w.text = "G' falls at " + w.text + " (the softest sweeps at the highest frequencies)";
  return w;
}

// ---- normal_shear_mismatch: shear and axial rows whose ratio or phase difference moves with
// frequency; a separate axial chain.

std::optional<Hypothesis> test_normal_shear_mismatch(const DiagnosisContext& cx, const Step& st) {
  const ExtendedModel& cur = st.current;
  // (not beside a second mechanism: a separate axial chain has one mechanism, extended_model.hpp)
  if (!(cur.has_axial_rows && !cur.axial && !cur.second)) return std::nullopt;
  Hypothesis h;
  h.signature = cx.checks.shear_axial_vary;
  h.evidence = cx.checks.lines.back();
  if (!h.signature) return h;
  ExtendedModel s = cur;
  s.axial = cur.shear.scaled(cur.axial_ratio);
  std::vector<ExtendedModel> starts{s};
  // The axial rows' own law (N by BIC on their own model-free shifts) as a second start.
  try {
    calibrate::FitOptions fa = cx.baseline_fit;
    fa.model = "gk";
    fa.modulus = "axial";
    ExtendedModel t = cur;
    t.axial = calibrate::fit_material(*cx.data, fa).model;
    starts.push_back(t);
  } catch (const Error&) {
    // too few axial sweeps for a master curve of their own: the scaled copy only
  }
  evaluate_extension(cx, st, h, starts);
  h.extension = "separate normal (axial) and shear chains (axial " + h.fit->model.axial->kind() +
                " N = " + std::to_string(h.fit->model.axial->kelvin_count()) + ")";
  return h;
}

// ---- thermorheological_complexity: adjacent isotherms differ in shape in the van Gurp-Palmen
// plane (phase against log |G*|), which no horizontal shift (the plane ignores it) and no vertical
// shift (it slides an isotherm along log |G*|) removes; two relaxation mechanisms in series, the
// second with its own shift relative to the first.

// Per adjacent pair of isotherms: the van Gurp-Palmen rms left after the vertical offset of the
// warmer one that minimises it (a scan of +-0.6 decades in steps of 0.005) [deg].
struct ShapeMismatch {
  std::vector<std::pair<double, double>> pair_T_C;  // (cold, warm)
  std::vector<double> rms_deg;
  double worst_deg = 0.0;
};

ShapeMismatch vgp_shape_mismatch(const std::vector<DataPoint>& pts, const std::vector<double>& T,
                                 double tol) {
  ShapeMismatch s;
  for (std::size_t g = 0; g + 1 < T.size(); ++g) {
    double best = std::numeric_limits<double>::infinity();
    bool overlap = false;
    for (int i = -120; i <= 120; ++i) {
      std::vector<double> lb(T.size(), 0.0);
      for (std::size_t h = g + 1; h < T.size(); ++h) lb[h] = 0.005 * i;
      const calibrate::VgpCheck c = vgp_after_vertical(pts, T, lb, tol);
      for (const auto& pr : c.pairs)
        if (pr.T_cold_C == T[g] && pr.overlap) {
          overlap = true;
          best = std::min(best, pr.rms_deg);
        }
    }
    if (!overlap) continue;
    s.pair_T_C.push_back({T[g], T[g + 1]});
    s.rms_deg.push_back(best);
    s.worst_deg = std::max(s.worst_deg, best);
  }
  return s;
}

// The two spectra at given shifts by non-negative least squares: with the horizontal shifts
// log10_aT and the relative slope fixed (vertical shifts, inertia and replicate factors of `cur`
// kept), the shear law's compliance J_law = 1 / G_law of every shear point (G_meas = f (bT G_law -
// K w^2)) is fitted, weighted by 1 / |J_law|, as
//   J_m + sum_k J_Ak / (1 + i w_r tau_k) + sum_k J_Bk / (1 + i w_r d tau_k) + F_B / (i w_r d)
// with every compliance >= 0 on one grid of retardation times (per_decade over the reduced range
// and one decade beyond it on each side), w_r = aT w, log10 d = slope (T - T_ref) / 10.
// Zero compliances are dropped; nullopt when a mechanism is left empty.
std::optional<ExtendedModel> nnls_two_mechanism(const DiagnosisContext& cx,
                                                const ExtendedModel& cur,
                                                const std::vector<double>& log10_aT, double slope,
                                                double per_decade) {
  ExtendedModel t = cur;
  t.log10_aT = log10_aT;
  std::vector<const DataPoint*> pts;
  for (const auto& p : *cx.points)
    if (p.kind == calibrate::ModulusKind::shear) pts.push_back(&p);
  const auto [wlo, whi] = reduced_omega_range(*cx.points, t);
  const double t_lo = 0.1 / whi, t_hi = 10.0 / wlo;
  const int nt = std::max(2, static_cast<int>(std::ceil(per_decade * std::log10(t_hi / t_lo))) + 1);
  std::vector<double> tau(static_cast<std::size_t>(nt));
  for (int i = 0; i < nt; ++i)
    tau[static_cast<std::size_t>(i)] = t_lo * std::pow(t_hi / t_lo, double(i) / (nt - 1));
  const double T0 = cx.T_C[static_cast<std::size_t>(cur.ref_group)];
  const Eigen::Index rows = static_cast<Eigen::Index>(2 * pts.size()), cols = 2 * nt + 2;
  Eigen::MatrixXd A(rows, cols);
  Eigen::VectorXd b(rows);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const DataPoint& p = *pts[i];
    const std::size_t g = static_cast<std::size_t>(p.group);
    const double bT = cur.vertical ? std::pow(10.0, cur.log10_bT[g]) : 1.0;
    double f = 1.0;
    if (auto it = cur.replicate_factor.find({p.rep, p.group}); it != cur.replicate_factor.end())
      f = it->second;
    const std::complex<double> Gm = std::polar(p.modulus_Pa, p.phase_deg * kRadPerDeg);
    const double K = cur.inertia ? cur.inertia_Pa_s2 * p.omega_rad_s * p.omega_rad_s : 0.0;
    const std::complex<double> J = bT / (Gm / f + K);
    const double wt = 1.0 / std::abs(J);
    const double wr = std::pow(10.0, log10_aT[g]) * p.omega_rad_s;
    const double d = std::pow(10.0, slope * (p.T_C - T0) / 10.0);
    const Eigen::Index r = static_cast<Eigen::Index>(2 * i);
    const auto put = [&](Eigen::Index k, std::complex<double> c) {
      A(r, k) = wt * c.real();
      A(r + 1, k) = wt * c.imag();
    };
    put(0, 1.0);
    for (int k = 0; k < nt; ++k) {
      const double tk = tau[static_cast<std::size_t>(k)];
      put(1 + k, 1.0 / std::complex<double>(1.0, wr * tk));
      put(1 + nt + k, 1.0 / std::complex<double>(1.0, wr * d * tk));
    }
    put(cols - 1, 1.0 / std::complex<double>(0.0, wr * d));
    b[r] = wt * J.real();
    b[r + 1] = wt * J.imag();
  }
  const Eigen::VectorXd scale = A.colwise().norm().transpose();
  for (Eigen::Index k = 0; k < cols; ++k)
    if (scale[k] > 0) A.col(k) /= scale[k];
  Eigen::VectorXd x = calibrate::nnls(A, b).x;
  for (Eigen::Index k = 0; k < cols; ++k)
    if (scale[k] > 0) x[k] /= scale[k];
  std::vector<KelvinElement> ka, kb;
  for (int i = 0; i < nt; ++i) {
    const double Ja = x[1 + i], Jb = x[1 + nt + i], tk = tau[static_cast<std::size_t>(i)];
    if (Ja > 0) ka.push_back(KelvinElement{1.0 / Ja, tk / Ja});
    if (Jb > 0) kb.push_back(KelvinElement{1.0 / Jb, tk / Jb});
  }
  if (!(x[0] > 0) || ka.empty() || kb.empty()) return std::nullopt;
  try {
    t.shear = GKModel(1.0 / x[0], std::nullopt, ka);
    std::optional<double> Cm;
    if (x[cols - 1] > 0) Cm = 1.0 / x[cols - 1];
    t.second = GKModel(std::nullopt, Cm, kb);
  } catch (const Error&) {
    return std::nullopt;  // a compliance under- or overflowed
  }
  t.d2_T0_C = T0;
  t.d2_slope_per_10C = slope;
  return t;
}

// Neighbouring elements of a spectrum on a grid merged pairwise, (1,2), (3,4), ...: one element
// with their summed compliance at the compliance-weighted mean log retardation time (the
// non-negative least squares puts runs of neighbours on a grid; merged, the law keeps its shape
// within the grid step and has about half the parameters).
GKModel merge_neighbours(const GKModel& m) {
  std::vector<KelvinElement> k = m.kelvin(), out;
  std::sort(k.begin(), k.end(),
            [](const KelvinElement& a, const KelvinElement& b) { return a.tau_s() < b.tau_s(); });
  for (std::size_t i = 0; i < k.size(); i += 2) {
    if (i + 1 == k.size()) {
      out.push_back(k[i]);
      break;
    }
    const double Ja = 1.0 / k[i].E_Pa, Jb = 1.0 / k[i + 1].E_Pa, J = Ja + Jb;
    const double tau =
        std::exp((Ja * std::log(k[i].tau_s()) + Jb * std::log(k[i + 1].tau_s())) / J);
    out.push_back(KelvinElement{1.0 / J, tau / J});
  }
  return GKModel(m.free_spring(), m.free_dashpot(), out);
}

// Two-mechanism starts searched globally: the horizontal shifts (but the reference's) and the
// relative slope by Nelder-Mead (NLopt), each trial's spectra by nnls_two_mechanism on a grid of
// two retardation times per decade, on the chi2 of evaluate(); from the current shifts with
// slopes -0.2 and +0.2 per 10 C (steps 0.1 decade, 0.05 per 10 C; at most 600 evaluations each).
// The search is local all the same: with 400 evaluations, or on a grid of one per decade, it
// ends on TFHRC lanes 1 or 3 where the held-out temperatures reject the law
// (docs/thermorheology.md). The split starts of the
// LM fit alone end in the local minimum nearest to the one-mechanism law, whose shifts are a
// compromise between the two mechanisms'.
std::vector<ExtendedModel> two_mechanism_starts(const DiagnosisContext& cx,
                                                const ExtendedModel& cur) {
  const std::size_t G = cx.T_C.size();
  std::vector<ExtendedModel> out;
  for (double slope0 : {-0.2, 0.2}) {
    std::vector<double> x0, step;
    for (std::size_t g = 0; g < G; ++g)
      if (static_cast<int>(g) != cur.ref_group) {
        x0.push_back(cur.log10_aT[g]);
        step.push_back(0.1);
      }
    x0.push_back(slope0);
    step.push_back(0.05);
    const double per_decade = 2.0;
    const auto model_at = [&](const double* x) {
      std::vector<double> aT = cur.log10_aT;
      std::size_t j = 0;
      for (std::size_t g = 0; g < G; ++g)
        if (static_cast<int>(g) != cur.ref_group) aT[g] = x[j++];
      return nnls_two_mechanism(cx, cur, aT, x[j], per_decade);
    };
    using ModelAt = decltype(model_at);
    struct Call {
      const ModelAt* f;
      const DiagnosisContext* cx;
    } call{&model_at, &cx};
    nlopt::opt o(nlopt::LN_NELDERMEAD, static_cast<unsigned>(x0.size()));
    o.set_min_objective(
        [](unsigned, const double* x, double*, void* d) {
          const Call& c = *static_cast<Call*>(d);
          const std::optional<ExtendedModel> m = (*c.f)(x);
          if (!m) return 1e300;
          const FitQuality q = evaluate(*c.cx->points, *m, c.cx->noise);
          return q.chi2_G + q.chi2_phase;
        },
        &call);
    o.set_initial_step(step);
    o.set_maxeval(600);
    o.set_xtol_abs(1e-4);
    double f = 0.0;
    try {
      o.optimize(x0, f);
    } catch (const std::exception&) {
      // NLopt's roundoff-limited stop: x0 holds the best point found
    }
    if (auto m = model_at(x0.data())) {
      out.push_back(*m);
      ExtendedModel merged = *m;  // and the same with half the elements
      merged.shear = merge_neighbours(m->shear);
      merged.second = merge_neighbours(*m->second);
      out.push_back(merged);
    }
  }
  return out;
}

std::optional<Hypothesis> test_thermorheological_complexity(const DiagnosisContext& cx,
                                                            const Step& st) {
  const ExtendedModel& cur = st.current;
  if (!(cx.T_C.size() >= 3 && !cur.second && !cur.axial && cur.shear.has_free_spring() &&
        cur.shear.kelvin_count() >= 2 && cx.checks.vgp))
    return std::nullopt;
  Hypothesis h;
  const double tol = cx.checks.vgp->tolerance_deg;
  const ShapeMismatch sm = vgp_shape_mismatch(*cx.points, cx.T_C, tol);
  h.signature = !sm.rms_deg.empty() && sm.worst_deg > tol;
  {
    std::string pairs;
    for (std::size_t i = 0; i < sm.rms_deg.size(); ++i)
      pairs += (i ? ", " : "") + format_significant(sm.pair_T_C[i].first, 3) + "/" +
               format_significant(sm.pair_T_C[i].second, 3) + " C " +
               format_significant(sm.rms_deg[i], 3);
    h.evidence = "van Gurp-Palmen after the best vertical offset of each adjacent pair: rms " +
                 pairs + " deg (tolerance " + format_significant(tol, 3) + " deg): " +
                 (h.signature ? "the isotherms differ in shape, which no horizontal or vertical "
                                "shift removes"
                              : "a vertical offset superposes them");
  }
  if (!h.signature) return h;
  // Starts: the current law split by retardation time into a fast mechanism (free spring and the
  // faster elements) and a slow one (the slower elements and the free dashpot), the second at the
  // first's shifts (the start predicts what the current law does); the fit moves them apart.
  std::vector<KelvinElement> k = cur.shear.kelvin();
  std::sort(k.begin(), k.end(),
            [](const KelvinElement& a, const KelvinElement& b) { return a.tau_s() < b.tau_s(); });
  const std::size_t n = k.size();
  std::set<std::size_t> splits;
  for (std::size_t s : {n / 3, n / 2, (2 * n) / 3})
    if (s >= 1 && s < n) splits.insert(s);
  std::vector<ExtendedModel> starts;
  for (std::size_t s : splits) {
    ExtendedModel t = cur;
    t.shear = GKModel(cur.shear.free_spring(), std::nullopt,
                      std::vector<KelvinElement>(k.begin(), k.begin() + static_cast<long>(s)));
    t.second = GKModel(std::nullopt, cur.shear.free_dashpot(),
                       std::vector<KelvinElement>(k.begin() + static_cast<long>(s), k.end()));
    t.d2_T0_C = cx.T_C[static_cast<std::size_t>(cur.ref_group)];
    for (double slope :
         {-0.3, -0.1, 0.1, 0.3}) {  // both ways, near and far: LM finds the nearest minimum
      t.d2_slope_per_10C = slope;
      starts.push_back(t);
    }
  }
  // And the two spectra found by non-negative least squares on a grid at the current shifts,
  // for each relative slope of a scan: robust where the split starts end in a local minimum.
  for (const ExtendedModel& t : two_mechanism_starts(cx, cur)) starts.push_back(t);
  evaluate_extension(cx, st, h, starts);
  const ExtendedModel& m = h.fit->model;
  const std::string d = format_significant(m.d2_slope_per_10C, 3) + " decades per 10 C from " +
                        format_significant(m.d2_T0_C, 3) + " C";
  h.extension =
      "a second relaxation mechanism in series with its own shift relative to the "
      "first (log10 d = " +
      d + "; mechanisms of " + std::to_string(m.shear.kelvin_count()) + " and " +
      std::to_string(m.second->kelvin_count()) + " elements" +
      (m.second->has_free_dashpot() ? ", the free dashpot in the second" : "") + ")";
  return h;
}

// Every isotherm: the second mechanism moves relative to the first away from the reference.
Where locate_thermorheological_complexity(const DiagnosisContext& cx, const Step&,
                                          const Hypothesis& h) {
  Where w;
  double dmax = 0;
  for (std::size_t g = 0; g < cx.T_C.size(); ++g) {
    const double d = h.fit->model.log10_d2(static_cast<int>(g));
    if (std::abs(d) > 0.005) w.T_C.push_back(cx.T_C[g]);
    dmax = std::max(dmax, std::abs(d));
  }
  w.text = "isotherms away from Tref (the second mechanism shifted by up to " +
           format_significant(dmax, 3) + " decades relative to the first)";
  return w;
}

// ---- nonlinear_relative_shift: each mechanism with a shift function of its own. The linear law
// of the second mechanism's relative shift (log10 d = s (T - T_0) / 10 C) is one shape of many;
// two mechanisms that each follow their own WLF or Arrhenius law shift relative to each other by
// an amount that is not linear in T. Extension: one free log10 d per isotherm (0 at the
// reference), like the first mechanism's free horizontal shifts. Signature (read off that fit):
// the free relative shifts depart from the line through the reference that best fits them, by
// more than 3 of their standard errors at some isotherm, or one leaves the fitted range (the fit
// takes the second mechanism out of an isotherm's window, which no line in T does).

// The weighted line through (T_0, 0) of the free shifts (weights 1 / se^2; groups with no standard
// error or at the bound are left out), the largest |departure| / se, and where they depart.
struct LineDeparture {
  double slope_per_10C = 0.0;
  double worst_sigma = 0.0;
  double worst_T_C = 0.0;
  std::vector<double> out_of_range_T_C;  // at the bound of the fit (kFreeShiftBound)
  std::vector<double> departing_T_C;     // by more than 3 se, or at the bound
  double worst_decades = 0.0;            // the largest |departure| of any isotherm
};

// A free relative shift at the fit's bound (within 0.5 % of it): the mechanism left the window.
bool at_bound(double log10_d) {
  return std::abs(log10_d) >= 0.995 * ExtendedModel::kFreeShiftBound;
}

LineDeparture relative_shift_departure(const ExtendedFit& f) {
  const ExtendedModel& m = f.model;
  const double T0 = m.T_C[static_cast<std::size_t>(m.ref_group)];
  LineDeparture L;
  double sxx = 0.0, sxy = 0.0;
  const auto usable = [&](std::size_t g) {
    return static_cast<int>(g) != m.ref_group && f.log10_d2_se[g] > 0.0 &&
           !at_bound(m.log10_d2_free[g]);
  };
  for (std::size_t g = 0; g < m.T_C.size(); ++g) {
    if (static_cast<int>(g) != m.ref_group && at_bound(m.log10_d2_free[g]))
      L.out_of_range_T_C.push_back(m.T_C[g]);
    if (!usable(g)) continue;
    const double x = (m.T_C[g] - T0) / 10.0, w = 1.0 / (f.log10_d2_se[g] * f.log10_d2_se[g]);
    sxx += w * x * x;
    sxy += w * x * m.log10_d2_free[g];
  }
  L.slope_per_10C = sxx > 0 ? sxy / sxx : 0.0;
  for (std::size_t g = 0; g < m.T_C.size(); ++g) {
    if (static_cast<int>(g) == m.ref_group) continue;
    const double x = (m.T_C[g] - T0) / 10.0, se = f.log10_d2_se[g];
    const double dev = std::abs(m.log10_d2_free[g] - L.slope_per_10C * x);
    if (dev > 3.0 * se || at_bound(m.log10_d2_free[g])) L.departing_T_C.push_back(m.T_C[g]);
    L.worst_decades = std::max(L.worst_decades, dev);
    if (!usable(g)) continue;
    const double z = dev / se;
    if (z > L.worst_sigma) {
      L.worst_sigma = z;
      L.worst_T_C = m.T_C[g];
    }
  }
  return L;
}

std::optional<Hypothesis> test_nonlinear_relative_shift(const DiagnosisContext& cx,
                                                        const Step& st) {
  const ExtendedModel& cur = st.current;
  // G - 1 free shifts against one slope: at least four isotherms, so that three shifts test a line
  if (!(cur.second && !cur.d2_free() && cx.T_C.size() >= 4)) return std::nullopt;
  Hypothesis h;
  ExtendedModel t = cur;
  t.log10_d2_free.assign(cur.T_C.size(), 0.0);
  for (std::size_t g = 0; g < cur.T_C.size(); ++g)
    t.log10_d2_free[g] = cur.log10_d2(static_cast<int>(g));
  // From the line (starts with the warmest isotherm's second mechanism outside its window, either
  // way, end where this one does on TFHRC lanes 4 and 5).
  evaluate_extension(cx, st, h, {t});
  if (!h.fit) return std::nullopt;
  const LineDeparture L = relative_shift_departure(*h.fit);
  const ExtendedModel& m = h.fit->model;
  std::string shifts;
  for (std::size_t g = 0; g < m.T_C.size(); ++g)
    shifts += (g ? ", " : "") + format_significant(m.T_C[g], 3) + " C " +
              format_significant(m.log10_d2_free[g], 3) +
              (static_cast<int>(g) == m.ref_group
                   ? " (reference)"
                   : " +- " + format_significant(h.fit->log10_d2_se[g], 2));
  h.signature = L.worst_sigma > 3.0 || !L.out_of_range_T_C.empty();
  std::string out;
  for (double T : L.out_of_range_T_C) out += " " + format_significant(T, 3) + " C";
  h.evidence =
      "the second mechanism's free relative shifts (log10 d: " + shifts +
      ") against the best line through the reference (" + format_significant(L.slope_per_10C, 3) +
      " decades per 10 C): " +
      (L.worst_sigma > 0 ? "largest departure " + format_significant(L.worst_sigma, 3) +
                               " standard errors at " + format_significant(L.worst_T_C, 3) + " C"
                         : std::string("no departure measurable")) +
      (out.empty() ? "" : "; out of the fitted range (the mechanism leaves the window) at" + out) +
      (h.signature ? ": the relative shift is not linear in T"
                   : ": a line in T holds them (within 3 standard errors)");
  h.extension =
      "each mechanism with free shifts of its own (the second's relative shift free per "
      "isotherm instead of linear in T: " +
      std::to_string(static_cast<int>(m.T_C.size()) - 2) + " parameters more)";
  return h;
}

// The isotherms whose free relative shift departs most from the line in T.
Where locate_nonlinear_relative_shift(const DiagnosisContext&, const Step&, const Hypothesis& h) {
  const LineDeparture L = relative_shift_departure(*h.fit);
  Where w;
  w.T_C = L.departing_T_C;
  w.text = "isotherms whose relative shift departs from the line in T (by up to " +
           format_significant(L.worst_decades, 3) + " decades)";
  return w;
}

}  // namespace

const std::vector<HypothesisTest>& model_hypotheses() {
  // id, test, locate, then the flags: repeatable, widens_law, simplification, resize_shear,
  // resize_axial (hypotheses.hpp).
  static const std::vector<HypothesisTest> list{
      {"missing_retardation_modes", test_missing_retardation_modes, nullptr, true, true, false,
       false, false},
      {"no_terminal_flow", test_no_terminal_flow, locate_no_terminal_flow, false, false, true,
       false, false},
      {"tts_vertical_shift", test_tts_vertical_shift, locate_tts_vertical_shift, false, false,
       false, true, false},
      {"inertia", test_inertia, locate_inertia, false, false, false, true, false},
      {"normal_shear_mismatch", test_normal_shear_mismatch, nullptr, false, false, false, true,
       true},
      {"thermorheological_complexity", test_thermorheological_complexity,
       locate_thermorheological_complexity, false, false, false, false, false},
      {"nonlinear_relative_shift", test_nonlinear_relative_shift, locate_nonlinear_relative_shift,
       false, false, false, false, false},
  };
  return list;
}

}  // namespace vedem::diagnose
