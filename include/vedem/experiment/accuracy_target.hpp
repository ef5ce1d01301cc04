// vedem::AccuracyTarget and cvode_rtol_for: the error a run is asked to stay within, and the CVODE
// relative tolerance chosen for it when a scenario says rtol = "auto".
//
// The rule rests on a measured law, not on a guess: the error of a CVODE plate test (against the
// exact answer: the frequency-domain solve for a DSR point, a tightly converged run for a history)
// grows about in proportion to rtol, with a constant that depends on the test:
//   phase error <= C_phase(f) rtol [deg],  |G*| error <= C_rel(f) rtol [-]   (DSR, uniaxial)
//   compliance or modulus error <= C_history rtol [-]                     (creep, relaxation)
// The constants are the largest ratios error / rtol measured by `vedem bench --sections accuracy`
// on the seed 002 specimen (3642 particles, GK9 M-0 at 30 C) and on its 500-particle version,
// rtol 1e-6 .. 3e-4 (the figures are in accuracy_target.cpp), as an envelope: the error is not
// strictly proportional (at 0.01 Hz error / rtol ranges 1.3e4 - 2.3e4 deg), so C is the largest
// ratio, and the rule is conservative by up to that spread. C_phase and C_rel rise steeply towards
// low frequency; between the measured frequencies (0.01, 1, 100 Hz) they are interpolated
// linearly in log f - log C and held constant outside. rtol is then
//   rtol = budget_fraction min(accuracy_deg / C_phase(f), accuracy_rel / C_rel(f))
// clamped to [1e-9, 3e-4] (above 3e-4 the errors stop following the law: 1.4 deg at 1 Hz with
// 1e-3). budget_fraction = 1/2 leaves the other half of the target to what rtol does not control
// (the start-up transient left in the cycles read, ~2e-4 deg and 1.5e-5 at 100 Hz). For a study
// of several frequencies the lowest decides (one rtol per study). For a history the law holds
// with the tolerance scales taken from the response at t1, not at the end of the run
// (history_strain_scale in vedem simulate): scaled by the end, atol is far above the early
// response and J(1e-3 s) came out 5 % wrong at rtol 1e-6.
#pragma once

#include <optional>
#include <vector>

namespace vedem {

struct AccuracyTarget {
  std::optional<double> phase_deg;  // phase error [deg] (dsr, uniaxial)
  std::optional<double> rel;        // relative |G*|, |E*| (dsr, uniaxial), J or G(t) (histories)
  void validate() const;            // at least one; each positive and finite
};

// The measured law's constants at frequency f [Hz] (dynamic tests).
double cvode_phase_error_per_rtol_deg(double freq_Hz);
double cvode_modulus_error_per_rtol(double freq_Hz);
// ... and for creep and relaxation histories (relative).
double cvode_history_error_per_rtol();

inline constexpr double kCvodeAccuracyBudget = 0.5;
inline constexpr double kCvodeMaxAutoRtol = 3e-4;

// The rtol for a dynamic test at the frequencies `freq_Hz` (the lowest decides), or for a history
// (freq_Hz empty). Throws vedem::Error for an invalid target, or a history target without rel.
double cvode_rtol_for(const AccuracyTarget& target, const std::vector<double>& freq_Hz);

}  // namespace vedem
