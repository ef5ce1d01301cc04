// vedem specimen: builds the specimen a scenario describes and writes it with its summary.
#include <CLI/CLI.hpp>
#include <csignal>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "vedem/commands/specimen.hpp"

namespace vedem::cli {

namespace {

volatile std::sig_atomic_t g_specimen_stop = 0;
extern "C" void on_specimen_stop_signal(int) { g_specimen_stop = 1; }

}  // namespace

void register_specimen(CLI::App& app) {
  auto args = std::make_shared<SpecimenOptions>();
  CLI::App* sub = app.add_subcommand("specimen", "Builds the specimen a scenario file describes");
  sub->footer(
      "Reads [specimen] (cubic array or random Laguerre packing, phases) and [material] of the\n"
      "scenario, builds the specimen and writes DIR/specimen.txt, DIR/specimen.vtk and\n"
      "DIR/summary.json (inputs, counts, porosity and wall time of random packings, version), and\n"
      "assembles the DEM system of the scenario's material: state size (positions, velocities,\n"
      "internal variables), Jacobian nonzeros, and the wall time of one assembly (best and mean of "
      "3)\n"
      "and of one right-hand-side evaluation (best and mean of 5), in summary.json \"system\".\n"
      "Example: vedem specimen examples/cubic_small_dsr.toml --out out/cubic\n");
  sub->add_option("scenario", args->scenario, "Scenario file (TOML)")->required();
  sub->add_option("--out", args->out_dir, "Output directory (created if missing)")->required();
  sub->add_flag("--overwrite", args->overwrite,
                "Replace a previous vedem run in --out: removes only the files its summary.json "
                "lists (a directory holding one is refused without it)");
  sub->callback([args] {
    // SIGINT / SIGTERM stop a random packing within a second (nothing is written then).
    g_specimen_stop = 0;
    std::signal(SIGINT, on_specimen_stop_signal);
    std::signal(SIGTERM, on_specimen_stop_signal);
    args->stop_requested = [] { return g_specimen_stop != 0; };
    if (!global_options().quiet)
      args->progress = [](const std::string& line) { std::cerr << line << std::endl; };
    for (const auto& line : run_specimen(*args).lines) say(line);
  });
}

}  // namespace vedem::cli
