// vedem curve: the analytic model of a material file at a list of frequencies, as CSV.
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/io/material_file.hpp"
#include "vedem/commands/curve.hpp"
#include "vedem/scenario/material_at.hpp"

namespace vedem::cli {

namespace {

struct CurveArgs {
  std::string material;
  std::string freq;
  double temp = 0.0;
  bool temp_given = false;
  std::string out;
};

void run_curve(const CurveArgs& a) {
  const std::optional<double> T_C = a.temp_given ? std::optional<double>(a.temp) : std::nullopt;
  const std::vector<double> f = parse_frequency_spec(a.freq, "--freq-hz");
  const io::MaterialFile material = io::read_material_file(a.material);
  const MaterialAtTemperature at = material_at_temperature(material, T_C, "--temp");
  io::write_file_atomic(a.out, curve_csv(at.model, f));
  std::string where = T_C ? " at " + format_value(*T_C) + " C (aT = " + format_value(at.aT) +
                                     (at.bT != 1.0 ? ", bT = " + format_value(at.bT) : std::string()) + ")"
                               : std::string();
  say("vedem curve: " + std::to_string(f.size()) + " frequencies from " + format_value(f.front()) + " to " +
      format_value(f.back()) + " Hz, model " + at.model.kind() + where + " -> " + a.out);
}

}  // namespace

void register_curve(CLI::App& app) {
  auto args = std::make_shared<CurveArgs>();
  CLI::App* sub = app.add_subcommand("curve", "The analytic model of a material file at given frequencies (CSV)");
  sub->footer(
      "Writes the columns freq_Hz,omega_rad_s,Gstar_Pa,phase_deg,Gp_Pa,Gpp_Pa,Jp_1_Pa,Jpp_1_Pa\n"
      "(G* = G' + i G'', J* = 1/G* = J' - i J'', 17 significant digits). With --temp the model is\n"
      "shifted by the material's [shift] function (and [shift.vertical] when present).\n"
      "Example: vedem curve --material m.toml --freq-hz 0.01:100:41 --out curve.csv\n");
  sub->add_option("--material", args->material, "Material file (TOML)")->required();
  sub->add_option("--freq-hz", args->freq,
                  "Frequencies in Hz: a comma-separated list (0.1,1,10) or LO:HI:N (N log-spaced points, "
                  "LO and HI included)")
      ->required();
  CLI::Option* temp =
      sub->add_option("--temp", args->temp, "Temperature in C (default: the material's reference temperature)");
  sub->add_option("--out", args->out, "Output CSV file (written atomically)")->required();
  sub->callback([args, temp] {
    args->temp_given = temp->count() > 0;
    run_curve(*args);
  });
}

}  // namespace vedem::cli
