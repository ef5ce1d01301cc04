// vedem bench: the benchmarks of issue 8 (commands/bench.hpp): implicit vs explicit vs frequency
// domain on seed 002's specimen, linear solvers side by side, scaling; a table on stdout and
// DIR/bench.json (machine, version, load beside every timing).
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "commands.hpp"
#include "vedem/commands/bench.hpp"
#include "vedem/core/error.hpp"
#include "vedem/run/work_queue.hpp"

namespace vedem::cli {

void register_bench(CLI::App& app) {
  auto opt = std::make_shared<BenchOptions>();
  opt->out_dir = "out/bench";
  CLI::App* sub = app.add_subcommand(
      "bench", "Benchmarks: CVODE vs explicit vs frequency domain, linear solvers, scaling");
  sub->footer(
      "Seed 002's 3642-particle Laguerre specimen, GK9 M-0 at 30 C, DSR at 0.01..100 Hz: "
      "frequency-domain\n"
      "solve, CVODE points (condensed; KLU full measured on 500 particles, projected on 3642), "
      "explicit\n"
      "Verlet cost (projected from its measured cost per step), speedup at equal accuracy, 1e4 s "
      "creep,\n"
      "linear solvers on one Newton matrix, scaling over 500..60000 particles, a 31-point sweep in "
      "the\n"
      "frequency domain and (cvode_sweep) measured with CVODE. A full run takes about 20 min on an "
      "idle\n"
      "2-core machine (the cvode_sweep section 4 min under mpirun -n 2, 8 min in one process); "
      "--quick\n"
      "(500 particles, a subset) under a minute. Timings are only reference timings on an "
      "otherwise\n"
      "idle machine: the load is recorded.\n"
      "mpirun -n N vedem bench ...: the CVODE points of the cvode and cvode_sweep sections are "
      "spread over\n"
      "the ranks (OPENBLAS_NUM_THREADS=1 per rank on a shared node); rank 0 writes bench.json.\n");
  sub->add_flag("--quick", opt->quick,
                "A small subset on a 500-particle specimen (under 2 minutes)");
  sub->add_option("--out", opt->out_dir, "Output directory (created if missing)")
      ->default_str("out/bench");
  sub->add_flag("--overwrite", opt->overwrite,
                "Replace a previous vedem run in --out: removes only the files its summary.json "
                "lists (a directory holding one, or a bench.json, is refused without it)");
  sub->add_option(
         "--sections", opt->sections,
         "Only these sections: frequency, solvers, cvode, explicit, creep, peer, accuracy, sweep, "
         "cvode_sweep, scaling, mscr, scaling_amg")
      ->delimiter(',');
  sub->add_option("--scaling-particles", opt->scaling_particles,
                  "Particle counts of the scaling section")
      ->delimiter(',');
  sub->add_option("--scaling-cvode-max", opt->scaling_cvode_max_particles,
                  "Largest particle count of the scaling section that gets a CVODE point (default "
                  "15000, quick 500)");
  sub->add_option(
      "--scaling-solves-max", opt->scaling_solves_max_particles,
      "Largest particle count of the scaling_amg section that gets the condensed-matrix "
      "solves (default: every count)");
  sub->add_option("--particles", opt->specimen_particles,
                  "Particles of the bench specimen (default 3642, quick 500; same cell size)");
  sub->callback([opt] {
    const bool root = process_world().rank == 0;
    if (!global_options().quiet && root)
      opt->progress = [](const std::string& line) { std::cout << line << std::endl; };
    const BenchRun run = run_bench(*opt);
    if (!root) return;
    std::ostringstream s;
    s << "vedem bench: done in " << static_cast<long>(run.wall_s) << " s; " << opt->out_dir
      << "/bench.json";
    say(s.str());
  });
}

}  // namespace vedem::cli
