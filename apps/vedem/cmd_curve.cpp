// vedem curve: the analytic model of a material file at a list of frequencies, as CSV.
#include <CLI/CLI.hpp>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "vedem/commands/curve.hpp"

namespace vedem::cli {

void register_curve(CLI::App& app) {
  auto args = std::make_shared<CurveOptions>();
  auto temp_C = std::make_shared<double>(0.0);
  CLI::App* sub = app.add_subcommand(
      "curve", "The analytic model of a material file at given frequencies (CSV)");
  sub->footer(
      "Writes the columns freq_Hz,omega_rad_s,Gstar_Pa,phase_deg,Gp_Pa,Gpp_Pa,Jp_1_Pa,Jpp_1_Pa\n"
      "(G* = G' + i G'', J* = 1/G* = J' - i J'', 17 significant digits). With --temp the model is\n"
      "shifted by the material's [shift] function (and [shift.vertical] when present).\n"
      "Example: vedem curve --material m.toml --freq-hz 0.01:100:41 --out curve.csv\n");
  sub->add_option("--material", args->material, "Material file (TOML)")->required();
  sub->add_option(
         "--freq-hz", args->freq_hz,
         "Frequencies in Hz: a comma-separated list (0.1,1,10) or LO:HI:N (N log-spaced points, "
         "LO and HI included)")
      ->required();
  CLI::Option* temp = sub->add_option(
      "--temp", *temp_C, "Temperature in C (default: the material's reference temperature)");
  sub->add_option("--out", args->out, "Output CSV file (written atomically)")->required();
  sub->callback([args, temp_C, temp] {
    if (temp->count() > 0) args->temp_C = *temp_C;
    const CurveRun run = run_curve(*args);
    for (const auto& w : run.law.warnings) warn("vedem curve", w);
    say(run.line);
  });
}

}  // namespace vedem::cli
