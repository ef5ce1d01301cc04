// run_curve: `vedem curve` as a library function (commands/curve.hpp).
#include <cmath>
#include <utility>

#include "vedem/commands/curve.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/io/material_file.hpp"
#include "vedem/run/finite_results.hpp"
#include "vedem/run/option_error.hpp"

namespace vedem {

void CurveOptions::validate() const {
  if (material.empty())
    throw_option_error({"CurveOptions::material", "--material"}, "\"\"", "name a material file");
  if (out.empty())
    throw_option_error({"CurveOptions::out", "--out"}, "\"\"", "name the output CSV file");
  if (temp_C && !std::isfinite(*temp_C))
    throw_option_error({"CurveOptions::temp_C", "--temp"}, format_value(*temp_C), "be finite");
  (void)parse_frequency_spec(freq_hz, "--freq-hz");  // names --freq-hz, the value and the rule
}

CurveRun run_curve(const CurveOptions& o) {
  o.validate();
  std::vector<double> freq_Hz = parse_frequency_spec(o.freq_hz, "--freq-hz");
  const io::MaterialFile material = io::read_material_file(o.material);
  CurveRun run{std::move(freq_Hz), material_at_temperature(material, o.temp_C, "--temp"), ""};
  const std::string csv = curve_csv(run.law.model, run.freq_Hz);
  require_finite_csv(csv, o.out);
  io::write_file_atomic(o.out, csv);
  const MaterialAtTemperature& at = run.law;
  const std::string where =
      o.temp_C ? " at " + format_value(*o.temp_C) + " C (aT = " + format_value(at.aT) +
                     (at.bT != 1.0 ? ", bT = " + format_value(at.bT) : std::string()) + ")"
               : std::string();
  run.line = "vedem curve: " + std::to_string(run.freq_Hz.size()) + " frequencies from " +
             format_value(run.freq_Hz.front()) + " to " + format_value(run.freq_Hz.back()) +
             " Hz, model " + at.model.kind() + where + " -> " + o.out;
  return run;
}

}  // namespace vedem
