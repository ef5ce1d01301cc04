// vedem::diagnose::diagnose_mscr: what an MSCR prediction from sweeps rests on, where it misses
// measured MSCR results, and why (the causes, in the style of diagnosis.json).
//
// What the prediction rests on (no MSCR data needed):
//   - replicates: the prediction from each replicate alone, and from all of them scaled onto the
//     reference replicate (the fit's default) instead of leaving out an outvoted one;
//   - isotherms: the prediction with each isotherm left out in turn;
//   - reduced times: each element's share of Jnr and of the recovered strain at the first stress
//     (the law is a sum of elements: Jnr = sum_i Jnr_i), in bands of retardation time, and
//     whether the data's reduced-frequency range covers the protocol's band at T_test;
//   - protocol edition: 10 conditioning cycles (T 350-14) against none (T 350-19).
// Causes (ranked, the first is the named one; ids as diagnosis.json):
//   replicate_inconsistency   a replicate the others outvote (replicate_consensus.hpp); the shift
//                             of the prediction when it is used as the reference, and with
//                             measured data which of the two is nearer
//   flow_memory_loss          measured stress dependence (Jnr_diff, R_diff beyond the replicate
//   stress_dependent_viscosity  scatter and beyond the linear law's history effect) told apart by
//                             the model-free split of the creep strain e1 / stress = Jnr / (1 - R):
//                             memory loss turns recoverable into permanent strain and leaves
//                             e1 / stress nearly unchanged (d(e1/s) << dJnr), a stress-thinning
//                             dashpot adds the extra flow to the creep strain (d(e1/s) ~ dJnr).
//                             Second kind of evidence: each extension's gain at 3.2 kPa (memory
//                             loss with the shipped gamma_c; thinning with sigma_t fitted here to
//                             the binder's own Jnr_diff, a diagnosis-only fit). The cause named is
//                             the one both kinds of evidence favour; when they disagree the cause
//                             is `unexplained`.
//   unexplained               a remaining miss of the linear law at the first stress beyond the
//                             targets (20 % Jnr, 0.03 R) that none of the above removes
//   none                      nothing significant
// Units: R fractions, Jnr in 1/kPa (as the data file), stresses in Pa.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "vedem/calibrate/mscr_data.hpp"
#include "vedem/calibrate/mscr_prediction.hpp"

namespace vedem::diagnose {

// One alternative calibration and how far it moves the linear prediction at the first stress.
struct MscrSensitivity {
  std::string kind;                       // "replicate" | "isotherm" | "window" | "protocol"
  std::string what;                       // e.g. "replicate 1 alone", "without the 82 C isotherm"
  double R_01 = 0.0, Jnr_01 = 0.0;        // the linear prediction, fraction and 1/kPa
  double dR_01 = 0.0, dJnr_01_pct = 0.0;  // against the baseline prediction
  std::string error;                      // set when this calibration failed (why)
};

// An element's share of the first-stress prediction (linear law).
struct MscrTimeBand {
  double tau_lo_s = 0.0, tau_hi_s = 0.0;  // retardation times; the free dashpot is tau = inf
  double Jnr_share = 0.0;                 // of Jnr at the first stress
  double recovered_share = 0.0;           // of e1 - e10 (recovered strain)
};

struct MscrCause {
  std::string id;
  double score = 0.0;    // larger = more important (the relative error it explains)
  std::string evidence;  // the model-free signature and the gain, in words
  std::string where;     // which stress / replicate / quantity
  // With measured data: the 3.2 kPa misfit (memory_strain_fit.hpp S) before and after the
  // extension (or the first-stress Jnr error for a replicate cause).
  std::optional<double> error_before, error_after;
  bool evidence_agrees = false;  // the two kinds of evidence point the same way
};

struct MscrDiagnosis {
  calibrate::MscrPrediction baseline;
  std::optional<calibrate::MscrSummary> measured;
  std::vector<MscrSensitivity> sensitivities;
  std::vector<MscrTimeBand> time_bands;
  bool data_cover_protocol = false;  // reduced-frequency range covers the protocol band
  // Model-free split of the measured data (with measured data): e1 / stress at both stresses.
  double e1_01 = 0.0, e1_32 = 0.0;  // 1/kPa
  double split_ratio = 0.0;         // d(e1/s) / dJnr (measured)
  double split_ratio_memory = 0.0;  // the same ratio predicted by the memory law
  double thinning_stress_Pa = 0.0;  // sigma_t fitted to Jnr_diff (0: not fitted)
  std::optional<MscrResult> thinning_result;
  std::vector<MscrCause> causes;  // ranked
};

struct MscrDiagnoseOptions {
  bool sensitivities = true;  // the replicate / isotherm / protocol refits (a few seconds each)
};

MscrDiagnosis diagnose_mscr(const calibrate::Dataset& sweeps,
                            const calibrate::MscrPredictionOptions& options,
                            const std::optional<calibrate::MscrSummary>& measured,
                            const MscrDiagnoseOptions& dopt = {});

}  // namespace vedem::diagnose
