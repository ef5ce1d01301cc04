// vedem simulate: runs the test a scenario file describes on its DEM specimen
// (scenario/simulate.hpp) and writes summary.json, results.csv, a plot and a particle VTK.
#include <iostream>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "vedem/scenario/scenario.hpp"
#include "vedem/scenario/simulate.hpp"

namespace vedem::cli {

namespace {

struct SimulateArgs {
  std::string scenario;
  std::string out;
};

}  // namespace

void register_simulate(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* sub = app.add_subcommand("simulate", "Runs the scenario's DSR, uniaxial, creep or relaxation test on its DEM specimen");
  sub->footer(
      "[test] kind dsr/uniaxial: one point per freq_Hz with [integrator] kind frequency (exact steady\n"
      "state), cvode (implicit BDF + KLU) or explicit (velocity Verlet); creep/relaxation: time domain.\n"
      "Writes DIR/summary.json (inputs, version, per point freq_Hz, Gstar_Pa or Estar_Pa, phase_deg,\n"
      "the macroscopic law's value, integrator, steps, wall_s and counters), DIR/results.csv, with\n"
      "[output] plots DIR/results.png (DEM vs macro), with [output] vtk DIR/particles.vtk (phase,\n"
      "displacement, stress tensor). Both files are rewritten after every finished point, so a killed\n"
      "run keeps what it finished. One progress line per point on stderr unless --quiet.\n"
      "Example: vedem simulate examples/cubic_small_dsr.toml --out out/cubic_sim\n");
  sub->add_option("scenario", args->scenario, "Scenario file (TOML)")->required();
  sub->add_option("--out", args->out, "Output directory (created if missing)")->required();
  sub->callback([args] {
    SimulateOptions o;
    o.out_dir = args->out;
    if (!global_options().quiet) o.progress = [](const std::string& line) { std::cerr << line << std::endl; };
    const SimulationRun run = run_simulation(read_scenario(args->scenario), o);
    for (const auto& line : run.lines) say(line);
  });
}

}  // namespace vedem::cli
