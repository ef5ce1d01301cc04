// vedem diagnose: where a fitted law disagrees with measured sweeps, the named cause, the extended
// law and the gain (commands/diagnose.hpp).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "vedem/commands/diagnose.hpp"
#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/timing.hpp"

namespace vedem::cli {

namespace {

struct DiagnoseArgs {
  DiagnoseRunOptions run;
  double tref = 0.0, noise_G = 0.0, noise_phase = 0.0, aggregate_fraction = 0.0;
  bool no_plots = false;
};

// An error summary in words for the DEM of one test: ErrorSummary::text() names the modulus |G*|;
// a uniaxial scenario's errors are of |E*| (the axial rows).
std::string dem_errors_text(const calibrate::ErrorSummary& e, bool axial) {
  std::string t = e.text();
  if (axial && t.rfind("|G*|", 0) == 0) t.replace(0, 4, "|E*|");
  return t;
}

void run_diagnose_command(DiagnoseArgs& a, bool tref_given, bool noise_G_given,
                          bool noise_phase_given) {
  a.run.diagnose.Tref_C = tref_given ? std::optional<double>(a.tref) : std::nullopt;
  if (noise_G_given) a.run.diagnose.noise_Gstar_pct = a.noise_G;
  if (noise_phase_given) a.run.diagnose.noise_phase_deg = a.noise_phase;
  a.run.plots = !a.no_plots;
  a.run.diagnose.validate();
  const auto t0 = std::chrono::steady_clock::now();
  if (!global_options().quiet)
    a.run.progress = [](const std::string& line) { std::cerr << line << std::endl; };
  const DiagnoseRun run = run_diagnose(a.run);
  for (const auto& w : run.warnings) warn("vedem diagnose", w);
  const double wall = seconds_since(t0);
  const auto& d = run.diagnosis;
  say("vedem diagnose: " + run.data_description);
  say("  noise (" + d.noise.source + "): " + d.modulus_symbol + " " +
      format_significant(100 * std::expm1(d.noise.sigma_lnG), 3) + " %, phase " +
      format_significant(d.noise.sigma_phase_rad / kRadPerDeg, 3) + " deg");
  say("  baseline " + d.baseline.model.describe() + ": " +
      d.baseline.quality.errors.text(d.modulus_symbol.c_str()));
  for (std::size_t i = 0; i < d.causes.size(); ++i) {
    const auto& c = d.causes[i];
    say("  cause " + std::to_string(i + 1) + ": " + c.id + " (BIC gain " +
        format_significant(c.score, 3) + "), where: " + c.where.text);
    if (!c.extension.empty()) say("    extension: " + c.extension);
  }
  say("  extended " + d.extended.describe() + ": " +
      d.extended_quality.errors.text(d.modulus_symbol.c_str()));
  for (const auto* dem : {&run.dem, &run.dem_uniaxial}) {
    if (!*dem) continue;
    const auto& m = **dem;
    say(std::string("  DEM ") + (m.axial ? "uniaxial " : "") + m.scenario + " (" +
        std::to_string(m.particles) + " particles): delta " +
        format_significant(m.baseline.delta, 3) + " (baseline), " +
        format_significant(m.extended.delta, 3) + " (extended)");
    const auto text = [&m](const calibrate::ErrorSummary& e) {
      return dem_errors_text(e, m.axial);
    };
    say("    budget: model form " + text(m.baseline.model_form));
    say("            DEM homogenisation " + text(m.baseline.dem_vs_law));
    say("            integration " +
        (m.integration.measured ? text(m.integration.error) : "0 (" + m.integration.reason + ")"));
    say("    DEM baseline " + text(m.baseline.dem_vs_data));
    say("    DEM extended " + text(m.extended.dem_vs_data));
    if (m.aggregate) {
      const auto& ag = *m.aggregate;
      if (ag.done)
        say("    DEM aggregate phase (fraction " +
            format_significant(ag.volume_fraction_achieved, 3) + ", c " +
            format_significant(ag.c, 3) + ", E_a " + format_significant(ag.E_a_Pa, 3) + " Pa) " +
            text(ag.run.dem_vs_data));
      else
        say("    DEM aggregate phase not run: " + ag.reason);
    }
  }
  say("  " + run.plot_note);
  say("  wrote " + a.run.out_dir + "/{diagnosis.json, report.md, points.csv, curves.csv" +
      (run.files.size() > 4 ? ", ...}" : "}") + " in " + format_significant(wall, 3) + " s");
}

}  // namespace

void register_diagnose(CLI::App& app) {
  auto args = std::make_shared<DiagnoseArgs>();
  CLI::App* sub = app.add_subcommand("diagnose",
                                     "Shows where a fitted law disagrees with measured sweeps, "
                                     "names the cause, extends the law and "
                                     "measures the gain");
  sub->footer(
      "Data: the measured-data CSV of docs/DESIGN.md section 4. The named law (burgers, gk with N "
      "by "
      "BIC, or\n"
      "gk:N) is fitted with free shift factors; its residuals are judged against the replicate "
      "scatter (or\n"
      "--noise-gstar-pct and --noise-phase-deg), for size and for structure (runs, "
      "reduced-frequency and\n"
      "temperature bands), beside model-free checks (G' must not fall with frequency, "
      "Booij-Thoone,\n"
      "van Gurp-Palmen overlap, low-frequency plateau, shear/axial ratio). Each cause whose "
      "signature is\n"
      "present is tested by its extension (more Kelvin elements, solid GK, vertical shifts, "
      "inertia term\n"
      "G* - K w^2, separate axial chain, replicate factors), accepted only when the BIC and\n"
      "leave-one-isotherm-out cross-validation (held-out temperatures) agree, and ranked by BIC;\n"
      "causes: replicate_inconsistency, missing_retardation_modes, no_terminal_flow, "
      "tts_vertical_shift,\n"
      "inertia, normal_shear_mismatch, none, unexplained. Writes DIR/diagnosis.json, report.md, "
      "points.csv, curves.csv,\n"
      "extended_material.toml and PNG plots (gnuplot).\n"
      "--dem S.toml: the DEM of both laws on the scenario's specimen and plates (its "
      "[material] is\n"
      "not read: the fitted law goes in every bond, alpha from the scenario or 1): delta "
      "calibrated at\n"
      "Tref (one quasi-static solve), frequency-domain DEM with inertia at up to "
      "--dem-frequencies\n"
      "physical frequencies per isotherm, and the error budget in seed 002 units over the shear "
      "points:\n"
      "model form (law vs data), DEM homogenisation (DEM vs law), integration (the scenario's "
      "cvode or\n"
      "explicit integrator vs exact at two frequencies; 0 for kind = frequency) and signal reading "
      "(cycle\n"
      "changes; not measured in the frequency domain), also as error_budget.csv and\n"
      "diagnose_error_budget.png. With a solid extended law (no_terminal_flow) also the DEM of a\n"
      "two-phase specimen whose plateau an elastic aggregate skeleton carries (volume fraction\n"
      "--dem-aggregate-fraction, else the scenario's phase \"aggregate\", else 0.85; dsr only).\n"
      "A uniaxial scenario (--dem given twice: one dsr, one uniaxial) is compared in the same way\n"
      "with the axial rows (|E*|; error_budget_uniaxial.csv); a law with a separate axial chain\n"
      "takes seed 000's Model I bonds: a normal and a tangential bond law calibrated on each\n"
      "specimen so that its DEM gives G* in torsion and E* in axial loading, else (no passive\n"
      "bonds can) normal chains from the axial law and tangential chains from the shear law.\n"
      "Example: vedem diagnose --data data/tfhrc_ptf_binders_lanes1-5.csv --material ptf-lane-1 "
      "--model gk\n"
      "         --tref 46 --out out/diagnose_lane1\n"
      "         (add --dem examples/diagnose_dem_lane1.toml for the DEM baseline and its "
      "budget)\n");
  add_data_option(sub, args->run.data,
                  "Measured data (CSV), or AMPT summary file(s) (a quoted glob such as "
                  "'DIR/*_Sum.csv' is expanded by vedem)");
  add_temp_tolerance_option(sub, args->run.temp_tolerance_C);
  add_replicates_option(sub, args->run.replicates,
                        "Diagnose only these replicates, e.g. 1 or 2,3 (default: all)");
  sub->add_option("--material", args->run.diagnose.material,
                  "Material (the CSV's material column)");
  sub->add_option("--model", args->run.diagnose.model,
                  "Baseline law: burgers | gk (N by BIC) | gk:N")
      ->default_str("burgers");
  CLI::Option* tref = sub->add_option(
      "--tref", args->tref, "Reference temperature in C (default: the middle measured one)");
  CLI::Option* ng =
      sub->add_option("--noise-gstar-pct", args->noise_G,
                      "Stated noise: standard deviation of |G*| in % (with --noise-phase-deg)");
  CLI::Option* np = sub->add_option("--noise-phase-deg", args->noise_phase,
                                    "Stated noise: standard deviation of the phase in deg");
  sub->add_option("--predict", args->run.predict,
                  "Other measured points of the material (CSV, e.g. grading checks) to predict "
                  "with the baseline and the extended law: diagnosis.json \"predicted\", "
                  "predicted_points_baseline.csv, predicted_points_extended.csv")
      ->check(CLI::ExistingFile);
  sub->add_option("--dem", args->run.dem_scenarios,
                  "Scenario for a DEM baseline and its error budget (specimen, plates, test): dsr "
                  "(shear rows) or uniaxial (axial rows); give it twice for one of each");
  sub->add_option("--dem-frequencies", args->run.dem_frequencies_per_temperature,
                  "DEM solves per isotherm (log-spaced physical frequencies, >= 2)")
      ->default_str("10");
  CLI::Option* agg = sub->add_option(
      "--dem-aggregate-fraction", args->aggregate_fraction,
      "Aggregate volume fraction of the aggregate-phase DEM (no_terminal_flow), in (0, 1)");
  sub->add_flag("--no-plots", args->no_plots, "Do not draw the PNG plots");
  sub->add_option("--out", args->run.out_dir, "Output directory (created if missing)")->required();
  sub->add_flag("--overwrite", args->run.overwrite,
                "Replace a previous vedem run in --out: removes only the files its summary.json "
                "lists (a directory holding one is refused without it)");
  sub->callback([args, tref, ng, np, agg] {
    if (agg->count() > 0) args->run.dem_aggregate_fraction = args->aggregate_fraction;
    run_diagnose_command(*args, tref->count() > 0, ng->count() > 0, np->count() > 0);
  });
}

}  // namespace vedem::cli
