// vedem::diagnose::dem error budget: where the error of the DEM baseline against the data comes
// from, part by part, in seed 002 errors (mean relative |X*| %, phase %, phase deg) over the same
// points of one kind:
//   model_form          the law against the data (law_run.hpp model_form)
//   dem_homogenisation  the DEM against the law (dem_vs_law: packing, plates, inertia)
//   integration         the scenario's time-domain integrator against the exact frequency-domain
//                       answer (integration_check.hpp); zero, with its reason, when nothing was
//                       integrated in time (kind = "frequency" is exact)
//   signal_reading      the change between the last two single cycles of those runs: amplitude
//                       [%] and phase [deg]; not measured (zero) without time-domain runs
//   total               the DEM against the data (dem_vs_data)
// The parts are not additive (each is a mean of absolute values); the total is measured, not
// summed.
#pragma once

#include <string>

#include "vedem/calibrate/fit_errors.hpp"
#include "vedem/diagnose/dem/integration_check.hpp"
#include "vedem/diagnose/dem/law_run.hpp"

namespace vedem::diagnose::dem {

struct ErrorBudget {
  calibrate::ErrorSummary model_form;
  calibrate::ErrorSummary dem_homogenisation;
  bool integration_measured = false;
  std::string integrator;               // "cvode" | "explicit" | "frequency"
  std::string integration_reason;       // what was compared, or why nothing was
  calibrate::ErrorSummary integration;  // n = 0 and zeros when not measured
  bool signal_measured = false;
  double signal_amplitude_pct = 0.0;  // 100 x the largest relative cycle-to-cycle change
  double signal_phase_deg = 0.0;
  calibrate::ErrorSummary total;
};

// The budget of the DEM `baseline` with the integration check made on its bonds.
ErrorBudget error_budget(const DemLawRun& baseline, const DemIntegrationCheck& integration);

}  // namespace vedem::diagnose::dem
