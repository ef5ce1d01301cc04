// vedem::run_simulation: what `vedem simulate SCENARIO --out DIR` does (docs/DESIGN.md section 4).
// Builds the scenario's specimen and DEM system, then runs its test:
//   dsr / uniaxial: one point per [test] freq_Hz, by [integrator] kind: "frequency" -> the exact
//     steady state (experiment/plate_tests.hpp frequency_point_exact, inertia per [integrator]),
//     "cvode" / "explicit" -> a time-domain run from rest (frequency_point_time);
//   creep / relaxation: creep_test / relaxation_test (time domain) at the output times;
//   mscr: mscr_test (experiment/mscr_test.hpp), one item per seed and temperature, beside the law's
//     exact response to the same ramped load (macro_ramped) and to ideal steps (macro_ideal).
// Each result sits beside the macroscopic law (the [material] law at the test temperature): its
// |G*| (or |E*|) and phase at that frequency, or J(t) / G(t) at that time. With bonded plates and
// one law everywhere the DEM/macro modulus ratio is one constant and the phases agree
// (docs/DESIGN.md section 1, "the identity that verifies everything"). Outputs in DIR, every file
// written atomically; each finished point goes to DIR/items at once and the tables below are
// rewritten at most every SimulateOptions::summary_every_s, so a run that is killed keeps every
// point it finished (--resume rebuilds them):
//   summary.json  inputs (scenario_to_json), version, specimen and system figures, the macro law,
//                 "results" (per frequency: freq_Hz, Gstar_Pa or Estar_Pa, phase_deg, macro_*,
//                 integrator, steps, wall_s, counters; per time for creep/relaxation), integrator
//                 totals, "status" ("running" while points remain, then "complete" or "failed:
//                 ...")
//   results.csv   the results table (mscr: per stress; also mscr_cycles.csv, the three strains of
//                 every cycle, and mscr_curve.csv, the strain-time curve, DEM and law; the item
//                 file holds the curve, summary.json does not)
//   results.png   DEM vs macro |G*| and phase (or J(t) / G(t), or the mscr strain against time),
//                 when [output] plots (gnuplot)
//   particles.vtk when [output] vtk, dsr/uniaxial: every particle's phase, displacement [m] and
//                 average stress tensor [Pa] in the steady state at the last frequency, at the
//                 instant of peak plate motion (from the frequency-domain solution)
//   contacts.vtk  with particles.vtk, the same instant: every contact as a line (bond: centre to
//                 centre; plate contact: centre to contact point) with its force vector [N] and
//                 normal force [N] (positive in tension)
// Nothing is written before the specimen and system are built: bad input leaves nothing.
//
// Work items: one per frequency (dsr/uniaxial) or one creep/relaxation run, for every specimen
// seed ([specimen] seeds: an ensemble) and every test temperature ([test] temperatures_C); item
// ids "f003", "seed7_f003", "T30C_f003", "seed7_T50C_f003", "creep", "seed7_T30C_creep". Each
// item runs on the system of its seed and temperature (the bond laws at that temperature) and
// its entries carry "temp_C" and the macroscopic law's value at that temperature; with several
// temperatures results.csv has a temp_C column (after the seed column of an ensemble), the
// ensemble statistics are per temperature and frequency, summary.json "test" lists
// "temperatures_C" and "macro_model" holds one law per temperature.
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
// summary.json it is a fresh run. The files the old run wrote at its end (plots, VTK) are removed
// (the end of this run writes them again when still asked for). A DIR holding a previous run is
// refused without resume or overwrite (run/output_dir.hpp); a fresh run removes its items'
// checkpoints (DIR/checkpoints/<id>.ckpt) first. summary.json "files" lists every file the run
// wrote, items/ and checkpoints/ included (what --overwrite removes).
// Stop (SimulateOptions::stop_requested true, e.g. on SIGINT/SIGTERM): running time-domain items
// write a checkpoint and stop, no item is started, status becomes "stopped", and Error is thrown
// saying to continue with --resume.
// Progress: a line per finished item, and inside a time-domain item one every
// point_progress_every_s of wall time (simulated time of end time, steps, time left in the point;
// experiment/plate_tests.hpp TestProgress), from whichever rank runs it.
//
// Batch (run_simulation_batch): the items of all scenarios in one queue (threads and ranks,
// lowest frequency first); scenario S.toml writes what run_simulation writes into DIR/S/ (its
// own items/, checkpoints/, --resume check); DIR/summary.json lists the scenarios ("scenarios":
// scenario, name, out_dir, summary, status, test, items, finished, item_inputs, failed_items),
// "work" totals and "status". Two scenarios with the same file stem are an error naming both.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vedem/core/error.hpp"
#include "vedem/scenario/scenario.hpp"

namespace vedem {

struct SimulateOptions {
  std::string out_dir;
  // Called with one line when the system is built and after each finished point (may be empty).
  std::function<void(const std::string&)> progress;
  // Called (rank 0) once with each distinct plausibility warning, e.g. a table shift extrapolated
  // beyond its temperatures (MaterialAtTemperature::warnings), before any item runs; summary.json
  // lists them as "warnings" (may be empty; the program prints them on stderr, also under --quiet).
  std::function<void(const std::string&)> warning;
  bool resume = false;
  // Replace a previous run in out_dir (--overwrite): only the files its summary.json lists
  // (run/output_dir.hpp); without it (and without resume) such a directory is refused.
  bool overwrite = false;
  int threads = 1;                       // compute threads of this process (rank 0)
  std::function<bool()> stop_requested;  // polled often; true: checkpoint and stop (may be empty)
  double point_progress_every_s =
      5.0;  // wall s between progress lines inside a point (0: every advance)
  // Wall s between rewrites of summary.json and results.csv while items finish (0: after every
  // item); they are always rewritten at the end and on stop, and rebuilt from DIR/items on
  // --resume, so no finished item is lost.
  double summary_every_s = 2.0;
  // Throws vedem::Error (run/option_error.hpp form) for an empty out_dir, threads outside
  // [1, 4096], a negative or non-finite point_progress_every_s or summary_every_s, or resume
  // with overwrite.
  void validate() const;
};

// Thrown by rank 0 when the run was stopped on request (everything written, resumable): not a
// failure of one rank, so the CLI lets every rank end normally instead of aborting the MPI job.
class SimulationStopped : public Error {
 public:
  using Error::Error;
};

struct SimulationRun {
  nlohmann::json summary;          // as last written to summary.json
  std::vector<std::string> files;  // written
  std::vector<std::string> lines;  // closing report
  std::size_t summary_writes = 0;  // rewrites of the summary.json files (all studies, batch)
};

// Both validate the options first.
SimulationRun run_simulation(const Scenario& scenario, const SimulateOptions& options);
// Several scenarios in one queue; options.out_dir holds one directory per scenario (its stem).
SimulationRun run_simulation_batch(const std::vector<Scenario>& scenarios,
                                   const SimulateOptions& options);

}  // namespace vedem
