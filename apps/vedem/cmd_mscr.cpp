// vedem mscr: the MSCR test (AASHTO T 350) of a binder predicted from its frequency sweeps, linear
// and extended law, compared with measured MSCR results, with the causes of its misses
// (commands/mscr.hpp); or, with --fit-constants, the project's constant fitted on many binders.
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "vedem/commands/mscr.hpp"

namespace vedem::cli {

namespace {

struct MscrArgs {
  MscrRunOptions run;
  double temp = 64.0;
  bool no_plots = false;
};

}  // namespace

void register_mscr(CLI::App& app) {
  auto args = std::make_shared<MscrArgs>();
  CLI::App* sub = app.add_subcommand(
      "mscr",
      "Predicts the MSCR test (T 350) of a binder from its sweeps, linear and extended law");
  sub->footer(
      "Protocol: AASHTO T 350-19, 10 cycles (1 s creep, 9 s recovery) at 0.1 then 3.2 kPa.\n"
      "The binder's GK law is fitted to its sweeps at the MSCR temperature (replicates the others\n"
      "outvote are left out; only the isotherms bracketing it when the isotherms fail the van\n"
      "Gurp-Palmen check); the extended law adds flow-induced memory loss with the constant\n"
      "gamma_cr (a memory strain counted in creep-recovery flow) shipped in\n"
      "data/mscr_constants.toml. --measured results are compared, never fitted.\n"
      "Writes DIR/mscr.json (predicted.linear, predicted.extended, measured, errors, diagnosis),\n"
      "report.md, mscr_curve.csv, mscr_cycles.csv, mscr_strain_*.png, summary.json.\n"
      "--fit-constants fits gamma_cr on every binder of --measured (leave-one-out included) and\n"
      "writes DIR/mscr_constants.toml and constants_fit.json.\n"
      "Example: vedem mscr --data data/tfhrc_ptf_binders_lanes1-5.csv --material ptf-lane-1\n"
      "         --measured data/tfhrc_ptf_mscr_lanes1-5.csv --out out/mscr_lane1");
  add_data_option(sub, args->run.data, "Measured frequency sweeps (CSV) of the binder");
  sub->add_option("--material", args->run.material, "Binder (the sweeps' material column)");
  auto* temp = sub->add_option("--temp", args->temp,
                               "MSCR temperature in C (default: the measured file's, else 64)");
  sub->add_option("--measured", args->run.measured,
                  "Measured MSCR results (CSV with R_0.1kPa_fraction ... Jnr_3.2kPa_1_kPa)")
      ->check(CLI::ExistingFile);
  sub->add_option("--dem", args->run.dem,
                  "Scenario ([test] kind = \"mscr\"): also run the protocol through its DEM "
                  "specimen with the fitted law in every bond, linear and flow-memory bonds")
      ->check(CLI::ExistingFile);
  sub->add_option("--constants", args->run.constants,
                  "Constants file (default: data/mscr_constants.toml of the source tree)")
      ->check(CLI::ExistingFile);
  sub->add_option("--conditioning-cycles", args->run.conditioning_cycles,
                  "Conditioning cycles at the first stress (T 350-19: 0, T 350-14: 10)");
  add_temp_tolerance_option(sub, args->run.temp_tolerance_C);
  sub->add_option("--isotherms", args->run.isotherms,
                  "auto (default: the bracketing isotherms when the isotherms fail the van "
                  "Gurp-Palmen check, else all) | all (every isotherm) | bracket (only those "
                  "bracketing the MSCR temperature: a local TTS window)")
      ->check(CLI::IsMember({"auto", "all", "bracket"}));
  sub->add_flag("--fit-constants", args->run.fit_constants,
                "Fit gamma_cr on every binder of --measured instead of predicting one");
  sub->add_flag("--no-plots", args->no_plots, "Do not draw the PNG plots");
  sub->add_option("--out", args->run.out_dir, "Output directory (created if missing)")->required();
  sub->add_flag("--overwrite", args->run.overwrite, "Replace a previous vedem run in --out");
  sub->callback([args, temp]() {
    MscrArgs& a = *args;
    if (temp->count() > 0) a.run.temp_C = a.temp;
    a.run.plots = !a.no_plots;
    if (!global_options().quiet)
      a.run.progress = [](const std::string& line) { std::cerr << line << std::endl; };
    const MscrRun run = run_mscr(a.run);
    for (const auto& line : run.lines) say(line);
  });
}

}  // namespace vedem::cli
