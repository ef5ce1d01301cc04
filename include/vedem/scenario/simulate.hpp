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
//   contacts.vtk  with particles.vtk, the same instant: every contact as a line (bond: centre to
//                 centre; plate contact: centre to contact point) with its force vector [N] and
//                 normal force [N] (positive in tension)
// Nothing is written before the specimen and system are built: bad input leaves nothing.
//
// Work items: one per frequency (dsr/uniaxial) or one creep/relaxation run, for every specimen
// seed ([specimen] seeds: an ensemble; item ids "f003" or "seed7_f003", "creep", "seed7_creep").
// Items are independent and deterministic; they run in order of increasing frequency (the costly
// low frequencies first) over threads and MPI ranks (work_queue.hpp); results are listed in the
// scenario's order whatever the order they finished in. Each finished item is written to
// DIR/items/<id>.json (atomically) before summary.json and results.csv are rewritten.
// A failing item is recorded with its inputs and the reason ("failed_items") and the others go on.
// summary.json "work": items, finished, ranks, threads, mpi_built, resumed; every item file holds
// its inputs, status ("ok" | "failed"), the rank that ran it, wall_s, cpu_s (the CPU time of the
// thread that ran it) and its results ("entries").
// With an ensemble, results.csv starts with a seed column, every result carries its seed, the
// VTK view is of the first seed's specimen and there is no "identity" headline.
// Ensembles add "ensemble" to summary.json and DIR/ensemble.csv: per frequency (or output time)
// the number of specimens, mean, standard deviation (n - 1 denominator; 0 for one) and range of
// |G*| (|E*|), phase and delta_for_macro = delta x macro / DEM modulus (the delta that matches the
// macroscopic modulus when the modulus scales with delta: one law, rigid plates), or of J / G.
// Checkpoints ([run] checkpoint_every_s, simulated seconds): DIR/checkpoints/<id>.ckpt, written by
// the process that runs the item (with MPI: DIR must be on a file system all ranks share).
// Resume (SimulateOptions::resume): with DIR/summary.json present, its "inputs" must equal the
// scenario's (else an Error names the first key that differs); finished items are read back
// from DIR/items, the others run again, from their checkpoint when one exists. Without
// summary.json it is a fresh run. A fresh run removes DIR/items and DIR/checkpoints first.
// Stop (SimulateOptions::stop_requested true, e.g. on SIGINT/SIGTERM): running time-domain items
// write a checkpoint and stop, no item is started, status becomes "stopped", and Error is thrown
// saying to continue with --resume.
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
  bool resume = false;
  int threads = 1;                       // compute threads of this process (rank 0)
  std::function<bool()> stop_requested;  // polled often; true: checkpoint and stop (may be empty)
};

struct SimulationRun {
  nlohmann::json summary;          // as last written to summary.json
  std::vector<std::string> files;  // written
  std::vector<std::string> lines;  // closing report
};

SimulationRun run_simulation(const Scenario& scenario, const SimulateOptions& options);

}  // namespace vedem
