// vedem fit: fits a material (GK or Burgers law, shift functions) to measured frequency sweeps and
// writes its material file, the fit report, the master curve and plots (commands/fit.hpp).
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "vedem/commands/fit.hpp"

namespace vedem::cli {

namespace {

struct FitArgs {
  FitRunOptions run;
  double tref = 0.0;
  std::string shift;
  bool no_plots = false;
  double alpha = 1.0;
};

void run_fit_command(FitArgs& a, bool tref_given, bool shift_given) {
  a.run.fit.Tref_C = tref_given ? std::optional<double>(a.tref) : std::nullopt;
  a.run.shift_given = shift_given;
  if (shift_given) a.run.fit.shift = a.shift;
  a.run.plots = !a.no_plots;
  if (!global_options().quiet)
    a.run.progress = [](const std::string& line) { std::cerr << line << std::endl; };
  const FitRun run = run_fit(a.run);  // validates the options (--model etc.) before any work
  for (const auto& w : run.warnings) warn("vedem fit", w);
  for (const auto& line : run.lines) say(line);
}

}  // namespace

void register_fit(CLI::App& app) {
  auto args = std::make_shared<FitArgs>();
  CLI::App* sub = app.add_subcommand(
      "fit", "Fits a GK or Burgers material (with TTS shifts) to measured frequency sweeps");
  sub->footer(
      "Data: the measured-data CSV of docs/DESIGN.md section 4, or data/seed002_gk_params.csv "
      "(seed "
      "002's\n"
      "GK table; --material M-0 and --tref 30|50 pick a master curve, used as data at 10 points "
      "per\n"
      "decade). Writes DIR/material.toml (read by vedem curve --material and scenario files), "
      "fit.json\n"
      "(errors per temperature and overall: mean relative error of |G*| and of phase in %, phase "
      "error\n"
      "in deg; shift factors; replicate findings; model-size choice; notes), fit_points.csv,\n"
      "master_curve.csv (data reduced to Tref with the model), master_model.csv and PNG plots\n"
      "(master_Gstar.png, master_phase.png, black_diagram.png; needs gnuplot). Replicates that\n"
      "disagree are scaled onto the reference replicate (reported in fit.json). A progress line "
      "goes to\n"
      "stderr unless --quiet. Nothing is written when the input is bad.\n"
      "Example: vedem fit --data data/tfhrc_ptf_binders_lanes1-5.csv --material ptf-lane-1 --model "
      "auto\n"
      "         --tref 46 --out out/lane1\n");
  add_data_option(sub, args->run.data,
                  "Measured data (CSV), AMPT summary file(s) (a quoted glob such as "
                  "'DIR/*_Sum.csv' is expanded by vedem), or a seed 002 GK parameter table");
  sub->add_option("--material", args->run.fit.material,
                  "Material (the CSV's material column; seed 002: mastic)");
  sub->add_option(
         "--model", args->run.fit.model,
         "burgers | gk (N by BIC) | gk:N (N Kelvin elements) | auto (= gk; N = 1 is Burgers)")
      ->default_str("auto");
  CLI::Option* tref = sub->add_option(
      "--tref", args->tref, "Reference temperature in C (default: the middle measured one)");
  CLI::Option* shift =
      sub->add_option("--shift", args->shift,
                      "free (model-free shift factors) | wlf | arrhenius | none (default: free, or "
                      "none for data at one temperature)")
          ->check(CLI::IsMember({"free", "wlf", "arrhenius", "none"}));
  add_temp_tolerance_option(sub, args->run.fit.temp_tolerance_C);
  sub->add_flag("--vertical-shift", args->run.fit.vertical,
                "Fit vertical shift factors bT as well");
  add_replicates_option(sub, args->run.fit.replicates,
                        "Replicates to fit, e.g. 1 or 1,2 (default: all)");
  sub->add_flag("--refine-shifts", args->run.fit.refine_shifts,
                "Refine the free (and vertical) shifts jointly with the model, and with N by BIC "
                "choose N again "
                "on the joint fits (default: model-free shifts)");
  sub->add_option("--replicate-policy", args->run.fit.replicate_policy,
                  "Disagreeing replicates: scale (onto the reference, default) | exclude")
      ->check(CLI::IsMember({"scale", "exclude"}));
  sub->add_option("--predict", args->run.predict,
                  "Other measured points of the material (same CSV columns) to predict with the "
                  "fitted law, e.g. data/tfhrc_ptf_htpg_lanes1-5.csv: predicted_points.csv and "
                  "fit.json \"predicted\" (errors per temperature, fit shift and WLF)")
      ->check(CLI::ExistingFile);
  sub->add_option(
         "--delta-scenario", args->run.delta_scenario,
         "Scenario whose specimen and plates calibrate delta (one frequency-domain solve at the "
         "lowest "
         "and at the highest reduced frequency); material.toml then holds [dem] delta, alpha")
      ->check(CLI::ExistingFile);
  CLI::Option* alpha =
      sub->add_option("--alpha", args->alpha,
                      "Tangential/normal ratio for the delta calibration (default: the scenario's "
                      "[material] alpha, else 1)");
  sub->add_flag("--no-plots", args->no_plots, "Do not draw the PNG plots");
  sub->add_option("--out", args->run.out_dir, "Output directory (created if missing)")->required();
  sub->add_flag("--overwrite", args->run.overwrite,
                "Replace a previous vedem run in --out: removes only the files its summary.json "
                "lists (a directory holding one is refused without it)");
  sub->callback([args, tref, shift, alpha] {
    if (alpha->count() > 0) args->run.alpha = args->alpha;
    run_fit_command(*args, tref->count() > 0, shift->count() > 0);
  });
}

}  // namespace vedem::cli
