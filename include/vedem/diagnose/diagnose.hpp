// vedem::diagnose::diagnose: discrepancy analysis of a macroscopic law against measured frequency
// sweeps. What the fitted law gets wrong, why (a named cause), the extension that cause calls for,
// and the gain. Steps:
//   1. noise: stated, else the replicate scatter (calibrate/replicates.hpp), else the second
//      differences along frequency of the residuals of a flexible smoother (GK, N by BIC, refitted
//      with each new estimate as weights until it settles; smooth misfit cancels in them):
//      sigma = 1.4826 MAD(r_{i-1} - 2 r_i + r_{i+1}) / sqrt(6)
//      never below the resolution floor (NoiseModel::resolution_*: the recorded precision of the
//      values, or double-precision arithmetic), below which a residual has no sign: exact data
//      generated from the baseline's own law give `none`, not structure made of roundoff
//   2. baseline: the named law (burgers | gk | gk:N) fitted by calibrate::fit_material with free
//      shifts, then refined jointly with the shifts against the noise (extended_model.hpp)
//   3. residuals (residuals.hpp) and model-free checks (physical_checks.hpp)
//   4. replicate_inconsistency first when replicates disagree beyond their scatter; then, while the
//      residuals are beyond the noise, every hypothesis whose model-free signature is present is
//      extended and refitted, and the best by BIC is named when it gains at least delta_bic_min
//      and removes at least explained_fraction_min of the excess chi2 (chi2 - (2n - k)):
//        missing_retardation_modes  structured misfit in reduced-frequency bands; more Kelvin
//                                   elements placed in those bands (or N by BIC on the grid)
//        no_terminal_flow           the phase falls toward low frequency on the warmest sweep;
//                                   the free dashpot dropped (solid GK)
//        tts_vertical_shift         isotherms disagree in phase at equal |G*| (van Gurp-Palmen);
//                                   vertical shift factors bT
//        inertia                    G' falls with frequency (or phase > 90 deg), or, before it
//                                   falls, the phase at the top storage_window frequencies of
//                                   the softest sweep lies above the current law's beyond the
//                                   noise (G' bends: K w^2 lowers G', leaves G''); G* - K w^2
//        normal_shear_mismatch      shear and axial rows whose ratio or phase difference moves
//                                   with frequency; a separate axial chain
//        thermorheological_complexity  adjacent isotherms differ in shape in the van Gurp-Palmen
//                                   plane after the best vertical offset; a second mechanism
//                                   in series, its shift relative to the first linear in T
//        nonlinear_relative_shift   (after the above) the second mechanism's relative shifts,
//                                   fitted free per isotherm, depart from a line in T by more
//                                   than 3 standard errors or leave the window; they stay free
//      Hypotheses with their signature present are tested even when the residuals are within the
//      noise (then the BIC gain alone must reach delta_bic_min). Nothing named and residuals within
//      the noise: `none` (a solid in disguise is still named no_terminal_flow when the plateau is
//      seen and dropping the dashpot costs nothing by BIC); structure that no hypothesis removes is
//      `unexplained`, with where. Vertical shifts are accepted only when they change monotonically
//      with temperature and make the isotherms overlap (van Gurp-Palmen after bT). After a cause
//      is accepted, a GK law (or one already widened) and a new axial chain re-earn N by BIC.
//   Held-out temperatures (cross_validation.hpp): for the current law and every evaluated
//   extension, leave-one-isotherm-out cross-validation (each temperature predicted by the law
//   fitted to the others, its own horizontal shift the only thing fitted to it). The rule: a cause
//   is accepted only when both kinds of evidence agree: the BIC rule above AND the extension
//   predicts the held-out temperatures better, chi2_cv(current) - chi2_cv(extension) > 0 (for the
//   no_terminal_flow simplification within the noise, which removes a parameter: not worse by more
//   than the BIC's price of that parameter, ln(2n)). With one temperature the BIC decides alone.
//   Among the accepted, the largest BIC gain is named. replicate_inconsistency is reported first
//   whatever the models do and is not cross-validated.
//   The hypotheses are a list (hypotheses.hpp, model_hypotheses()): each a test function with the
//   flags that tell the search how to treat it; a new cause is a function there plus one line.
// Units: Pa, Hz, rad/s, deg, C.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "vedem/calibrate/dataset.hpp"
#include "vedem/calibrate/fit_material.hpp"
#include "vedem/calibrate/replicates.hpp"
#include "vedem/diagnose/cross_validation.hpp"
#include "vedem/diagnose/extended_model.hpp"
#include "vedem/diagnose/physical_checks.hpp"
#include "vedem/diagnose/residuals.hpp"

namespace vedem::diagnose {

struct DiagnoseOptions {
  std::string material;           // "" = the file's only material
  std::string model = "burgers";  // burgers | gk | gk:N
  std::optional<double> Tref_C;   // default: the middle measured temperature
  // A stated noise model (used instead of the replicate scatter when given): standard deviation
  // of |G*| in % and of the phase in deg.
  std::optional<double> noise_Gstar_pct, noise_phase_deg;
  double delta_bic_min = 10.0;  // "very strong" evidence on the Kass-Raftery scale
  double explained_fraction_min = 0.5;
  int max_steps = 6;
  int max_added_elements = 3;
  bool held_out_temperatures = true;  // leave-one-isotherm-out cross-validation as evidence
  ResidualOptions residual_options;
  PhysicalCheckOptions check_options;
  ExtendedFitOptions fit_options;
  void validate() const;  // throws vedem::Error naming the field, its value and the rule
};

struct Where {
  std::vector<std::pair<double, double>> reduced_freq_Hz;  // bands of aT f
  std::vector<double> T_C;
  std::vector<std::pair<double, double>> freq_Hz;  // measured frequencies (inertia)
  std::string text;
};

struct Hypothesis {
  std::string id;
  bool signature = false;  // the model-free evidence is present
  std::string evidence;    // words: the signature, or why it is absent
  std::string extension;   // words: what was added
  bool evaluated = false;
  std::optional<ExtendedFit> fit;
  double delta_bic = 0.0;  // BIC(current) - BIC(extended): > 0 favours the extension
  double explained = 0.0;  // fraction of the excess chi2 removed
  CrossValidation cv;      // of the extension (held-out temperatures)
  double cv_gain = 0.0;    // chi2_cv(current) - chi2_cv(extension): > 0 favours the extension
  bool cv_agrees = true;   // the held-out temperatures agree with the BIC (or were not available)
  bool accepted = false;
  std::string verdict;    // one line
  Where signature_where;  // where the test located its signature itself (else empty)
};

struct Step {
  ExtendedModel current;
  FitQuality quality;
  ResidualAnalysis residuals;
  CrossValidation cv;  // of the current law (done when some hypothesis was evaluated)
  std::vector<Hypothesis> hypotheses;
  int accepted = -1;  // index into hypotheses
};

struct Cause {
  std::string id, evidence, extension;
  Where where;
  double score = 0.0;  // the BIC gain (0 for none / unexplained)
  calibrate::ErrorSummary errors_before, errors_after;
  double bic_before = 0.0, bic_after = 0.0;
  bool cv_done = false;
  double cv_before = 0.0, cv_after = 0.0;  // held-out chi2 of the law before and of the extension
  int cv_n = 0;
};

struct TemperatureErrorPair {
  double T_C = 0.0;
  calibrate::ErrorSummary before, after;
};

struct Diagnosis {
  std::string material, source, modulus, model_name;
  // "|G*|" when shear rows are present (they are primary), "|E*|" for axial-only data
  std::string modulus_symbol = "|G*|";
  NoiseModel noise;
  calibrate::ReplicateReport replicates;
  PhysicalChecks checks;
  ExtendedFit baseline;
  ResidualAnalysis baseline_residuals;
  std::vector<Step> steps;
  std::vector<Cause> causes;  // ranked; the first is the named cause
  ExtendedModel extended;
  FitQuality extended_quality;
  ExtendedFit extended_fit;  // the same, with its iteration report and standard errors
  ResidualAnalysis extended_residuals;
  std::vector<TemperatureErrorPair> per_temperature;
  std::vector<DataPoint> points;  // what was fitted
  std::vector<std::string> notes;
  double seconds = 0.0;
  std::string summary() const;  // human-readable, a dozen lines
};

Diagnosis diagnose(const calibrate::Dataset& data, const DiagnoseOptions& options);

}  // namespace vedem::diagnose
