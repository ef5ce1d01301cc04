// run_fit: `vedem fit` as a library function (commands/fit.hpp).
#include <algorithm>
#include <chrono>
#include <cmath>

#include "commands/fit/write.hpp"
#include "vedem/calibrate/ampt_summary.hpp"
#include "vedem/calibrate/data_files.hpp"
#include "vedem/calibrate/isotherm_grouping.hpp"
#include "vedem/commands/fit.hpp"
#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/run/option_error.hpp"
#include "vedem/run/output_dir.hpp"
#include "vedem/scenario/build.hpp"

namespace vedem {

namespace {

using calibrate::Dataset;

std::string joined_values(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ", ") + format_value(x);
  return s;
}

// The measured data (calibrate/data_files.hpp: a data CSV, AMPT summaries or a glob of them) or
// seed 002's master curve; for the seed 002 table its one-line description, for AMPT summaries
// where their material and replicates came from (`origin`).
Dataset read_fit_data(const FitRunOptions& opt, std::string* description, std::string* origin) {
  if (!calibrate::is_glob(opt.data) && !calibrate::is_ampt_summary(io::read_text_file(opt.data)) &&
      is_seed002_table(opt.data))
    return seed002_dataset(opt.data, opt.fit.material, opt.fit.Tref_C, description);
  return calibrate::read_measured_data(opt.data, origin);
}

// The material's isotherms (measured temperatures grouped within --temp-tolerance).
calibrate::IsothermGrouping isotherms_of(const Dataset& mine, double tolerance_C) {
  std::vector<double> Ts;
  for (const auto& p : mine.points) Ts.push_back(p.T_C);
  return calibrate::group_isotherms(Ts, tolerance_C, mine.source, "--temp-tolerance");
}

// The options the fit runs with: the shift chosen from the data when not given, Tref checked.
calibrate::FitOptions effective_fit_options(const FitRunOptions& opt, const Dataset& data) {
  calibrate::FitOptions fo = opt.fit;
  if (!opt.shift_given) {
    const Dataset mine = data.select(fo.material);
    fo.shift = isotherms_of(mine, fo.temp_tolerance_C).groups.size() > 1 ? "free" : "none";
  }
  if (fo.Tref_C) {
    const std::vector<double> Ts = data.select(fo.material).temperatures();
    if (*fo.Tref_C < Ts.front() || *fo.Tref_C > Ts.back())
      throw Error("--tref = " + format_value(*fo.Tref_C) +
                  " must lie within the measured temperatures (" + format_value(Ts.front()) +
                  " to " + format_value(Ts.back()) + " C): shift factors are not extrapolated");
  }
  return fo;
}

std::string data_description(const FitRunOptions& opt, const Dataset& data,
                             const std::string& material) {
  const Dataset mine = data.select(material);
  const std::string name = mine.points.front().material.empty()
                               ? std::string("(no material column)")
                               : mine.points.front().material;
  const calibrate::IsothermGrouping g = isotherms_of(mine, opt.fit.temp_tolerance_C);
  if (!g.merged())
    return opt.data + ": " + name + ", " + std::to_string(mine.points.size()) + " points at " +
           std::to_string(mine.temperatures().size()) + " temperatures (" +
           joined_values(mine.temperatures()) + " C)";
  std::string labels;  // 4 significant digits: a mean of measured temperatures
  for (const auto& x : g.groups)
    labels += (labels.empty() ? "" : ", ") + format_significant(x.label_C, 4);
  return opt.data + ": " + name + ", " + std::to_string(mine.points.size()) + " points at " +
         std::to_string(g.groups.size()) + " isotherms (mean " + labels + " C; " +
         std::to_string(mine.temperatures().size()) +
         " measured temperatures grouped within --temp-tolerance " +
         format_value(opt.fit.temp_tolerance_C) + " C)";
}

// delta of the fitted law on the delta scenario's specimen, at the data's reduced frequency range
// [rad/s] (FitRunOptions::delta_scenario); sets run.delta, run.delta_particles and material's
// [dem] factors.
void calibrate_fit_delta(const FitRunOptions& opt, double wlo, double whi, FitRun& run,
                         io::MaterialFile& material) {
  ScenarioReadOptions ro;
  ro.load_materials = false;
  const Scenario s = read_scenario(opt.delta_scenario, ro);
  double alpha = 1.0;
  if (opt.alpha)
    alpha = *opt.alpha;
  else if (s.material.law.alpha_source == "scenario")
    alpha = s.material.law.alpha;
  if (opt.progress)
    opt.progress("vedem fit: building the specimen of " + opt.delta_scenario + " for delta ...");
  const BuiltSpecimen built = build_specimen(s);
  SystemOptions so = make_system_options(s);
  // a creep scenario's loaded plate: delta is calibrated under a drive
  so.drive = PlateDrive::prescribed;
  if (opt.progress)
    opt.progress("vedem fit: calibrating delta on " +
                 std::to_string(built.specimen.particles.size()) + " particles (alpha " +
                 format_value(alpha) + ", frequency domain at " +
                 format_significant(wlo / (2.0 * kPi), 4) + " and " +
                 format_significant(whi / (2.0 * kPi), 4) + " Hz) ...");
  run.delta = calibrate_delta(built.specimen, run.result.model, alpha, so,
                              {wlo / (2.0 * kPi), whi / (2.0 * kPi)});
  run.delta_particles = built.specimen.particles.size();
  material.dem = io::DemFactors{run.delta->delta, alpha};
}

}  // namespace

void FitRunOptions::validate() const {
  if (data.empty())
    throw_option_error({"FitRunOptions::data", "--data"}, "\"\"", "name a data file");
  if (out_dir.empty())
    throw_option_error({"FitRunOptions::out_dir", "--out"}, "\"\"", "name an output directory");
  if (alpha && !(*alpha > 0.0 && std::isfinite(*alpha)))
    throw_option_error({"FitRunOptions::alpha", "--alpha"}, format_value(*alpha),
                       "be a positive number");
  fit.validate();  // the fit's own options (model, shift, ...), named by calibrate
}

FitRun run_fit(const FitRunOptions& opt) {
  opt.validate();
  check_output_dir(opt.out_dir, "vedem fit", OutputDirPolicy{opt.overwrite, false, false});
  fit_command::FitOutputInputs out;
  out.options = &opt;
  out.started = std::chrono::steady_clock::now();
  FitRun run;
  std::string origin;
  const Dataset data = read_fit_data(opt, &run.data_description, &origin);
  run.warnings = data.warnings;
  out.fit = effective_fit_options(opt, data);
  if (run.data_description.empty())
    run.data_description = data_description(opt, data, out.fit.material);
  if (!origin.empty()) run.data_description += " [" + origin + "]";
  if (opt.progress)
    opt.progress("vedem fit: fitting " + run.data_description + " with model " + out.fit.model +
                 " ...");

  // The fit (nothing is written before it succeeds).
  run.result = calibrate::fit_material(data, out.fit);
  double wlo = 0.0, whi = 0.0;  // reduced angular frequency range of the data, rad/s
  for (const auto& p : run.result.points) {
    const double wr = p.aT * p.omega_rad_s;
    wlo = wlo == 0.0 ? wr : std::min(wlo, wr);
    whi = std::max(whi, wr);
  }
  out.omega_reduced_lo_rad_s = wlo;
  out.omega_reduced_hi_rad_s = whi;

  // delta on the scenario's specimen (still before anything is written)
  if (!opt.predict.empty())
    run.prediction =
        calibrate::predict_points(run.result, calibrate::read_measured_data(opt.predict));
  io::MaterialFile material = calibrate::to_material_file(run.result);
  if (!opt.delta_scenario.empty()) calibrate_fit_delta(opt, wlo, whi, run, material);

  // complete or absent: a failure while writing removes what this run wrote (output_dir.hpp)
  OutputDir dir(opt.out_dir, "vedem fit", OutputDirPolicy{opt.overwrite, false, false});
  fit_command::write_fit_outputs(run, out, material);
  dir.commit();
  run.lines = fit_command::fit_report(run, opt, seconds_since(out.started));
  return run;
}

}  // namespace vedem
