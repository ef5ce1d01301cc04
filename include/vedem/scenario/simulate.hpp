// vedem::run_simulation: what `vedem simulate SCENARIO --out DIR` does (DESIGN.md section 4).
// Builds the scenario's specimen and DEM system, then runs its test:
//   dsr / uniaxial: one point per [test] freq_Hz, by [integrator] kind: "frequency" -> the exact
//     steady state (experiment/plate_tests.hpp frequency_point_exact, inertia per [integrator]),
//     "cvode" / "explicit" -> a time-domain run from rest (frequency_point_time);
//   creep / relaxation: creep_test / relaxation_test (time domain) at the output times.
// Each result sits beside the macroscopic law (the [material] law at the test temperature): its
// |G*| (or |E*|) and phase at that frequency, or J(t) / G(t) at that time. With bonded plates and
// one law everywhere the DEM/macro modulus ratio is one constant and the phases agree (DESIGN.md
// section 1, "the identity that verifies everything").
// Outputs in DIR, every file written atomically and rewritten after each finished point, so a run
// that is killed keeps every point it finished:
//   summary.json  inputs (scenario_to_json), version, specimen and system figures, the macro law,
//                 "results" (per frequency: freq_Hz, Gstar_Pa or Estar_Pa, phase_deg, macro_*,
//                 integrator, steps, wall_s, counters; per time for creep/relaxation), integrator
//                 totals, "status" ("running" while points remain, then "complete" or "failed: ...")
//   results.csv   the results table
//   results.png   DEM vs macro |G*| and phase (or J(t) / G(t)), when [output] plots (gnuplot)
//   particles.vtk when [output] vtk, dsr/uniaxial: every particle's phase, displacement [m] and
//                 average stress tensor [Pa] in the steady state at the last frequency, at the
//                 instant of peak plate motion (from the frequency-domain solution)
// Nothing is written before the specimen and system are built: bad input leaves nothing.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vedem/scenario/scenario.hpp"

namespace vedem {

struct SimulateOptions {
  std::string out_dir;
  // Called with one line when the system is built and after each finished point (may be empty).
  std::function<void(const std::string&)> progress;
};

struct SimulationRun {
  nlohmann::json summary;          // as last written to summary.json
  std::vector<std::string> files;  // written
  std::vector<std::string> lines;  // closing report
};

SimulationRun run_simulation(const Scenario& scenario, const SimulateOptions& options);

}  // namespace vedem
