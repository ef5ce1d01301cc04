// vedem::calibrate replicate analysis: how far replicate frequency sweeps of one material agree.
// For every temperature with two or more replicates, each replicate r is compared point by point
// with the reference replicate (the one measured at the most temperatures, ties to the lowest
// number), the reference interpolated linearly in log10 w (log10|G*| and phase) inside its range:
//   d(w) = log10|G*_r(w)| - log10|G*_ref(w)|,  e(w) = phase_r(w) - phase_ref(w)   [log10 Pa, deg]
//   factor = 10^mean(d)  (r / ref),  phase offset = mean(e)
// The scatter between replicates, the noise estimate of the fits, is what is left once each
// pair's constant offset is removed, pooled over every pair of replicates and temperatures and
// divided by sqrt(2) (two measurements per difference):
//   sigma_log10G^2 = sum (d - mean d)^2 / (2 sum (n - 1)),  sigma_phase likewise   [log10 Pa, deg]
// A replicate disagrees at a temperature when its offset is both statistically real (|mean d| >
// z_critical times its standard error sigma sqrt(2/n)) and larger than the practical tolerance
// (|factor - 1| > tolerance_pct, or |phase offset| > phase_tolerance_deg). Disagreements are
// reported (factor, range, where); what a fit does with them is the caller's explicit choice.
#pragma once

#include <string>
#include <vector>

#include "vedem/calibrate/dataset.hpp"

namespace vedem::calibrate {

struct ReplicateOptions {
  // 10 %: larger than the single-operator repeatability of DSR |G*| on binders (about 3 % CV,
  // 6-7 % between two results in AASHTO T 315 / ASTM D7175), so it flags offsets that are more
  // than specimen-to-specimen variation of one laboratory.
  double tolerance_pct = 10.0;
  double phase_tolerance_deg = 1.0;
  double z_critical = 3.0;
  void validate() const;
};

struct ReplicateComparison {
  double T_C = 0.0;
  int rep = 0, reference_rep = 0;
  int n = 0;            // matched points
  double factor = 1.0;  // 10^mean(d): modulus of rep / modulus of the reference
  double factor_min = 1.0, factor_max = 1.0;  // point-wise range of the ratio
  double phase_offset_deg = 0.0;              // mean(e)
  double phase_offset_min_deg = 0.0, phase_offset_max_deg = 0.0;
  bool modulus_disagrees = false, phase_disagrees = false;
  bool disagrees() const { return modulus_disagrees || phase_disagrees; }
};

// A replicate that disagrees with the reference at one or more temperatures.
struct ReplicateFinding {
  std::string material;
  int rep = 0, reference_rep = 0;
  std::vector<double> T_C;                    // where
  double factor_min = 1.0, factor_max = 1.0;  // of the per-temperature mean factors
  double point_factor_min = 1.0, point_factor_max = 1.0;
  double phase_offset_min_deg = 0.0, phase_offset_max_deg = 0.0;
  std::string text;  // one-line description
};

struct ReplicateReport {
  std::string material;
  std::vector<int> replicates;
  int reference_rep = 0;
  bool has_replicates = false;                       // some temperature has two or more replicates
  double sigma_log10G = 0.0, sigma_phase_deg = 0.0;  // the noise estimate (0 without replicates)
  int noise_dof = 0;
  // The scatter itself exceeds the tolerances (10^sigma_log10G - 1 > tolerance_pct, or
  // sigma_phase_deg > phase_tolerance_deg): the replicates do not agree, and an offset of one of
  // them cannot be told from that scatter, so `findings` may be empty although nothing agrees.
  bool scatter_exceeds_tolerance = false;
  ReplicateOptions options;
  std::vector<ReplicateComparison> comparisons;
  std::vector<ReplicateFinding> findings;
  std::string modulus_symbol = "|G*|";  // "|E*|" when the data are axial rows
  std::string summary() const;          // a few lines
};

// `data`: the points of one material and one modulus kind (inertia-affected points are skipped).
ReplicateReport analyse_replicates(const Dataset& data, const ReplicateOptions& options = {});

}  // namespace vedem::calibrate
