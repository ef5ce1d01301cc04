// vedem::diagnose::dem DEM diagnosis: a macroscopic diagnosis (diagnose/diagnose.hpp) carried to
// the DEM of one scenario's specimen, plates and test (dsr: the data's shear rows in torsion;
// uniaxial: their axial rows in tension-compression). The scenario's [material] is not used: the
// diagnosed laws go in the bonds (alpha from the scenario when it gives one, else 1).
//   baseline, extended   the DEM of each law (law_run.hpp) with its own bonds and delta (bonds.hpp)
//   Model I              with a separate axial chain: bonds calibrated on the specimen
//   (model_I.hpp);
//                        when that succeeds `extended` is their run and `extended_direct` the
//                        direct mapping's
//   aggregate phase      with a solid extended law, dsr only (aggregate_phase.hpp)
//   integration check    the scenario's time-domain integrator on the baseline's bonds
//                        (integration_check.hpp), and with it the error budget (error_budget.hpp)
// Units: Pa, Hz, deg, C, s.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>

#include "vedem/diagnose/dem/aggregate_phase.hpp"
#include "vedem/diagnose/dem/error_budget.hpp"
#include "vedem/diagnose/dem/integration_check.hpp"
#include "vedem/diagnose/dem/law_run.hpp"
#include "vedem/diagnose/dem/model_I.hpp"
#include "vedem/diagnose/diagnose.hpp"
#include "vedem/scenario/scenario.hpp"

namespace vedem::diagnose::dem {

struct DemDiagnosisOptions {
  int frequencies_per_temperature = 10;  // DEM solves per isotherm (>= 2)
  // Aggregate volume fraction of the aggregate-phase DEM, in (0, 1); empty: the scenario's phase
  // "aggregate", else 0.85 (aggregate_skeleton.hpp).
  std::optional<double> aggregate_fraction;
  std::function<void(const std::string&)> progress;  // may be empty
  // vedem::Error naming DemDiagnosisOptions, the field, its value and the rule.
  void validate() const;
};

struct DemDiagnosis {
  std::string scenario;
  bool axial = false;  // a uniaxial scenario, compared with axial rows (else dsr, shear rows)
  std::string bonds_baseline, bonds_extended;  // Model I or II, in words
  std::size_t particles = 0;
  double alpha = 1.0;
  bool inertia = true;
  DemLawRun baseline, extended;
  DemIntegrationCheck integration;
  ErrorBudget budget;                        // of the baseline
  std::optional<DemAggregateRun> aggregate;  // with a solid extended law (dsr)
  // With a separate axial chain: Model I calibrated on the specimen (when done, `extended` is its
  // run and `extended_direct` the direct mapping's).
  std::optional<ModelICalibration> model_I;
  std::optional<DemLawRun> extended_direct;
};

// sc: a dsr or uniaxial scenario, named `scenario_path` in the result and in messages; d: the
// diagnosis, whose points must include rows of the scenario's kind (vedem::Error otherwise).
DemDiagnosis diagnose_dem(const Scenario& sc, const std::string& scenario_path, const Diagnosis& d,
                          const DemDiagnosisOptions& options);

}  // namespace vedem::diagnose::dem
