// The diagnosis pipeline (diagnose.hpp).
#include "vedem/diagnose/diagnose.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/timing.hpp"

namespace vedem::diagnose {

namespace {

constexpr double kLn10 = 2.302585092994046;

bool liquid(const ExtendedModel& m) { return m.shear.has_free_dashpot(); }

// Total excess of chi2 over its expectation 2n - k.
double excess(const FitQuality& q) { return q.chi2_G + q.chi2_phase - (2.0 * q.n - q.k); }

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Noise from second differences of residuals along frequency within each sweep.
NoiseModel noise_from_residuals(const std::vector<DataPoint>& pts, const ExtendedModel& m) {
  std::map<std::tuple<int, double, int>, std::vector<std::pair<double, std::pair<double, double>>>>
      sw;
  for (const auto& p : pts) {
    const auto z = m.predict(p);
    sw[{static_cast<int>(p.kind), p.T_C, p.rep}].push_back(
        {p.omega_rad_s,
         {std::log(std::abs(z) / p.modulus_Pa),
          std::atan2(z.imag(), z.real()) - p.phase_deg * kRadPerDeg}});
  }
  std::vector<double> eg, ep;
  for (auto& [k, v] : sw) {
    std::sort(v.begin(), v.end());
    for (std::size_t i = 1; i + 1 < v.size(); ++i) {
      eg.push_back(std::abs(v[i - 1].second.first - 2 * v[i].second.first + v[i + 1].second.first));
      ep.push_back(
          std::abs(v[i - 1].second.second - 2 * v[i].second.second + v[i + 1].second.second));
    }
  }
  NoiseModel n;
  n.source =
      "second differences of a GK smoother's residuals along frequency (no replicates, no stated "
      "noise)";
  n.sigma_lnG = 1.4826 * median(eg) / std::sqrt(6.0);
  n.sigma_phase_rad = 1.4826 * median(ep) / std::sqrt(6.0);
  n.dof = static_cast<int>(eg.size());
  // A floor: ln|G*| and phase readings carry at least 1e-4 relative and 1e-4 rad of rounding.
  n.sigma_lnG = std::max(n.sigma_lnG, 1e-4);
  n.sigma_phase_rad = std::max(n.sigma_phase_rad, 1e-4);
  return n;
}

// Reduced frequency range of the data under the model's shifts [rad/s].
std::pair<double, double> reduced_range(const std::vector<DataPoint>& pts, const ExtendedModel& m) {
  double lo = 1e300, hi = 0;
  for (const auto& p : pts) {
    const double wr = std::pow(10.0, m.log10_aT[static_cast<std::size_t>(p.group)]) * p.omega_rad_s;
    lo = std::min(lo, wr);
    hi = std::max(hi, wr);
  }
  return {lo, hi};
}

// A law with extra Kelvin elements at retardation times `taus`, each with a compliance that is a
// small fraction of the law's |J*| at 1/tau (the fit then sizes them).
GKModel with_elements(const GKModel& law, const std::vector<double>& taus) {
  std::vector<KelvinElement> k = law.kelvin();
  for (double tau : taus) {
    const double J = 0.05 * std::abs(law.compliance(1.0 / tau));
    k.push_back(KelvinElement{1.0 / J, tau / J});
  }
  return GKModel(law.free_spring(), law.free_dashpot(), k);
}

// GK with N by BIC (calibrate::select_gk) on the shear points reduced with the model's shifts.
GKModel reselect(const std::vector<DataPoint>& pts, const ExtendedModel& cur,
                 const NoiseModel& noise,
                 calibrate::ModulusKind kind = calibrate::ModulusKind::shear) {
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

// GK with N by BIC: the start refined, then N re-chosen on the data reduced with the refined
// shifts (the model-free shifts of a first pass carry the noise of the isotherms they were
// matched on) and refined again, while the BIC improves.
ExtendedFit fit_gk_by_bic(const std::vector<DataPoint>& pts, const ExtendedModel& start,
                          const NoiseModel& noise, const ExtendedFitOptions& fo,
                          calibrate::ModulusKind primary) {
  ExtendedFit best = fit_extended(pts, start, noise, fo);
  for (int pass = 0; pass < 2; ++pass) {
    ExtendedModel s = best.model;
    s.shear = reselect(pts, best.model, noise, primary);
    const ExtendedFit f = fit_extended(pts, s, noise, fo);
    if (f.quality.bic >= best.quality.bic) break;
    best = f;
  }
  return best;
}

struct Context {
  const std::vector<DataPoint>* pts;
  NoiseModel noise;
  DiagnoseOptions opt;
  PhysicalChecks checks;
  calibrate::ModulusKind primary;  // the kind the main (shear) law describes
};

// Adds Kelvin elements (1 .. max_added_elements, log-spaced over the reduced-frequency bands where
// significant misfit remains) to the shear and/or axial chain while the BIC improves.
ExtendedFit grow(const Context& cx, const ExtendedFit& start, bool shear, bool axial) {
  ExtendedFit best = start;
  for (int round = 0; round < 3; ++round) {
    const ResidualAnalysis ra =
        analyse_residuals(*cx.pts, best.model, cx.noise, cx.opt.residual_options);
    double flo = 0, fhi = 0;
    for (const auto& b : ra.frequency_bands)
      if (b.significant) {
        flo = flo == 0 ? b.lo : std::min(flo, b.lo);
        fhi = std::max(fhi, b.hi);
      }
    if (fhi == 0) break;  // nowhere to place an element
    std::optional<ExtendedFit> cand;
    for (int k = 1; k <= cx.opt.max_added_elements; ++k) {
      std::vector<double> taus;
      for (int j = 0; j < k; ++j) {
        const double lf = std::log10(flo) + (std::log10(fhi) - std::log10(flo)) * (j + 0.5) / k;
        taus.push_back(1.0 / (2 * kPi * std::pow(10.0, lf)));
      }
      for (int which = 0; which < 2; ++which) {
        if ((which == 0 && !shear) || (which == 1 && (!axial || !best.model.axial))) continue;
        ExtendedModel s = best.model;
        if (which == 0)
          s.shear = with_elements(best.model.shear, taus);
        else
          s.axial = with_elements(*best.model.axial, taus);
        ExtendedFit f = fit_extended(*cx.pts, s, cx.noise, cx.opt.fit_options);
        if (!cand || f.quality.bic < cand->quality.bic) cand = f;
      }
    }
    // and each chain re-spread with N by BIC on the grid at the current shifts
    for (int which = 0; which < 2; ++which) {
      if ((which == 0 && (!shear || !best.model.shear.has_free_dashpot())) ||
          (which == 1 && (!axial || !best.model.axial || !best.model.axial->has_free_dashpot())))
        continue;
      ExtendedModel s = best.model;
      if (which == 0)
        s.shear = reselect(*cx.pts, best.model, cx.noise, cx.primary);
      else
        s.axial = reselect(*cx.pts, best.model, cx.noise, calibrate::ModulusKind::axial);
      ExtendedFit f = fit_extended(*cx.pts, s, cx.noise, cx.opt.fit_options);
      if (!cand || f.quality.bic < cand->quality.bic) cand = f;
    }
    if (!cand || cand->quality.bic >= best.quality.bic) break;
    best = *cand;
  }
  return best;
}

void evaluate_candidate(const Context& cx, const Step& st, Hypothesis& h,
                        const std::vector<ExtendedModel>& starts) {
  for (const auto& s : starts) {
    ExtendedFit f = fit_extended(*cx.pts, s, cx.noise, cx.opt.fit_options);
    if (!h.fit || f.quality.bic < h.fit->quality.bic) h.fit = f;
  }
  if (!h.fit) return;
  h.evaluated = true;
  h.delta_bic = st.quality.bic - h.fit->quality.bic;
  const double e0 = excess(st.quality), e1 = excess(h.fit->quality);
  h.explained =
      e0 > 0 ? std::min(1.0, (e0 - std::max(0.0, e1)) / e0) : (h.delta_bic > 0 ? 1.0 : 0.0);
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

}  // namespace

void DiagnoseOptions::validate() const {
  if (model != "burgers" && model != "gk" && model.rfind("gk:", 0) != 0)
    throw Error("model = '" + model + "' must be burgers, gk or gk:N");
  if (noise_Gstar_pct) require_positive_finite("noise_Gstar_pct", *noise_Gstar_pct);
  if (noise_phase_deg) require_positive_finite("noise_phase_deg", *noise_phase_deg);
  if (noise_Gstar_pct.has_value() != noise_phase_deg.has_value())
    throw Error("a stated noise model needs both noise_Gstar_pct and noise_phase_deg");
  if (Tref_C) require_finite("Tref_C", *Tref_C);
  require_positive_finite("delta_bic_min", delta_bic_min);
  if (!(explained_fraction_min > 0 && explained_fraction_min <= 1))
    throw Error("explained_fraction_min = " + format_value(explained_fraction_min) +
                " must be in (0, 1]");
  if (max_steps < 1 || max_steps > 10)
    throw Error("max_steps = " + std::to_string(max_steps) + " must be in 1..10");
  if (max_added_elements < 1 || max_added_elements > 10)
    throw Error("max_added_elements = " + std::to_string(max_added_elements) + " must be in 1..10");
  residual_options.validate();
  check_options.validate();
  fit_options.validate();
}

Diagnosis diagnose(const calibrate::Dataset& data, const DiagnoseOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  opt.validate();
  Diagnosis D;
  D.model_name = opt.model;
  D.source = data.source;
  const calibrate::Dataset mat = data.select(opt.material);
  D.material = mat.points.front().material;
  std::set<int> kinds;
  for (const auto& p : mat.points) kinds.insert(static_cast<int>(p.kind));
  const calibrate::ModulusKind primary =
      kinds.count(static_cast<int>(calibrate::ModulusKind::shear)) ? calibrate::ModulusKind::shear
                                                                   : calibrate::ModulusKind::axial;
  D.modulus = kinds.size() > 1 ? "shear+axial" : calibrate::modulus_kind_name(primary);

  // ---- points, temperature groups
  std::vector<double> temps = mat.temperatures();
  int flagged = 0;
  for (const auto& m : mat.points) {
    if (m.inertia_affected) {
      ++flagged;
      continue;
    }
    DataPoint p;
    p.T_C = m.T_C;
    p.rep = m.rep;
    p.line = m.line;
    p.omega_rad_s = m.omega_rad_s;
    p.kind = m.kind;
    p.modulus_Pa = m.modulus_Pa;
    p.phase_deg = m.phase_deg;
    p.group = static_cast<int>(std::lower_bound(temps.begin(), temps.end(), m.T_C) - temps.begin());
    D.points.push_back(p);
  }
  if (flagged)
    D.notes.push_back(std::to_string(flagged) +
                      " point(s) with phase > 90 deg left out of every fit");
  const auto& pts = D.points;

  // ---- replicates (primary kind)
  calibrate::Dataset kd;
  kd.source = mat.source;
  for (const auto& m : mat.points)
    if (m.kind == primary) kd.points.push_back(m);
  D.replicates = calibrate::analyse_replicates(kd, calibrate::ReplicateOptions{});

  // ---- baseline start: calibrate's fit of the named law, replicates taken as measured
  calibrate::FitOptions fo;
  fo.material = opt.material;
  fo.model = opt.model;
  fo.Tref_C = opt.Tref_C;
  fo.shift = temps.size() > 1 ? "free" : "none";
  fo.modulus = calibrate::modulus_kind_name(primary);
  fo.replicate_options.tolerance_pct = 1e12;  // no replicate handling in the baseline
  fo.replicate_options.phase_tolerance_deg = 1e12;
  const calibrate::FitResult cal = calibrate::fit_material(data, fo);
  ExtendedModel start;
  start.shear = cal.model;
  start.T_C = temps;
  start.log10_aT.resize(temps.size());
  start.log10_bT.assign(temps.size(), 0.0);
  double best = 1e300;
  for (std::size_t g = 0; g < temps.size(); ++g) {
    start.log10_aT[g] = temps.size() > 1 ? cal.shift.log10_aT(temps[g]) : 0.0;
    if (std::abs(start.log10_aT[g]) < best) {
      best = std::abs(start.log10_aT[g]);
      start.ref_group = static_cast<int>(g);
    }
  }
  if (kinds.size() > 1) {
    start.has_axial_rows = true;
    std::vector<double> r;
    for (const auto& p : pts)
      if (p.kind == calibrate::ModulusKind::axial)
        r.push_back(p.modulus_Pa / std::abs(start.predict(DataPoint{p.T_C, p.rep, 0, p.omega_rad_s,
                                                                    calibrate::ModulusKind::shear,
                                                                    1, 1, p.group})));
    start.axial_ratio = std::max(1e-3, median(r));
  }

  // ---- noise
  if (opt.noise_Gstar_pct) {
    D.noise.sigma_lnG = std::log1p(*opt.noise_Gstar_pct / 100.0);
    D.noise.sigma_phase_rad = *opt.noise_phase_deg * kRadPerDeg;
    D.noise.source = "stated noise model";
  } else if (D.replicates.has_replicates && D.replicates.noise_dof > 0 &&
             D.replicates.sigma_log10G > 0 && D.replicates.sigma_phase_deg > 0) {
    D.noise.sigma_lnG = D.replicates.sigma_log10G * kLn10;
    D.noise.sigma_phase_rad = D.replicates.sigma_phase_deg * kRadPerDeg;
    D.noise.dof = D.replicates.noise_dof;
    D.noise.source = "replicate scatter";
  } else {
    // A flexible smoother of the data, not the baseline: GK with N by BIC (equal weights), whose
    // residuals' second differences along frequency hold the noise and little else.
    NoiseModel unit;
    unit.sigma_lnG = unit.sigma_phase_rad = 1.0;
    unit.source = "unit";
    ExtendedModel smooth = start;
    if (opt.model != "gk") {
      calibrate::FitOptions fg = fo;
      fg.model = "gk";
      smooth.shear = calibrate::fit_material(data, fg).model;
    }
    // Iterated: each estimate weights the next smoothing fit (equal weights at first), so the
    // smoother's own misfit does not stay in the estimate.
    NoiseModel w = unit;
    for (int pass = 0; pass < 4; ++pass) {
      const ExtendedFit pre = fit_gk_by_bic(pts, smooth, w, opt.fit_options, primary);
      smooth = pre.model;
      const NoiseModel next = noise_from_residuals(pts, pre.model);
      const bool settled = std::abs(next.sigma_lnG / w.sigma_lnG - 1) < 0.05 &&
                           std::abs(next.sigma_phase_rad / w.sigma_phase_rad - 1) < 0.05;
      w = next;
      if (settled) break;
    }
    D.noise = w;
  }
  {
    // The resolution floor (extended_model.hpp NoiseModel): no noise estimate falls below it.
    std::vector<double> mod, ph;
    for (const auto& p : pts) {
      mod.push_back(p.modulus_Pa);
      ph.push_back(p.phase_deg);
    }
    const auto [rg, rp] = recorded_resolution(mod, ph);
    D.noise.resolution_lnG = rg;
    D.noise.resolution_phase_rad = rp;
    D.noise.resolution_source =
        "recorded precision of the values (median rounding) or 1e3 machine epsilons, the larger";
    if (!opt.noise_Gstar_pct) {
      D.noise.sigma_lnG = std::max(D.noise.sigma_lnG, rg);
      D.noise.sigma_phase_rad = std::max(D.noise.sigma_phase_rad, rp);
    }
  }

  // ---- baseline
  D.baseline = opt.model == "gk" ? fit_gk_by_bic(pts, start, D.noise, opt.fit_options, primary)
                                 : fit_extended(pts, start, D.noise, opt.fit_options);
  D.baseline_residuals = analyse_residuals(pts, D.baseline.model, D.noise, opt.residual_options);
  D.checks = physical_checks(pts, D.noise, static_cast<int>(D.replicates.replicates.size()),
                             flagged, opt.check_options);

  Context cx{&pts, D.noise, opt, D.checks, primary};
  ExtendedModel cur = D.baseline.model;
  FitQuality curq = D.baseline.quality;
  ExtendedFit curfit = D.baseline;
  std::set<std::string> used;
  std::optional<calibrate::FitResult> cal_gk;
  bool used_modes = false;

  // ---- replicate_inconsistency, before any model is blamed
  if (!D.replicates.findings.empty()) {
    Step st;
    st.current = cur;
    st.quality = curq;
    st.residuals = analyse_residuals(pts, cur, D.noise, opt.residual_options);
    Hypothesis h;
    h.id = "replicate_inconsistency";
    h.signature = true;
    for (const auto& f : D.replicates.findings)
      h.evidence += (h.evidence.empty() ? "" : "; ") + f.text;
    ExtendedModel s = cur;
    for (const auto& c : D.replicates.comparisons)
      if (c.disagrees()) {
        const int g =
            static_cast<int>(std::lower_bound(temps.begin(), temps.end(), c.T_C) - temps.begin());
        s.replicate_factor[{c.rep, g}] = c.factor;
      }
    h.extension = "each disagreeing replicate scaled onto the reference at its temperature (" +
                  std::to_string(s.replicate_factor.size()) +
                  " factor(s)): a specimen or geometry problem, not the material";
    evaluate_candidate(cx, st, h, {s});
    h.accepted = true;  // reported first whatever the models do
    h.verdict =
        "replicates disagree beyond their scatter; BIC gain " + format_significant(h.delta_bic, 3);
    st.hypotheses.push_back(h);
    st.accepted = 0;
    Cause c;
    c.id = h.id;
    c.evidence = h.evidence;
    c.extension = h.extension;
    for (const auto& f : D.replicates.findings)
      for (double T : f.T_C) c.where.T_C.push_back(T);
    c.where.text = "replicates";
    for (const auto& f : D.replicates.findings) c.where.text += " " + std::to_string(f.rep);
    c.where.text += " against replicate " + std::to_string(D.replicates.reference_rep);
    c.score = h.delta_bic;
    c.errors_before = curq.errors;
    c.bic_before = curq.bic;
    cur = h.fit->model;
    curq = h.fit->quality;
    curfit = *h.fit;
    c.errors_after = curq.errors;
    c.bic_after = curq.bic;
    D.causes.push_back(c);
    D.steps.push_back(st);
    used.insert(h.id);
  }

  // ---- the model hypotheses
  for (int step = 0; step < opt.max_steps; ++step) {
    Step st;
    st.current = cur;
    st.quality = curq;
    st.residuals = analyse_residuals(pts, cur, D.noise, opt.residual_options);
    const ResidualAnalysis& ra = st.residuals;
    const bool within = ra.within_noise;
    const auto [wlo, whi] = reduced_range(pts, cur);
    std::optional<std::array<double, 3>> inertia_where;  // T, f_lo, f_hi of the weaker signature

    // missing_retardation_modes
    if (!within && !used.count("missing_retardation_modes")) {
      Hypothesis h;
      h.id = "missing_retardation_modes";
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
      if (h.signature) {
        const double flo = bands.front().first, fhi = bands.back().second;
        std::vector<ExtendedModel> starts;
        for (int k = 1; k <= opt.max_added_elements; ++k) {
          std::vector<double> taus;
          for (int j = 0; j < k; ++j) {
            const double lf =
                k == 1 ? 0.5 * (std::log10(flo) + std::log10(fhi))
                       : std::log10(flo) + (std::log10(fhi) - std::log10(flo)) * (j + 0.5) / k;
            taus.push_back(1.0 / (2 * kPi * std::pow(10.0, lf)));
          }
          ExtendedModel s = cur;
          s.shear = with_elements(cur.shear, taus);
          starts.push_back(s);
          if (cur.axial) {  // the separate axial chain may be the one that is too narrow
            ExtendedModel t = cur;
            t.axial = with_elements(*cur.axial, taus);
            starts.push_back(t);
          }
        }
        if (liquid(cur) && cur.T_C.size() >= 1) {
          // N by BIC on the grid (calibrate), at the current shifts: the same law, re-spread.
          const GKModel sel = reselect(pts, cur, D.noise, primary);
          // And GK with N by BIC on model-free shifts: the current shifts may have been bent to
          // make up for a spectrum that was too narrow.
          if (!cal_gk) {
            calibrate::FitOptions fg = fo;
            fg.model = "gk";
            cal_gk = calibrate::fit_material(data, fg);
          }
          if (cal_gk->model.kelvin_count() > cur.shear.kelvin_count()) {
            ExtendedModel s = cur;
            s.shear = cal_gk->model;
            for (std::size_t g = 0; g < temps.size(); ++g)
              s.log10_aT[g] =
                  temps.size() > 1
                      ? cal_gk->shift.log10_aT(temps[g]) -
                            cal_gk->shift.log10_aT(temps[static_cast<std::size_t>(cur.ref_group)]) +
                            cur.log10_aT[static_cast<std::size_t>(cur.ref_group)]
                      : 0.0;
            starts.push_back(s);
          }
          if (sel.kelvin_count() > cur.shear.kelvin_count()) {
            ExtendedModel s = cur;
            s.shear = sel;
            starts.push_back(s);
          }
        }
        evaluate_candidate(cx, st, h, starts);
        const bool axial_grew =
            cur.axial && h.fit->model.axial->kelvin_count() > cur.axial->kelvin_count();
        const GKModel& before = axial_grew ? *cur.axial : cur.shear;
        const GKModel& after = axial_grew ? *h.fit->model.axial : h.fit->model.shear;
        const int added =
            static_cast<int>(after.kelvin_count()) - static_cast<int>(before.kelvin_count());
        h.extension = std::to_string(added) + " more Kelvin element(s) in the " +
                      (axial_grew ? "axial" : "shear") + " chain (" + before.kind() +
                      " N = " + std::to_string(before.kelvin_count()) + " -> " +
                      std::to_string(after.kelvin_count()) +
                      "), placed where the misfit lives (aT f " + format_significant(flo, 3) + "-" +
                      format_significant(fhi, 3) + " Hz)";
      }
      st.hypotheses.push_back(h);
    }

    // no_terminal_flow
    if (liquid(cur) && !used.count("no_terminal_flow") && cur.shear.has_free_spring()) {
      Hypothesis h;
      h.id = "no_terminal_flow";
      h.signature = D.checks.plateau;
      h.evidence = "phase on the warmest sweep (" + format_significant(D.checks.plateau_T_C, 3) +
                   " C) " + (D.checks.plateau_slope_deg_per_decade > 0 ? "falls" : "rises") +
                   " toward low frequency by " +
                   format_significant(std::abs(D.checks.plateau_slope_deg_per_decade), 3) +
                   " deg per decade (z " + format_significant(D.checks.plateau_z, 3) + ")";
      if (h.signature) {
        ExtendedModel a = cur, b = cur;
        a.shear = GKModel::solid(cur.shear.Em_Pa(), cur.shear.kelvin());
        const double Fm = 1.0 / cur.shear.Cm_Pa_s();
        const double J = std::max(Fm / wlo, 1e-3 * std::abs(cur.shear.compliance(wlo)));
        std::vector<KelvinElement> k = cur.shear.kelvin();
        k.push_back(KelvinElement{1.0 / J, (1.0 / wlo) / J});
        b.shear = GKModel::solid(cur.shear.Em_Pa(), k);
        evaluate_candidate(cx, st, h, {a, b});
        h.extension = "free dashpot dropped (solid GK, N = " +
                      std::to_string(h.fit->model.shear.kelvin_count()) + ", equilibrium modulus " +
                      format_significant(h.fit->model.shear.equilibrium_modulus_Pa(), 3) + " Pa)";
      }
      st.hypotheses.push_back(h);
    }

    // tts_vertical_shift
    if (temps.size() >= 2 && !cur.vertical) {
      Hypothesis h;
      h.id = "tts_vertical_shift";
      h.signature = !D.checks.vgp_ok;
      h.evidence = D.checks.vgp ? D.checks.vgp->verdict : "one isotherm";
      if (h.signature) {
        ExtendedModel s = cur;
        s.vertical = true;
        evaluate_candidate(cx, st, h, {s});
        std::string b;
        for (std::size_t g = 0; g < temps.size(); ++g)
          b += (b.empty() ? "" : ", ") + format_significant(temps[g], 3) +
               " C: " + format_significant(std::pow(10.0, h.fit->model.log10_bT[g]), 3);
        h.extension = "vertical shift factors bT per temperature (" + b + ")";
        // Physical vertical shifts change smoothly with temperature (monotone, within the fit's
        // noise) and make the isotherms overlap in phase at equal |G*| / bT; factors that do
        // neither absorb something else.
        const auto& lb = h.fit->model.log10_bT;
        bool up = true, down = true;
        for (std::size_t g = 1; g < lb.size(); ++g) {
          up = up && lb[g] >= lb[g - 1] - 0.01;
          down = down && lb[g] <= lb[g - 1] + 0.01;
        }
        const calibrate::VgpCheck after =
            vgp_after_vertical(pts, temps, lb, D.checks.vgp->tolerance_deg);
        h.evidence += "; after the vertical shifts: " + after.verdict;
        if (!(up || down) || !after.acceptable) {
          h.signature = false;
          h.verdict =
              std::string("rejected: the fitted factors ") +
              (!(up || down)
                   ? "do not change monotonically with temperature"
                   : "leave the isotherms apart in phase at equal |G*| (van Gurp-Palmen rms " +
                         format_significant(after.worst_rms_deg, 3) + " deg)") +
              ", so they absorb another effect (BIC gain " + format_significant(h.delta_bic, 3) +
              ")";
        }
      }
      st.hypotheses.push_back(h);
    }

    // inertia
    if (!cur.inertia && primary == calibrate::ModulusKind::shear) {
      Hypothesis h;
      h.id = "inertia";
      h.signature = !D.checks.storage_ok || flagged > 0;
      h.evidence = D.checks.lines.front();
      // The weaker signature, before G' visibly falls: on the softest sweep (the lowest |G*| at its
      // highest frequency, where K w^2 / |G*| is largest) the measured phase at the top
      // storage_window frequencies lies above the current law's (the law's trend from the other
      // isotherms), beyond the noise: G*_meas = G* - K w^2 lowers G' and leaves G'', so the phase
      // rises there first.
      if (!h.signature) {
        std::map<double, std::pair<double, double>> top;  // T -> (highest w, |G*| there)
        for (const auto& p : pts)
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
        if (!ws.empty()) {
          auto it = ws.rbegin();
          for (int i = 1; i < opt.check_options.storage_window && std::next(it) != ws.rend(); ++i)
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
          if (n && z < -opt.residual_options.z_critical) {
            h.signature = true;
            h.evidence += "; but on the softest sweep (" + format_significant(Tsoft, 3) +
                          " C) the phase at the top " + std::to_string(n) + " point(s) (" +
                          format_significant(flo, 3) + "-" + format_significant(*ws.rbegin(), 3) +
                          " Hz) lies " + format_significant(-dp / n, 3) +
                          " deg above the law's trend (z " + format_significant(-z, 3) +
                          "): G' bends before it falls";
            inertia_where = {Tsoft, flo, *ws.rbegin()};
          }
        }
      }
      if (h.signature) {
        double kmin = 1e300;
        for (const auto& p : pts)
          if (p.kind == calibrate::ModulusKind::shear)
            kmin = std::min(kmin, p.modulus_Pa / (p.omega_rad_s * p.omega_rad_s));
        std::vector<ExtendedModel> starts;
        for (double f : {0.003, 0.03, 0.3}) {
          ExtendedModel s = cur;
          s.inertia = true;
          s.inertia_Pa_s2 = f * kmin;
          starts.push_back(s);
        }
        evaluate_candidate(cx, st, h, starts);
        h.extension =
            "inertia term in the measured torque, G*_measured = G*_material - K w^2, K = 2 h I / "
            "(pi R^4) = " +
            format_significant(h.fit->model.inertia_Pa_s2, 3) + " Pa s^2 (fitted)";
      }
      st.hypotheses.push_back(h);
    }

    // normal_shear_mismatch
    if (cur.has_axial_rows && !cur.axial) {
      Hypothesis h;
      h.id = "normal_shear_mismatch";
      h.signature = D.checks.shear_axial_vary;
      h.evidence = D.checks.lines.back();
      if (h.signature) {
        ExtendedModel s = cur;
        s.axial = cur.shear.scaled(cur.axial_ratio);
        std::vector<ExtendedModel> starts{s};
        // The axial rows' own law (N by BIC on their own model-free shifts) as a second start.
        try {
          calibrate::FitOptions fa = fo;
          fa.model = "gk";
          fa.modulus = "axial";
          ExtendedModel t = cur;
          t.axial = calibrate::fit_material(data, fa).model;
          starts.push_back(t);
        } catch (const Error&) {
          // too few axial sweeps for a master curve of their own: the scaled copy only
        }
        evaluate_candidate(cx, st, h, starts);
        h.extension = "separate normal (axial) and shear chains (axial " +
                      h.fit->model.axial->kind() +
                      " N = " + std::to_string(h.fit->model.axial->kelvin_count()) + ")";
      }
      st.hypotheses.push_back(h);
    }

    // held-out temperatures: the current law and every evaluated extension
    const bool any_evaluated =
        std::any_of(st.hypotheses.begin(), st.hypotheses.end(),
                    [](const Hypothesis& h) { return h.signature && h.evaluated; });
    if (opt.held_out_temperatures && any_evaluated && temps.size() >= 2) {
      st.cv = leave_one_isotherm_out(pts, cur, D.noise, opt.fit_options);
      for (Hypothesis& h : st.hypotheses)
        if (h.signature && h.evaluated) {
          h.cv = leave_one_isotherm_out(pts, h.fit->model, D.noise, opt.fit_options, &cur);
          if (st.cv.done && h.cv.done) h.cv_gain = st.cv.chi2 - h.cv.chi2;
        }
    }

    // choose
    int pick = -1;
    for (std::size_t i = 0; i < st.hypotheses.size(); ++i) {
      Hypothesis& h = st.hypotheses[i];
      if (!h.signature) {
        if (h.verdict.empty()) h.verdict = "not tested: its model-free signature is absent";
        continue;
      }
      if (!h.evaluated) continue;
      const bool simplification = h.id == "no_terminal_flow" && within;
      // Within the noise there is no excess to explain: the BIC alone must be strong.
      const bool ok_bic = simplification
                              ? h.delta_bic > 0
                              : h.delta_bic >= opt.delta_bic_min &&
                                    (within || h.explained >= opt.explained_fraction_min);
      const bool cv_used = st.cv.done && h.cv.done;
      h.cv_agrees =
          !cv_used || (simplification ? h.cv_gain >= -std::log(2.0 * st.quality.n) : h.cv_gain > 0);
      const bool ok = ok_bic && h.cv_agrees;
      h.verdict =
          "BIC gain " + format_significant(h.delta_bic, 3) + ", removes " +
          format_significant(100 * h.explained, 3) + " % of the excess chi2" +
          (ok_bic ? "" : " (not enough)") +
          (cv_used ? "; held-out temperatures chi2 " + format_significant(st.cv.chi2, 4) + " -> " +
                         format_significant(h.cv.chi2, 4) +
                         (h.cv_agrees ? " (agrees)"
                                      : " (disagrees: the extension does not predict unseen "
                                        "temperatures better)")
                   : std::string("; held-out temperatures not available"));
      if (ok && (pick < 0 || h.delta_bic > st.hypotheses[static_cast<std::size_t>(pick)].delta_bic))
        pick = static_cast<int>(i);
    }
    if (pick < 0) {
      if (!within) {
        Cause c;
        c.id = "unexplained";
        c.where = where_of(ra);
        c.evidence = ra.text + "; no hypothesis with its signature present removes it";
        if (D.checks.vgp && !D.checks.vgp_ok) {
          std::string after;
          for (const auto& h : st.hypotheses)
            if (h.id == "tts_vertical_shift" && h.fit) {
              const calibrate::VgpCheck v = vgp_after_vertical(pts, temps, h.fit->model.log10_bT,
                                                               D.checks.vgp->tolerance_deg);
              after = ", and still " + format_significant(v.worst_rms_deg, 3) +
                      " deg after the best vertical shifts";
            }
          c.evidence =
              "the isotherms do not superpose: at equal |G*| their phase angles differ by up to " +
              format_significant(D.checks.vgp->worst_rms_deg, 3) +
              " deg rms (van Gurp-Palmen, tolerance " +
              format_significant(D.checks.vgp->tolerance_deg, 3) + " deg)" + after +
              ", so neither time-temperature superposition nor vertical shift factors describe "
              "these data "
              "exactly (a thermorheologically complex material, or a temperature-dependent "
              "measurement "
              "effect); " +
              c.evidence;
        }
        for (const auto& h : st.hypotheses)
          c.evidence += "; " + h.id + ": " + (h.verdict.empty() ? h.evidence : h.verdict);
        c.errors_before = c.errors_after = curq.errors;
        c.bic_before = c.bic_after = curq.bic;
        D.causes.push_back(c);
      } else if (D.causes.empty()) {
        Cause c;
        c.id = "none";
        c.evidence = ra.text;
        c.where.text = "nowhere: the residuals are within the noise (" + D.noise.source + ")";
        c.errors_before = c.errors_after = curq.errors;
        c.bic_before = c.bic_after = curq.bic;
        D.causes.push_back(c);
      }
      D.steps.push_back(st);
      break;
    }
    Hypothesis& h = st.hypotheses[static_cast<std::size_t>(pick)];
    h.accepted = true;
    st.accepted = pick;
    // The chains of the extension keep N by BIC: a GK baseline (N by BIC by definition) or a law
    // already widened re-earns its size after the effect is removed; a new axial chain gets its
    // own.
    {
      const bool grow_shear = h.id != "missing_retardation_modes" && h.id != "no_terminal_flow" &&
                              (opt.model == "gk" || used_modes);
      const bool grow_axial = h.id == "normal_shear_mismatch";
      if (grow_shear || grow_axial) {
        ExtendedFit grown = grow(cx, *h.fit, grow_shear, grow_axial);
        if (grown.model.shear.kelvin_count() != h.fit->model.shear.kelvin_count() ||
            (grown.model.axial &&
             grown.model.axial->kelvin_count() != h.fit->model.axial->kelvin_count()))
          h.extension += "; the law then re-sized by BIC (" + grown.model.describe() + ")";
        h.fit = grown;
        h.delta_bic = st.quality.bic - grown.quality.bic;
      }
    }
    if (h.id == "missing_retardation_modes") used_modes = true;
    Cause c;
    c.id = h.id;
    c.evidence = h.evidence;
    c.extension = h.extension;
    c.score = h.delta_bic;
    c.errors_before = curq.errors;
    c.bic_before = curq.bic;
    c.cv_done = st.cv.done && h.cv.done;
    c.cv_before = st.cv.chi2;
    c.cv_after = h.cv.chi2;
    c.cv_n = h.cv.n;
    c.where = where_of(ra);
    if (h.id == "inertia") {
      c.where = Where{};
      for (const auto& f : D.checks.storage_falls) {
        c.where.T_C.push_back(f.T_C);
        c.where.freq_Hz.push_back({f.f_lo_Hz, f.f_hi_Hz});
        c.where.text += (c.where.text.empty() ? "" : "; ") + format_significant(f.T_C, 3) + " C, " +
                        format_significant(f.f_lo_Hz, 3) + "-" + format_significant(f.f_hi_Hz, 3) +
                        " Hz";
      }
      if (c.where.T_C.empty() && inertia_where) {
        const auto& w = *inertia_where;
        c.where.T_C.push_back(w[0]);
        c.where.freq_Hz.push_back({w[1], w[2]});
        c.where.text =
            "the phase rises above the trend at " + format_significant(w[0], 3) + " C, " +
            format_significant(w[1], 3) + "-" + format_significant(w[2], 3) +
            " Hz (the softest sweep at its highest frequencies; G' bends but does not fall)";
      } else {
        c.where.text =
            "G' falls at " + c.where.text + " (the softest sweeps at the highest frequencies)";
      }
    } else if (h.id == "no_terminal_flow") {
      c.where = Where{};
      c.where.T_C = {D.checks.plateau_T_C};
      c.where.reduced_freq_Hz = {{wlo / (2 * kPi), std::min(whi, wlo * 100.0) / (2 * kPi)}};
      c.where.text = "lowest reduced frequencies (the warmest sweep, " +
                     format_significant(D.checks.plateau_T_C, 3) + " C)";
    } else if (h.id == "tts_vertical_shift") {
      c.where.reduced_freq_Hz.clear();
      c.where.T_C.clear();
      double bmax = 0;
      for (std::size_t g = 0; g < temps.size(); ++g) {
        const double b = h.fit->model.log10_bT[g];
        if (std::abs(b) > 0.005) c.where.T_C.push_back(temps[g]);
        bmax = std::max(bmax, std::abs(b));
      }
      c.where.text =
          "isotherms away from Tref (|log10 bT| up to " + format_significant(bmax, 3) + ")";
    }
    cur = h.fit->model;
    curq = h.fit->quality;
    curfit = *h.fit;
    c.errors_after = curq.errors;
    c.bic_after = curq.bic;
    // The same cause found again (more elements still pay): one cause, its gain accumulated.
    auto same = std::find_if(D.causes.begin(), D.causes.end(),
                             [&](const Cause& x) { return x.id == c.id; });
    if (same != D.causes.end()) {
      same->score += c.score;
      same->errors_after = c.errors_after;
      same->bic_after = c.bic_after;
      if (c.cv_done) same->cv_after = c.cv_after;
      same->extension += "; then " + c.extension;
    } else {
      D.causes.push_back(c);
    }
    if (h.id != "missing_retardation_modes") used.insert(h.id);
    D.steps.push_back(st);
  }

  D.extended = cur;
  D.extended_quality = curq;
  D.extended_fit = curfit;
  D.extended_residuals = analyse_residuals(pts, cur, D.noise, opt.residual_options);
  // per temperature errors
  std::map<double, std::pair<calibrate::ErrorAccumulator, calibrate::ErrorAccumulator>> perT;
  for (const auto& p : pts) {
    const auto a = D.baseline.model.predict(p), b = cur.predict(p);
    perT[p.T_C].first.add(p.modulus_Pa, std::abs(a), p.phase_deg,
                          std::atan2(a.imag(), a.real()) / kRadPerDeg);
    perT[p.T_C].second.add(p.modulus_Pa, std::abs(b), p.phase_deg,
                           std::atan2(b.imag(), b.real()) / kRadPerDeg);
  }
  for (const auto& [T, acc] : perT)
    D.per_temperature.push_back({T, acc.first.summary(), acc.second.summary()});
  D.seconds = seconds_since(t0);
  return D;
}

std::string Diagnosis::summary() const {
  std::ostringstream o;
  o << "material '" << material << "' (" << modulus << ", " << source << "), baseline "
    << model_name << "\n";
  o << "  noise (" << noise.source << "): |G*| "
    << format_significant(100 * std::expm1(noise.sigma_lnG), 3) << " %, phase "
    << format_significant(noise.sigma_phase_rad / kRadPerDeg, 3) << " deg; resolution floor "
    << format_significant(100 * noise.resolution_lnG, 3) << " %, "
    << format_significant(noise.resolution_phase_rad / kRadPerDeg, 3) << " deg\n";
  o << "  baseline: " << baseline.model.describe() << "\n    " << baseline.quality.errors.text()
    << "\n    " << baseline_residuals.text << "\n";
  for (const auto& l : checks.lines) o << "  check: " << l << "\n";
  for (std::size_t i = 0; i < causes.size(); ++i) {
    const auto& c = causes[i];
    o << "  cause " << i + 1 << ": " << c.id << " (score " << format_significant(c.score, 3)
      << "), where: " << c.where.text << "\n";
    if (!c.extension.empty()) o << "    extension: " << c.extension << "\n";
    o << "    evidence: " << c.evidence << "\n";
  }
  for (std::size_t i = 0; i < steps.size(); ++i) {
    o << "  step " << i + 1 << " from " << steps[i].current.describe() << ":\n";
    if (steps[i].cv.done) o << "    (current law) " << steps[i].cv.text() << "\n";
    for (const auto& h : steps[i].hypotheses) {
      o << "    " << (h.accepted ? "* " : "  ") << h.id << ": "
        << (h.verdict.empty() ? h.evidence : h.verdict)
        << (h.fit ? " [" + h.fit->model.describe() + "; " + h.fit->how + ", " +
                        std::to_string(h.fit->iterations) + " it]"
                  : std::string())
        << "\n";
      if (h.cv.done) o << "        " << h.cv.text() << "\n";
    }
  }
  o << "  extended: " << extended.describe() << "\n    " << extended_quality.errors.text()
    << "\n    " << extended_residuals.text << "\n";
  o << "  BIC " << format_significant(baseline.quality.bic, 3) << " -> "
    << format_significant(extended_quality.bic, 3) << "; time " << format_significant(seconds, 3)
    << " s\n";
  for (const auto& n : notes) o << "  note: " << n << "\n";
  return o.str();
}

}  // namespace vedem::diagnose
