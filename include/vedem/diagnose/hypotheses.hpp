// vedem::diagnose hypotheses: the causes diagnose() can name for a misfit, and the interface a new
// cause implements. At every step of the search (diagnose.hpp, step 4) diagnose() walks the list
// model_hypotheses() in order; each entry's test looks at the law at the start of the step and
// either does not apply, or returns a Hypothesis: its model-free signature (present or not, with
// the evidence in words) and, when present, the law extended by what the cause calls for, fitted
// (evaluate_extension) and described. diagnose() then cross-validates every evaluated extension
// (held-out temperatures), accepts the best by the BIC rule of diagnose.hpp, re-sizes its chains
// when the entry asks, locates the cause (Where) and goes on from the extended law.
//
// A new cause is one test function (and, if the significant residual bands are not where it
// lives, one locate function) plus one line in model_hypotheses() (src/diagnose/hypotheses.cpp):
//   { "my_cause", test_my_cause, locate_my_cause, {flags} }
// The test must be deterministic, must not apply (return nullopt) once the law already holds its
// extension, and sets only the fields of Hypothesis it owns: signature, evidence, extension,
// signature_where, and the fit fields through evaluate_extension. It may reject its own extension
// after the fit (signature = false with a verdict), e.g. when fitted parameters are unphysical.
// replicate_inconsistency is not in the list: it is tested once, before any law is blamed.
// Units: Pa, Hz, rad/s, deg, C.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "vedem/calibrate/fit_material.hpp"
#include "vedem/diagnose/diagnose.hpp"

namespace vedem::diagnose {

// What every test sees: the data and the parts of the diagnosis fixed before the search.
class DiagnosisContext {
 public:
  const calibrate::Dataset* data = nullptr;  // as given to diagnose() (calibrate selects again)
  const std::vector<DataPoint>* points = nullptr;  // the points fitted (phase > 90 deg left out)
  std::vector<double> T_C;  // measured temperatures, ascending; DataPoint::group indexes them
  NoiseModel noise;         // the noise every chi2 is measured against
  PhysicalChecks checks;    // the model-free checks (physical_checks.hpp)
  DiagnoseOptions options;
  calibrate::ModulusKind primary =
      calibrate::ModulusKind::shear;   // the kind the main law describes
  calibrate::FitOptions baseline_fit;  // calibrate's options of the baseline start (free shifts)
  int inertia_flagged = 0;             // points with phase > 90 deg, left out of every fit

  // calibrate's GK fit (N by BIC) on model-free shifts, with baseline_fit's other options: fitted
  // on first use, then kept (deterministic, so when it is first asked for does not matter).
  const calibrate::FitResult& gk_fit() const;

 private:
  mutable std::optional<calibrate::FitResult> gk_fit_;
};

// Tests one hypothesis against the law at the start of a step (step.current, step.quality,
// step.residuals). nullopt: it does not apply to this law. Else the Hypothesis (its id is set by
// diagnose() from the list entry).
using HypothesisTestFn = std::optional<Hypothesis> (*)(const DiagnosisContext& cx,
                                                       const Step& step);
// Where an accepted cause lives, from its step and the accepted hypothesis (whose fit is the one
// after any re-sizing of its chains).
using LocateFn = Where (*)(const DiagnosisContext& cx, const Step& step,
                           const Hypothesis& accepted);

struct HypothesisTest {
  std::string id;  // the cause's name in every report
  HypothesisTestFn test = nullptr;
  LocateFn locate = nullptr;  // nullptr: where_of(step.residuals), the significant bands
  // May be accepted again at a later step (one cause, its gains summed); otherwise an accepted
  // cause is not tested again.
  bool repeatable = false;
  // Accepting it widens the shear law; causes accepted after it re-size the law by BIC.
  bool widens_law = false;
  // It removes parameters: within the noise it is accepted on any BIC gain, and the held-out chi2
  // may be worse by up to ln(2n), the BIC's price of one parameter.
  bool simplification = false;
  // After it is accepted, a GK shear law (or one widened before) re-earns N by BIC.
  bool resize_shear = false;
  // After it is accepted, the axial chain earns its own N by BIC.
  bool resize_axial = false;
};

// The model hypotheses in the order they are tested and reported (on equal BIC gains the first
// wins): missing_retardation_modes, no_terminal_flow, tts_vertical_shift, inertia,
// normal_shear_mismatch, thermorheological_complexity, nonlinear_relative_shift (diagnose.hpp
// describes each signature and extension).
const std::vector<HypothesisTest>& model_hypotheses();

// ---- tools for tests

// Fits each start (fit_extended), keeps the best by BIC in h.fit, and sets h.evaluated,
// h.delta_bic = BIC(step) - BIC(fit) and h.explained, the fraction of the step's excess chi2
// (chi2 - (2n - k)) that the fit removes (1 when there was no excess and the BIC gains).
void evaluate_extension(const DiagnosisContext& cx, const Step& step, Hypothesis& h,
                        const std::vector<ExtendedModel>& starts);

// The law with extra Kelvin elements at retardation times taus [s], each with a compliance of
// 5 % of the law's |J*| at w = 1/tau (the fit then sizes them).
GKModel with_kelvin_elements(const GKModel& law, const std::vector<double>& taus);

// GK with N by BIC (calibrate::select_gk) on the rows of `kind` reduced with the model's shifts
// (horizontal, vertical and replicate factors), phases above 90 deg clipped to 90.
GKModel gk_by_bic_at_shifts(const std::vector<DataPoint>& points, const ExtendedModel& model,
                            const NoiseModel& noise, calibrate::ModulusKind kind);

// The significant reduced-frequency bands (adjacent ones merged) and temperatures of a residual
// analysis.
Where where_of(const ResidualAnalysis& residuals);

// The data's reduced-frequency range under the model's horizontal shifts [rad/s].
std::pair<double, double> reduced_omega_range(const std::vector<DataPoint>& points,
                                              const ExtendedModel& model);

}  // namespace vedem::diagnose
