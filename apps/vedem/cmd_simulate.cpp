// vedem simulate: runs the test a scenario file describes on its DEM specimen
// (commands/simulate.hpp) and writes summary.json, results.csv, a plot and a particle VTK.
#include <CLI/CLI.hpp>
#include <csignal>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "vedem/commands/simulate.hpp"
#include "vedem/run/work_queue.hpp"
#include "vedem/scenario/scenario.hpp"

namespace vedem::cli {

namespace {

struct SimulateArgs {
  std::vector<std::string> scenarios;
  std::string out;
  bool resume = false, overwrite = false;
  int threads = 1;
};

// SIGINT / SIGTERM: ask the run to checkpoint and stop (simulate.hpp); a second signal is not
// waited for by anything but the same flag.
volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop_signal(int) { g_stop = 1; }

}  // namespace

void register_simulate(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* sub = app.add_subcommand(
      "simulate",
      "Runs the scenario's DSR, uniaxial, creep or relaxation test on its DEM specimen");
  sub->footer(
      "[test] kind dsr/uniaxial: one point per freq_Hz with [integrator] kind frequency (exact "
      "steady\n"
      "state), cvode (implicit BDF + KLU) or explicit (velocity Verlet); creep/relaxation: time "
      "domain.\n"
      "Writes DIR/summary.json (inputs, version, per point freq_Hz, Gstar_Pa or Estar_Pa, "
      "phase_deg,\n"
      "the macroscopic law's value, integrator, steps, wall_s and counters), DIR/results.csv, "
      "with\n"
      "[output] plots DIR/results.png (DEM vs macro), with [output] vtk DIR/particles.vtk (phase,\n"
      "displacement, stress tensor). summary.json and results.csv are rewritten at most every 2 "
      "s\n"
      "(each finished point goes to DIR/items at once), so a killed run keeps what it finished.\n"
      "A DIR holding a previous run is refused without --resume or --overwrite. One progress line\n"
      "per point on stderr unless --quiet.\n"
      "Work items (frequency points x [specimen] seeds, or one creep/relaxation run per seed) are\n"
      "independent: --threads N runs N at a time; `mpirun -n R vedem simulate ...` spreads them "
      "over\n"
      "R ranks (rank 0 hands them out and writes the files). Each finished item goes to\n"
      "DIR/items/<id>.json; [run] checkpoint_every_s (simulated s) checkpoints time-domain runs "
      "in\n"
      "DIR/checkpoints; SIGINT/SIGTERM write a checkpoint and stop; --resume continues (the "
      "scenario\n"
      "must be unchanged). [specimen] seeds = [...] adds ensemble statistics (DIR/ensemble.csv);\n"
      "[test] temperatures_C = [...] runs the test at each temperature (items per temperature).\n"
      "Inside a time-domain point a progress line every 5 s (simulated time, steps, time left).\n"
      "Several scenarios (a batch): all their items in one queue; scenario S.toml writes its "
      "usual\n"
      "files into DIR/S/ and DIR/summary.json lists the scenarios, their items and failures.\n"
      "Example: vedem simulate examples/cubic_small_dsr.toml --out out/cubic_sim\n");
  sub->add_option("scenario", args->scenarios,
                  "Scenario file(s) (TOML); several: a batch, one directory each in --out")
      ->required();
  sub->add_option("--out", args->out, "Output directory (created if missing)")->required();
  sub->add_flag(
      "--resume", args->resume,
      "Continue the run in --out: skip finished items, restart the others from their checkpoints "
      "(a fresh run when --out holds no summary.json)");
  sub->add_flag("--overwrite", args->overwrite,
                "Replace a previous run in --out: removes only the files its summary.json lists "
                "(a directory holding one is refused without --resume or --overwrite)");
  sub->add_option("--threads", args->threads,
                  "Work items run at the same time in this process (default 1)")
      ->check(CLI::Range(1, 4096));
  sub->callback([args] {
    SimulateOptions o;
    o.out_dir = args->out;
    o.resume = args->resume;
    o.overwrite = args->overwrite;
    o.threads = args->threads;
    g_stop = 0;
    std::signal(SIGINT, on_stop_signal);
    std::signal(SIGTERM, on_stop_signal);
    o.stop_requested = [] { return g_stop != 0; };
    o.warning = [](const std::string& w) { warn("vedem simulate", w); };
    if (!global_options().quiet)
      o.progress = [](const std::string& line) { std::cerr << line << std::endl; };
    SimulationRun run;
    try {
      if (args->scenarios.size() == 1) {
        run = run_simulation(read_scenario(args->scenarios.front()), o);
      } else {
        std::vector<Scenario> scenarios;
        for (const auto& f : args->scenarios) scenarios.push_back(read_scenario(f));
        run = run_simulation_batch(scenarios, o);
      }
    } catch (const SimulationStopped&) {
      throw;  // stopped on request: every rank ends normally (rank 0 wrote everything)
    } catch (const std::exception& e) {
      // With MPI, the other ranks may wait for this one: say why, then end them all.
      if (process_world().mpi) {
        std::cerr << "vedem simulate: error (rank " << process_world().rank << "): " << e.what()
                  << std::endl;
        abort_world(1);
      }
      throw;
    }
    for (const auto& line : run.lines) say(line);
  });
}

}  // namespace vedem::cli
