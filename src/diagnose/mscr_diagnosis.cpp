// diagnose_mscr (mscr_diagnosis.hpp): sensitivities of the MSCR prediction and the named causes.
#include "vedem/diagnose/mscr_diagnosis.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "vedem/calibrate/memory_strain_fit.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/golden_section.hpp"

namespace vedem::diagnose {

namespace {

using calibrate::MscrPrediction;
using calibrate::MscrPredictionOptions;
using calibrate::MscrSummary;

std::string pct(double x) { return format_significant(100.0 * x, 3) + " %"; }
std::string num(double x) { return format_significant(x, 3); }

// The first-stress values of a linear prediction, against the baseline.
MscrSensitivity sensitivity(const std::string& kind, const std::string& what, const MscrResult& r,
                            const MscrResult& base, double s0) {
  MscrSensitivity s;
  s.kind = kind;
  s.what = what;
  s.R_01 = r.at(s0).R_fraction;
  s.Jnr_01 = r.at(s0).Jnr_1_kPa();
  s.dR_01 = s.R_01 - base.at(s0).R_fraction;
  s.dJnr_01_pct = 100.0 * (s.Jnr_01 / base.at(s0).Jnr_1_kPa() - 1.0);
  return s;
}

// Predicts with changed options; a failed calibration is kept as a row with its reason.
void try_alternative(const calibrate::Dataset& sweeps, MscrPredictionOptions o,
                     const std::string& kind, const std::string& what, const MscrPrediction& base,
                     double s0, std::vector<MscrSensitivity>& out,
                     std::optional<MscrResult>* keep = nullptr) {
  try {
    const MscrPrediction p = calibrate::predict_mscr_from_sweeps(sweeps, o);
    out.push_back(sensitivity(kind, what, p.linear_result, base.linear_result, s0));
    if (keep) *keep = p.linear_result;
  } catch (const Error& e) {
    MscrSensitivity s;
    s.kind = kind;
    s.what = what;
    s.error = e.what();
    out.push_back(s);
  }
}

// e1 / stress = Jnr / (1 - R) [1/kPa] at a stress of a result.
double e1_of(const MscrResult& r, double s) {
  const auto& x = r.at(s);
  return x.Jnr_1_kPa() / (1.0 - x.R_fraction);
}

// The parameter (log10 of it on [lo, hi]) with which `make` reproduces a target Jnr_diff;
// Jnr_diff is monotonic in the parameter for both extensions, so a bisection does it.
double match_jnr_diff(const std::function<FlowMemoryLaw(double)>& make,
                      const MscrProtocol& protocol, double target, double lo, double hi,
                      bool decreasing) {
  const auto f = [&](double lg) {
    return predict_mscr(make(std::pow(10.0, lg)), protocol).Jnr_diff_fraction - target;
  };
  double a = lo, b = hi;
  for (int i = 0; i < 60; ++i) {
    const double m = 0.5 * (a + b);
    const bool above = f(m) > 0.0;
    // decreasing: a larger parameter gives a smaller Jnr_diff
    if (above == decreasing)
      a = m;
    else
      b = m;
  }
  return std::pow(10.0, 0.5 * (a + b));
}

}  // namespace

MscrDiagnosis diagnose_mscr(const calibrate::Dataset& sweeps, const MscrPredictionOptions& asked,
                            const std::optional<MscrSummary>& measured,
                            const MscrDiagnoseOptions& dopt) {
  MscrDiagnosis d;
  d.measured = measured;
  d.baseline = calibrate::predict_mscr_from_sweeps(sweeps, asked);
  const MscrPrediction& B = d.baseline;
  // The alternatives keep the baseline's isotherm window (an automatic choice made again on a
  // replicate alone could change the window and the replicate's effect with it).
  using W = MscrPredictionOptions::Isotherms;
  MscrPredictionOptions opt = asked;
  opt.isotherms = B.bracketed ? W::bracket : W::all;
  const MscrProtocol& P = opt.protocol;
  const double s0 = P.stresses_Pa.front(), s1 = P.stresses_Pa.back();

  // ---- what the prediction rests on
  std::optional<MscrResult> with_outlier;
  if (dopt.sensitivities) {
    const std::vector<int> reps = sweeps.select(opt.material).replicates(opt.material);
    if (reps.size() > 1) {
      for (int r : reps) {
        MscrPredictionOptions o = opt;
        o.replicates = {r};
        o.drop_outliers = false;
        try_alternative(sweeps, o, "replicate", "replicate " + std::to_string(r) + " alone", B, s0,
                        d.sensitivities);
      }
      MscrPredictionOptions o = opt;
      o.drop_outliers = false;
      try_alternative(sweeps, o, "replicate",
                      "all replicates, disagreeing ones scaled onto the reference replicate " +
                          std::to_string(B.fit.replicates.reference_rep) + " (vedem fit's default)",
                      B, s0, d.sensitivities, &with_outlier);
    }
    std::vector<double> Ts;
    for (const auto& t : B.fit.per_temperature) Ts.push_back(t.T_C);
    for (double T : Ts) {
      MscrPredictionOptions o = opt;
      o.exclude_T_C = {T};
      try_alternative(sweeps, o, "isotherm", "without the " + num(T) + " C isotherm", B, s0,
                      d.sensitivities);
    }
    {
      MscrPredictionOptions o = opt;
      o.isotherms = B.bracketed ? W::all : W::bracket;
      try_alternative(sweeps, o, "window",
                      B.bracketed ? "every isotherm instead of the bracketing ones"
                                  : "only the isotherms bracketing " + num(opt.temp_C) + " C",
                      B, s0, d.sensitivities);
    }
    MscrProtocol p14 = P;
    p14.conditioning_cycles = P.conditioning_cycles == 0 ? 10 : 0;
    d.sensitivities.push_back(sensitivity("protocol",
                                          P.conditioning_cycles == 0
                                              ? "10 conditioning cycles (T 350-14) instead of none"
                                              : "no conditioning cycles (T 350-19)",
                                          predict_mscr(B.linear, p14), B.linear_result, s0));
  }
  // Reduced times: each element's share at the first stress.
  {
    MscrProtocol one = P;
    one.stresses_Pa = {s0};
    const auto& m = B.fit.model;
    const double Jnr_total = B.linear_result.at(s0).Jnr_1_Pa;
    const auto recovered = [&](const MscrResult& r) {
      double x = 0.0;
      for (const auto& c : r.cycles)
        if (c.stress_index == 0) x += ((c.ec - c.e0) - (c.er - c.e0)) / c.stress_Pa / one.cycles;
      return x;
    };
    const double rec_total = recovered(B.linear_result);
    if (m.has_free_spring()) {
      MscrTimeBand b;
      b.recovered_share = 1.0 / m.Em_Pa() / rec_total;
      d.time_bands.push_back(b);
    }
    for (const auto& k : m.kelvin()) {
      const MscrResult r =
          predict_mscr(FlowMemoryLaw{GKModel::kelvin_voigt(k.E_Pa, k.C_Pa_s), {}, {}}, one);
      MscrTimeBand b;
      b.tau_lo_s = b.tau_hi_s = k.tau_s();
      b.Jnr_share = r.at(s0).Jnr_1_Pa / Jnr_total;
      b.recovered_share = recovered(r) / rec_total;
      d.time_bands.push_back(b);
    }
    if (m.has_free_dashpot()) {
      MscrTimeBand b;
      b.tau_lo_s = b.tau_hi_s = INFINITY;
      b.Jnr_share = P.creep_s / m.Cm_Pa_s() / Jnr_total;
      d.time_bands.push_back(b);
    }
    d.data_cover_protocol =
        B.data_omega_min <= B.protocol_omega_min && B.data_omega_max >= B.protocol_omega_max;
  }

  // ---- causes
  if (!B.outliers.empty()) {
    MscrCause c;
    c.id = "replicate_inconsistency";
    c.where = "replicate " + std::to_string(B.outliers.front().rep) + " of " + opt.material;
    std::ostringstream e;
    e << B.outliers.front().text << " (model-free, from the sweeps).";
    if (with_outlier) {
      const double alt = with_outlier->at(s0).Jnr_1_kPa(),
                   base = B.linear_result.at(s0).Jnr_1_kPa();
      c.score = std::abs(std::log(alt / base)) / 0.2;
      e << " Calibrating on it instead (scaled onto as the reference) moves the linear Jnr("
        << num(s0 / 1e3) << " kPa) from " << num(base) << " to " << num(alt) << " 1/kPa ("
        << pct(alt / base - 1.0) << ") and R from " << num(B.linear_result.at(s0).R_fraction)
        << " to " << num(with_outlier->at(s0).R_fraction) << ".";
      if (measured) {
        c.error_before = std::abs(std::log(alt / measured->Jnr_01));
        c.error_after = std::abs(std::log(base / measured->Jnr_01));
        c.evidence_agrees = *c.error_after < *c.error_before;
        e << " Measured Jnr " << num(measured->Jnr_01) << " 1/kPa: error "
          << pct(alt / measured->Jnr_01 - 1.0) << " with it, " << pct(base / measured->Jnr_01 - 1.0)
          << " without it"
          << (c.evidence_agrees ? " (both kinds of evidence agree)."
                                : " (the MSCR data do not confirm it).");
      }
    } else {
      c.score =
          std::log(std::max(1.0 / B.outliers.front().factor_min, B.outliers.front().factor_max)) /
          0.2;
    }
    c.evidence = e.str();
    d.causes.push_back(c);
  }

  if (measured) {
    const MscrSummary& M = *measured;
    const auto& L = B.linear_result;
    // Stress dependence beyond the replicate scatter and the linear law's history effect.
    const double n = std::max(1, M.replicates);
    const double jd_m = (M.Jnr_32 - M.Jnr_01) / M.Jnr_01;
    const double rd_m = (M.R_01 - M.R_32) / M.R_01;
    const double sd_jd =
        (1.0 + jd_m) * std::hypot(M.sd_Jnr_32 / M.Jnr_32, M.sd_Jnr_01 / M.Jnr_01) / std::sqrt(n);
    const double sd_rd =
        M.R_01 > 0
            ? (1.0 - rd_m) * std::hypot(M.sd_R_32 / std::max(M.R_32, 1e-9), M.sd_R_01 / M.R_01) /
                  std::sqrt(n)
            : 0.0;
    const bool jnr_sig = std::abs(jd_m - L.Jnr_diff_fraction) > std::max(3.0 * sd_jd, 0.02);
    const bool r_sig = std::abs(rd_m - L.R_diff_fraction) > std::max(3.0 * sd_rd, 0.02);
    d.e1_01 = M.Jnr_01 / (1.0 - M.R_01);
    d.e1_32 = M.Jnr_32 / (1.0 - M.R_32);
    if (jnr_sig && jd_m > 0.0) {
      d.split_ratio = (d.e1_32 - d.e1_01) / (M.Jnr_32 - M.Jnr_01);
      // Each extension matched to the measured Jnr_diff (diagnosis only), then compared on R.
      const double gc = match_jnr_diff(
          [&](double g) {
            return FlowMemoryLaw{B.fit.model, g, {}};
          },
          P, jd_m, -3.0, 4.0, true);
      const double st = match_jnr_diff(
          [&](double t) {
            return FlowMemoryLaw{B.fit.model, {}, t};
          },
          P, jd_m, 0.0, 8.0, true);
      const MscrResult mem = predict_mscr(FlowMemoryLaw{B.fit.model, gc, {}}, P);
      const MscrResult thin = predict_mscr(FlowMemoryLaw{B.fit.model, {}, st}, P);
      d.thinning_stress_Pa = st;
      d.thinning_result = thin;
      const auto ratio = [&](const MscrResult& r) {
        return (e1_of(r, s1) - e1_of(r, s0)) / (r.at(s1).Jnr_1_kPa() - r.at(s0).Jnr_1_kPa());
      };
      d.split_ratio_memory = ratio(mem);
      const double split_thin = ratio(thin);
      const bool split_says_memory =
          std::abs(d.split_ratio - d.split_ratio_memory) < std::abs(d.split_ratio - split_thin);
      // R_diff of each matched extension against the measured one (model-based evidence).
      const double err_mem = std::abs(mem.R_diff_fraction - rd_m);
      const double err_thin = std::abs(thin.R_diff_fraction - rd_m);
      const bool fit_says_memory = err_mem < err_thin;
      const double S_lin = calibrate::mscr_high_stress_misfit(L, M, s1);
      MscrCause c;
      c.evidence_agrees = split_says_memory == fit_says_memory;
      c.id = !c.evidence_agrees  ? "unexplained"
             : split_says_memory ? "flow_memory_loss"
                                 : "stress_dependent_viscosity";
      c.where = "the " + num(s1 / 1e3) + " kPa cycles (Jnr_diff " + pct(jd_m) + ", R_diff " +
                pct(rd_m) + " measured; linear law " + pct(L.Jnr_diff_fraction) + ", " +
                pct(L.R_diff_fraction) + ")";
      c.error_before = S_lin;
      c.error_after = c.id == "stress_dependent_viscosity"
                          ? calibrate::mscr_high_stress_misfit(thin, M, s1)
                          : calibrate::mscr_high_stress_misfit(B.extended_result, M, s1);
      c.score = std::sqrt(S_lin) - std::sqrt(*c.error_after);
      std::ostringstream e;
      e << "Model-free: the creep strain per stress e1/s = Jnr/(1 - R) goes from " << num(d.e1_01)
        << " to " << num(d.e1_32) << " 1/kPa while Jnr rises by " << num(M.Jnr_32 - M.Jnr_01)
        << " 1/kPa: d(e1/s)/dJnr = " << num(d.split_ratio) << " (memory loss predicts "
        << num(d.split_ratio_memory) << ", a stress-thinning dashpot " << num(split_thin)
        << "). Model-based: matched to the measured Jnr_diff, memory loss (gamma_c " << num(gc)
        << ") gives R_diff " << pct(mem.R_diff_fraction) << ", stress thinning (sigma_t " << num(st)
        << " Pa) " << pct(thin.R_diff_fraction) << " against " << pct(rd_m) << " measured. ";
      if (c.id == "flow_memory_loss")
        e << "Extension: the flow-memory law with the shipped constant gamma_cr = "
          << num(B.memory_scale > 0.0 ? B.extended.memory_strain.value_or(0.0) / B.memory_scale
                                      : 0.0)
          << " (not fitted to this binder; gamma_c = "
          << num(B.extended.memory_strain.value_or(0.0)) << " for its law) takes the "
          << num(s1 / 1e3) << " kPa misfit from " << num(S_lin) << " to " << num(*c.error_after)
          << " (target units, see memory_strain_fit.hpp).";
      else if (c.id == "stress_dependent_viscosity")
        e << "Extension: a stress-thinning free dashpot (sigma_t fitted to Jnr_diff) takes the "
          << num(s1 / 1e3) << " kPa misfit from " << num(S_lin) << " to " << num(*c.error_after)
          << ".";
      else
        e << "The two kinds of evidence disagree: no known extension explains the stress "
             "dependence.";
      c.evidence = e.str();
      if (r_sig || jnr_sig) d.causes.push_back(c);
    }
    // The linear law's remaining miss at the first stress, in units of the targets as
    // errors.within_targets reads them (relative Jnr error over 20 %, R error over 0.03).
    const double eJ = (L.at(s0).Jnr_1_kPa() / M.Jnr_01 - 1.0) / 0.2;
    const double eR = (L.at(s0).R_fraction - M.R_01) / 0.03;
    if (std::abs(eJ) > 1.0 || std::abs(eR) > 1.0) {
      MscrCause c;
      c.id = "unexplained";
      c.score = std::max(std::abs(eJ), std::abs(eR)) - 1.0;
      c.where = "the " + num(s0 / 1e3) + " kPa cycles: linear R " + num(L.at(s0).R_fraction) +
                " vs " + num(M.R_01) + " measured, Jnr " + num(L.at(s0).Jnr_1_kPa()) + " vs " +
                num(M.Jnr_01) + " 1/kPa";
      c.evidence =
          "The linear law from the sweeps misses the small-stress MSCR values by more "
          "than the targets (20 % Jnr, 0.03 R), after the replicate rule; no hypothesis "
          "of this diagnosis acts at the small stress (the extensions vanish there).";
      // What moves the miss most among the alternatives of what the prediction rests on.
      std::vector<const MscrSensitivity*> alt;
      for (const auto& x : d.sensitivities)
        if (x.error.empty()) alt.push_back(&x);
      const bool r_miss = std::abs(eR) >= std::abs(eJ);
      std::sort(alt.begin(), alt.end(), [&](const MscrSensitivity* a, const MscrSensitivity* b) {
        return r_miss ? std::abs(a->dR_01) > std::abs(b->dR_01)
                      : std::abs(a->dJnr_01_pct) > std::abs(b->dJnr_01_pct);
      });
      if (!alt.empty()) {
        c.evidence +=
            std::string(" The alternatives that move ") + (r_miss ? "R" : "Jnr") + " most:";
        for (std::size_t i = 0; i < std::min<std::size_t>(2, alt.size()); ++i)
          c.evidence +=
              (i ? ";" : "") + std::string(" ") + alt[i]->what + " (" +
              (r_miss ? "dR " + num(alt[i]->dR_01) : "dJnr " + num(alt[i]->dJnr_01_pct) + " %") +
              ")";
        c.evidence += ".";
      }
      d.causes.push_back(c);
    }
  }
  std::stable_sort(d.causes.begin(), d.causes.end(),
                   [](const MscrCause& a, const MscrCause& b) { return a.score > b.score; });
  if (d.causes.empty()) {
    MscrCause c;
    c.id = "none";
    c.evidence = measured ? "no replicate is outvoted, the stress dependence is within the "
                            "replicate scatter and the linear law meets the targets"
                          : "no replicate is outvoted (no MSCR data to judge the prediction)";
    d.causes.push_back(c);
  }
  return d;
}

}  // namespace vedem::diagnose
