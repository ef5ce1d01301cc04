// The model hypotheses of the diagnosis and their tools (hypotheses.hpp).
#include "vedem/diagnose/hypotheses.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <set>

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
  if (!(cur.has_axial_rows && !cur.axial)) return std::nullopt;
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
  };
  return list;
}

}  // namespace vedem::diagnose
