// The diagnosis pipeline (diagnose.hpp): the data and the noise, the baseline, then the search
// over the hypotheses of hypotheses.hpp, one step at a time.
#include "vedem/diagnose/diagnose.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/diagnose/hypotheses.hpp"

namespace vedem::diagnose {

namespace {

constexpr double kLn10 = 2.302585092994046;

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

// GK with N by BIC: the start refined, then N re-chosen on the data reduced with the refined
// shifts (the model-free shifts of a first pass carry the noise of the isotherms they were
// matched on) and refined again, while the BIC improves.
ExtendedFit fit_gk_by_bic(const std::vector<DataPoint>& pts, const ExtendedModel& start,
                          const NoiseModel& noise, const ExtendedFitOptions& fo,
                          calibrate::ModulusKind primary) {
  ExtendedFit best = fit_extended(pts, start, noise, fo);
  for (int pass = 0; pass < 2; ++pass) {
    ExtendedModel s = best.model;
    s.shear = gk_by_bic_at_shifts(pts, best.model, noise, primary);
    const ExtendedFit f = fit_extended(pts, s, noise, fo);
    if (f.quality.bic >= best.quality.bic) break;
    best = f;
  }
  return best;
}

// Adds Kelvin elements (1 .. max_added_elements, log-spaced over the reduced-frequency bands where
// significant misfit remains) to the shear and/or axial chain while the BIC improves.
ExtendedFit grow(const DiagnosisContext& cx, const ExtendedFit& start, bool shear, bool axial) {
  const std::vector<DataPoint>& pts = *cx.points;
  const DiagnoseOptions& opt = cx.options;
  ExtendedFit best = start;
  for (int round = 0; round < 3; ++round) {
    const ResidualAnalysis ra = analyse_residuals(pts, best.model, cx.noise, opt.residual_options);
    double flo = 0, fhi = 0;
    for (const auto& b : ra.frequency_bands)
      if (b.significant) {
        flo = flo == 0 ? b.lo : std::min(flo, b.lo);
        fhi = std::max(fhi, b.hi);
      }
    if (fhi == 0) break;  // nowhere to place an element
    std::optional<ExtendedFit> cand;
    for (int k = 1; k <= opt.max_added_elements; ++k) {
      std::vector<double> taus;
      for (int j = 0; j < k; ++j) {
        const double lf = std::log10(flo) + (std::log10(fhi) - std::log10(flo)) * (j + 0.5) / k;
        taus.push_back(1.0 / (2 * kPi * std::pow(10.0, lf)));
      }
      for (int which = 0; which < 2; ++which) {
        if ((which == 0 && !shear) || (which == 1 && (!axial || !best.model.axial))) continue;
        ExtendedModel s = best.model;
        if (which == 0)
          s.shear = with_kelvin_elements(best.model.shear, taus);
        else
          s.axial = with_kelvin_elements(*best.model.axial, taus);
        ExtendedFit f = fit_extended(pts, s, cx.noise, opt.fit_options);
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
        s.shear = gk_by_bic_at_shifts(pts, best.model, cx.noise, cx.primary);
      else
        s.axial = gk_by_bic_at_shifts(pts, best.model, cx.noise, calibrate::ModulusKind::axial);
      ExtendedFit f = fit_extended(pts, s, cx.noise, opt.fit_options);
      if (!cand || f.quality.bic < cand->quality.bic) cand = f;
    }
    if (!cand || cand->quality.bic >= best.quality.bic) break;
    best = *cand;
  }
  return best;
}

// ---- points, temperature groups: every row but the inertia-affected ones (phase > 90 deg),
// grouped by temperature (D.points, D.notes). Returns the number left out.
int select_points(const calibrate::Dataset& mat, const std::vector<double>& temps, Diagnosis& D) {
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
  return flagged;
}

// ---- baseline start: calibrate's fit of the named law (free shifts, replicates taken as
// measured), its options in cx.baseline_fit.
calibrate::FitOptions baseline_fit_options(const DiagnoseOptions& opt, std::size_t n_temps,
                                           calibrate::ModulusKind primary) {
  calibrate::FitOptions fo;
  fo.material = opt.material;
  fo.model = opt.model;
  fo.Tref_C = opt.Tref_C;
  fo.shift = n_temps > 1 ? "free" : "none";
  fo.modulus = calibrate::modulus_kind_name(primary);
  fo.replicate_options.tolerance_pct = 1e12;  // no replicate handling in the baseline
  fo.replicate_options.phase_tolerance_deg = 1e12;
  return fo;
}

// The start of every fit: calibrate's law and shifts (the group nearest aT = 1 the reference),
// and the median |E*|/|G*| ratio of the axial rows when both kinds are present.
ExtendedModel baseline_start(const calibrate::Dataset& data, const calibrate::FitOptions& fo,
                             const std::vector<double>& temps, const std::vector<DataPoint>& pts,
                             bool both_kinds) {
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
  if (both_kinds) {
    start.has_axial_rows = true;
    std::vector<double> r;
    for (const auto& p : pts)
      if (p.kind == calibrate::ModulusKind::axial)
        r.push_back(p.modulus_Pa / std::abs(start.predict(DataPoint{p.T_C, p.rep, 0, p.omega_rad_s,
                                                                    calibrate::ModulusKind::shear,
                                                                    1, 1, p.group})));
    start.axial_ratio = std::max(1e-3, median(r));
  }
  return start;
}

// ---- noise without replicates or a stated model: a flexible smoother of the data, not the
// baseline (GK with N by BIC, equal weights at first), whose residuals' second differences along
// frequency hold the noise and little else; iterated, each estimate weighting the next smoothing
// fit, so the smoother's own misfit does not stay in the estimate.
NoiseModel noise_from_smoother(const calibrate::Dataset& data, const DiagnoseOptions& opt,
                               const calibrate::FitOptions& fo, const ExtendedModel& start,
                               const std::vector<DataPoint>& pts, calibrate::ModulusKind primary) {
  NoiseModel unit;
  unit.sigma_lnG = unit.sigma_phase_rad = 1.0;
  unit.source = "unit";
  ExtendedModel smooth = start;
  if (opt.model != "gk") {
    calibrate::FitOptions fg = fo;
    fg.model = "gk";
    smooth.shear = calibrate::fit_material(data, fg).model;
  }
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
  return w;
}

// ---- noise: stated, else the replicate scatter, else the smoother's; then the resolution floor
// (extended_model.hpp NoiseModel), below which no estimate falls.
NoiseModel estimate_noise(const calibrate::Dataset& data, const DiagnoseOptions& opt,
                          const calibrate::FitOptions& fo, const ExtendedModel& start,
                          const std::vector<DataPoint>& pts, const calibrate::ReplicateReport& rr,
                          calibrate::ModulusKind primary) {
  NoiseModel n;
  if (opt.noise_Gstar_pct) {
    n.sigma_lnG = std::log1p(*opt.noise_Gstar_pct / 100.0);
    n.sigma_phase_rad = *opt.noise_phase_deg * kRadPerDeg;
    n.source = "stated noise model";
  } else if (rr.has_replicates && rr.noise_dof > 0 && rr.sigma_log10G > 0 &&
             rr.sigma_phase_deg > 0) {
    n.sigma_lnG = rr.sigma_log10G * kLn10;
    n.sigma_phase_rad = rr.sigma_phase_deg * kRadPerDeg;
    n.dof = rr.noise_dof;
    n.source = "replicate scatter";
  } else {
    n = noise_from_smoother(data, opt, fo, start, pts, primary);
  }
  std::vector<double> mod, ph;
  for (const auto& p : pts) {
    mod.push_back(p.modulus_Pa);
    ph.push_back(p.phase_deg);
  }
  const auto [rg, rp] = recorded_resolution(mod, ph);
  n.resolution_lnG = rg;
  n.resolution_phase_rad = rp;
  n.resolution_source =
      "recorded precision of the values (median rounding) or 1e3 machine epsilons, the larger";
  if (!opt.noise_Gstar_pct) {
    n.sigma_lnG = std::max(n.sigma_lnG, rg);
    n.sigma_phase_rad = std::max(n.sigma_phase_rad, rp);
  }
  return n;
}

// The search so far: the law every step starts from and the causes accepted.
struct SearchState {
  ExtendedFit current;
  std::set<std::string> accepted;  // ids of the accepted causes that are not repeatable
  bool law_widened = false;        // a widens_law cause was accepted
};

// A step from the current law: its quality and residuals, no hypotheses yet.
Step new_step(const DiagnosisContext& cx, const SearchState& state) {
  Step st;
  st.current = state.current.model;
  st.quality = state.current.quality;
  st.residuals = analyse_residuals(*cx.points, st.current, cx.noise, cx.options.residual_options);
  return st;
}

// ---- replicate_inconsistency, before any model is blamed: each disagreeing replicate scaled
// onto the reference at its temperature; reported first whatever the models do, and not
// cross-validated.
void test_replicate_inconsistency(const DiagnosisContext& cx, const calibrate::ReplicateReport& rr,
                                  SearchState& state, Diagnosis& D) {
  if (rr.findings.empty()) return;
  Step st = new_step(cx, state);
  Hypothesis h;
  h.id = "replicate_inconsistency";
  h.signature = true;
  for (const auto& f : rr.findings) h.evidence += (h.evidence.empty() ? "" : "; ") + f.text;
  ExtendedModel s = st.current;
  for (const auto& c : rr.comparisons)
    if (c.disagrees()) {
      const int g =
          static_cast<int>(std::lower_bound(cx.T_C.begin(), cx.T_C.end(), c.T_C) - cx.T_C.begin());
      s.replicate_factor[{c.rep, g}] = c.factor;
    }
  h.extension = "each disagreeing replicate scaled onto the reference at its temperature (" +
                std::to_string(s.replicate_factor.size()) +
                " factor(s)): a specimen or geometry problem, not the material";
  evaluate_extension(cx, st, h, {s});
  h.accepted = true;  // reported first whatever the models do
  h.verdict =
      "replicates disagree beyond their scatter; BIC gain " + format_significant(h.delta_bic, 3);
  st.hypotheses.push_back(h);
  st.accepted = 0;
  Cause c;
  c.id = h.id;
  c.evidence = h.evidence;
  c.extension = h.extension;
  for (const auto& f : rr.findings)
    for (double T : f.T_C) c.where.T_C.push_back(T);
  c.where.text = "replicates";
  for (const auto& f : rr.findings) c.where.text += " " + std::to_string(f.rep);
  c.where.text += " against replicate " + std::to_string(rr.reference_rep);
  c.score = h.delta_bic;
  c.errors_before = state.current.quality.errors;
  c.bic_before = state.current.quality.bic;
  state.current = *h.fit;
  c.errors_after = state.current.quality.errors;
  c.bic_after = state.current.quality.bic;
  D.causes.push_back(c);
  D.steps.push_back(st);
  state.accepted.insert(h.id);
}

// ---- held-out temperatures: the current law and every evaluated extension (st.cv, h.cv).
void cross_validate_step(const DiagnosisContext& cx, Step& st) {
  const bool any_evaluated =
      std::any_of(st.hypotheses.begin(), st.hypotheses.end(),
                  [](const Hypothesis& h) { return h.signature && h.evaluated; });
  if (!(cx.options.held_out_temperatures && any_evaluated && cx.T_C.size() >= 2)) return;
  const std::vector<DataPoint>& pts = *cx.points;
  st.cv = leave_one_isotherm_out(pts, st.current, cx.noise, cx.options.fit_options);
  for (Hypothesis& h : st.hypotheses)
    if (h.signature && h.evaluated) {
      h.cv =
          leave_one_isotherm_out(pts, h.fit->model, cx.noise, cx.options.fit_options, &st.current);
      if (st.cv.done && h.cv.done) h.cv_gain = st.cv.chi2 - h.cv.chi2;
    }
}

// ---- ranking: every hypothesis's verdict; the index of the accepted one with the largest BIC
// gain, or -1. tests[i] is the list entry of st.hypotheses[i].
int choose(const DiagnosisContext& cx, const std::vector<const HypothesisTest*>& tests, Step& st) {
  const DiagnoseOptions& opt = cx.options;
  const bool within = st.residuals.within_noise;
  int pick = -1;
  for (std::size_t i = 0; i < st.hypotheses.size(); ++i) {
    Hypothesis& h = st.hypotheses[i];
    if (!h.signature) {
      if (h.verdict.empty()) h.verdict = "not tested: its model-free signature is absent";
      continue;
    }
    if (!h.evaluated) continue;
    const bool simplification = tests[i]->simplification && within;
    // Within the noise there is no excess to explain: the BIC alone must be strong.
    const bool ok_bic = simplification ? h.delta_bic > 0
                                       : h.delta_bic >= opt.delta_bic_min &&
                                             (within || h.explained >= opt.explained_fraction_min);
    const bool cv_used = st.cv.done && h.cv.done;
    h.cv_agrees =
        !cv_used || (simplification ? h.cv_gain >= -std::log(2.0 * st.quality.n) : h.cv_gain > 0);
    const bool ok = ok_bic && h.cv_agrees;
    h.verdict = "BIC gain " + format_significant(h.delta_bic, 3) + ", removes " +
                format_significant(100 * h.explained, 3) + " % of the excess chi2" +
                (ok_bic ? "" : " (not enough)") +
                (cv_used ? "; held-out temperatures chi2 " + format_significant(st.cv.chi2, 4) +
                               " -> " + format_significant(h.cv.chi2, 4) +
                               (h.cv_agrees ? " (agrees)"
                                            : " (disagrees: the extension does not predict unseen "
                                              "temperatures better)")
                         : std::string("; held-out temperatures not available"));
    if (ok && (pick < 0 || h.delta_bic > st.hypotheses[static_cast<std::size_t>(pick)].delta_bic))
      pick = static_cast<int>(i);
  }
  return pick;
}

// ---- the remainder, when no hypothesis is accepted: `unexplained` with where when the residuals
// are beyond the noise, `none` when they are within it and nothing was named before.
void report_remainder(const DiagnosisContext& cx, const Step& st, Diagnosis& D) {
  const ResidualAnalysis& ra = st.residuals;
  const FitQuality& q = st.quality;
  Cause c;
  if (ra.within_noise) {
    if (!D.causes.empty()) return;
    c.id = "none";
    c.evidence = ra.text;
    c.where.text = "nowhere: the residuals are within the noise (" + cx.noise.source + ")";
  } else {
    c.id = "unexplained";
    c.where = where_of(ra);
    c.evidence = ra.text + "; no hypothesis with its signature present removes it";
    const PhysicalChecks& ck = cx.checks;
    if (ck.vgp && !ck.vgp_ok) {
      std::string after;
      for (const auto& h : st.hypotheses)
        if (h.id == "tts_vertical_shift" && h.fit) {
          const calibrate::VgpCheck v =
              vgp_after_vertical(*cx.points, cx.T_C, h.fit->model.log10_bT, ck.vgp->tolerance_deg);
          after = ", and still " + format_significant(v.worst_rms_deg, 3) +
                  " deg after the best vertical shifts";
        }
      c.evidence =
          "the isotherms do not superpose: at equal " + modulus_symbol(*cx.points) +
          " their phase angles differ by up to " + format_significant(ck.vgp->worst_rms_deg, 3) +
          " deg rms (van Gurp-Palmen, tolerance " + format_significant(ck.vgp->tolerance_deg, 3) +
          " deg)" + after +
          ", so neither time-temperature superposition nor vertical shift factors describe "
          "these data exactly (a thermorheologically complex material, or a "
          "temperature-dependent measurement effect); " +
          c.evidence;
    }
    for (const auto& h : st.hypotheses)
      c.evidence += "; " + h.id + ": " + (h.verdict.empty() ? h.evidence : h.verdict);
  }
  c.errors_before = c.errors_after = q.errors;
  c.bic_before = c.bic_after = q.bic;
  D.causes.push_back(c);
}

// ---- gain of the accepted hypothesis: its chains keep N by BIC (a GK baseline, N by BIC by
// definition, or a law already widened re-earns its size after the effect is removed; a new axial
// chain gets its own), then the cause is located and recorded (one cause per id, its gains
// summed), and the search goes on from the extension.
void accept(const DiagnosisContext& cx, const HypothesisTest& test, Step& st, int pick,
            SearchState& state, Diagnosis& D) {
  Hypothesis& h = st.hypotheses[static_cast<std::size_t>(pick)];
  h.accepted = true;
  st.accepted = pick;
  const bool grow_shear = test.resize_shear && (cx.options.model == "gk" || state.law_widened);
  const bool grow_axial = test.resize_axial;
  if (grow_shear || grow_axial) {
    ExtendedFit grown = grow(cx, *h.fit, grow_shear, grow_axial);
    if (grown.model.shear.kelvin_count() != h.fit->model.shear.kelvin_count() ||
        (grown.model.axial &&
         grown.model.axial->kelvin_count() != h.fit->model.axial->kelvin_count()))
      h.extension += "; the law then re-sized by BIC (" + grown.model.describe() + ")";
    h.fit = grown;
    h.delta_bic = st.quality.bic - grown.quality.bic;
  }
  if (test.widens_law) state.law_widened = true;
  Cause c;
  c.id = h.id;
  c.evidence = h.evidence;
  c.extension = h.extension;
  c.score = h.delta_bic;
  c.errors_before = state.current.quality.errors;
  c.bic_before = state.current.quality.bic;
  c.cv_done = st.cv.done && h.cv.done;
  c.cv_before = st.cv.chi2;
  c.cv_after = h.cv.chi2;
  c.cv_n = h.cv.n;
  c.where = test.locate ? test.locate(cx, st, h) : where_of(st.residuals);
  state.current = *h.fit;
  c.errors_after = state.current.quality.errors;
  c.bic_after = state.current.quality.bic;
  // The same cause found again (more elements still pay): one cause, its gain accumulated.
  auto same =
      std::find_if(D.causes.begin(), D.causes.end(), [&](const Cause& x) { return x.id == c.id; });
  if (same != D.causes.end()) {
    same->score += c.score;
    same->errors_after = c.errors_after;
    same->bic_after = c.bic_after;
    if (c.cv_done) same->cv_after = c.cv_after;
    same->extension += "; then " + c.extension;
  } else {
    D.causes.push_back(c);
  }
  if (!test.repeatable) state.accepted.insert(h.id);
}

// ---- one step of the search: every applicable hypothesis of model_hypotheses() tested, the
// evaluated ones cross-validated, one accepted or the remainder reported. Returns whether the
// search goes on.
bool search_step(const DiagnosisContext& cx, SearchState& state, Diagnosis& D) {
  Step st = new_step(cx, state);
  std::vector<const HypothesisTest*> tests;  // the entry of each of st.hypotheses
  for (const HypothesisTest& t : model_hypotheses()) {
    if (!t.repeatable && state.accepted.count(t.id)) continue;
    std::optional<Hypothesis> h = t.test(cx, st);
    if (!h) continue;
    h->id = t.id;
    st.hypotheses.push_back(std::move(*h));
    tests.push_back(&t);
  }
  cross_validate_step(cx, st);
  const int pick = choose(cx, tests, st);
  if (pick < 0) {
    report_remainder(cx, st, D);
    D.steps.push_back(st);
    return false;
  }
  accept(cx, *tests[static_cast<std::size_t>(pick)], st, pick, state, D);
  D.steps.push_back(st);
  return true;
}

// ---- the extended law and its errors per temperature against the baseline's.
void report_extended(const DiagnosisContext& cx, const SearchState& state, Diagnosis& D) {
  const ExtendedModel& cur = state.current.model;
  D.extended = cur;
  D.extended_quality = state.current.quality;
  D.extended_fit = state.current;
  D.extended_residuals = analyse_residuals(D.points, cur, D.noise, cx.options.residual_options);
  std::map<double, std::pair<calibrate::ErrorAccumulator, calibrate::ErrorAccumulator>> perT;
  for (const auto& p : D.points) {
    const auto a = D.baseline.model.predict(p), b = cur.predict(p);
    perT[p.T_C].first.add(p.modulus_Pa, std::abs(a), p.phase_deg,
                          std::atan2(a.imag(), a.real()) / kRadPerDeg);
    perT[p.T_C].second.add(p.modulus_Pa, std::abs(b), p.phase_deg,
                           std::atan2(b.imag(), b.real()) / kRadPerDeg);
  }
  for (const auto& [T, acc] : perT)
    D.per_temperature.push_back({T, acc.first.summary(), acc.second.summary()});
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
  D.modulus_symbol = primary == calibrate::ModulusKind::shear ? "|G*|" : "|E*|";

  const std::vector<double> temps = mat.temperatures();
  const int flagged = select_points(mat, temps, D);
  const auto& pts = D.points;

  // replicates of the primary kind
  calibrate::Dataset kd;
  kd.source = mat.source;
  for (const auto& m : mat.points)
    if (m.kind == primary) kd.points.push_back(m);
  D.replicates = calibrate::analyse_replicates(kd, calibrate::ReplicateOptions{});

  const calibrate::FitOptions fo = baseline_fit_options(opt, temps.size(), primary);
  const ExtendedModel start = baseline_start(data, fo, temps, pts, kinds.size() > 1);
  D.noise = estimate_noise(data, opt, fo, start, pts, D.replicates, primary);

  // baseline, its residuals and the model-free checks
  D.baseline = opt.model == "gk" ? fit_gk_by_bic(pts, start, D.noise, opt.fit_options, primary)
                                 : fit_extended(pts, start, D.noise, opt.fit_options);
  D.baseline_residuals = analyse_residuals(pts, D.baseline.model, D.noise, opt.residual_options);
  D.checks = physical_checks(pts, D.noise, static_cast<int>(D.replicates.replicates.size()),
                             flagged, opt.check_options);

  DiagnosisContext cx;
  cx.data = &data;
  cx.points = &pts;
  cx.T_C = temps;
  cx.noise = D.noise;
  cx.checks = D.checks;
  cx.options = opt;
  cx.primary = primary;
  cx.baseline_fit = fo;
  cx.inertia_flagged = flagged;
  SearchState state;
  state.current = D.baseline;
  test_replicate_inconsistency(cx, D.replicates, state, D);
  for (int step = 0; step < opt.max_steps; ++step)
    if (!search_step(cx, state, D)) break;
  report_extended(cx, state, D);
  D.seconds = seconds_since(t0);
  return D;
}

std::string Diagnosis::summary() const {
  std::ostringstream o;
  o << "material '" << material << "' (" << modulus << ", " << source << "), baseline "
    << model_name << "\n";
  o << "  noise (" << noise.source << "): " << modulus_symbol << " "
    << format_significant(100 * std::expm1(noise.sigma_lnG), 3) << " %, phase "
    << format_significant(noise.sigma_phase_rad / kRadPerDeg, 3) << " deg; resolution floor "
    << format_significant(100 * noise.resolution_lnG, 3) << " %, "
    << format_significant(noise.resolution_phase_rad / kRadPerDeg, 3) << " deg\n";
  o << "  baseline: " << baseline.model.describe() << "\n    "
    << baseline.quality.errors.text(modulus_symbol.c_str()) << "\n    " << baseline_residuals.text
    << "\n";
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
  o << "  extended: " << extended.describe() << "\n    "
    << extended_quality.errors.text(modulus_symbol.c_str()) << "\n    " << extended_residuals.text
    << "\n";
  o << "  BIC " << format_significant(baseline.quality.bic, 3) << " -> "
    << format_significant(extended_quality.bic, 3) << "; time " << format_significant(seconds, 3)
    << " s\n";
  for (const auto& n : notes) o << "  note: " << n << "\n";
  return o.str();
}

}  // namespace vedem::diagnose
