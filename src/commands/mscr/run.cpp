// run_mscr: `vedem mscr` as a library function (commands/mscr.hpp).
#include <chrono>
#include <cmath>
#include <filesystem>

#include "commands/mscr/dem.hpp"
#include "commands/mscr/write.hpp"
#include "vedem/calibrate/data_files.hpp"
#include "vedem/commands/mscr.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/run/option_error.hpp"
#include "vedem/run/output_dir.hpp"

namespace vedem {

std::string default_mscr_constants_path() {
  return (std::filesystem::path(VEDEM_DATA_DIR) / "mscr_constants.toml").string();
}

void MscrRunOptions::validate() const {
  if (data.empty())
    throw_option_error({"MscrRunOptions::data", "--data"}, "\"\"", "name the sweeps file");
  if (out_dir.empty())
    throw_option_error({"MscrRunOptions::out_dir", "--out"}, "\"\"", "name an output directory");
  if (!fit_constants && material.empty())
    throw_option_error({"MscrRunOptions::material", "--material"}, "\"\"",
                       "name the binder to predict (the sweeps file's material column)");
  if (fit_constants && measured.empty())
    throw_option_error(
        {"MscrRunOptions::measured", "--measured"}, "\"\"",
        "be given with --fit-constants (the MSCR results the constant is fitted to)");
  if (fit_constants && !material.empty())
    throw_option_error({"MscrRunOptions::material", "--material"}, material,
                       "be left out with --fit-constants (every binder of --measured is used)");
  if (fit_constants && !dem.empty())
    throw_option_error({"MscrRunOptions::dem", "--dem"}, dem,
                       "be left out with --fit-constants (it runs one binder's prediction)");
  if (isotherms != "auto" && isotherms != "all" && isotherms != "bracket")
    throw_option_error({"MscrRunOptions::isotherms", "--isotherms"}, isotherms,
                       "be \"auto\", \"all\" or \"bracket\"");
  if (temp_C && !std::isfinite(*temp_C))
    throw_option_error({"MscrRunOptions::temp_C", "--temp"}, format_value(*temp_C),
                       "be a finite temperature in C");
  if (conditioning_cycles < 0 || conditioning_cycles > 100)
    throw_option_error({"MscrRunOptions::conditioning_cycles", "--conditioning-cycles"},
                       std::to_string(conditioning_cycles),
                       "be 0..100 (T 350-19: 0, T 350-14: 10)");
  if (!(temp_tolerance_C >= 0.0 && std::isfinite(temp_tolerance_C)))
    throw_option_error({"MscrRunOptions::temp_tolerance_C", "--temp-tolerance"},
                       format_value(temp_tolerance_C), "be >= 0");
}

MscrRun run_mscr(const MscrRunOptions& opt) {
  opt.validate();
  check_output_dir(opt.out_dir, "vedem mscr", OutputDirPolicy{opt.overwrite, false, false});
  const auto started = std::chrono::steady_clock::now();
  MscrRun run;
  const calibrate::Dataset sweeps = calibrate::read_measured_data(opt.data);
  std::vector<calibrate::MscrMeasurement> measured;
  if (!opt.measured.empty()) measured = calibrate::read_mscr_file(opt.measured);

  calibrate::MscrPredictionOptions po;
  po.protocol.conditioning_cycles = opt.conditioning_cycles;
  po.fit.temp_tolerance_C = opt.temp_tolerance_C;
  using W = calibrate::MscrPredictionOptions::Isotherms;
  po.isotherms = opt.isotherms == "all"       ? W::all
                 : opt.isotherms == "bracket" ? W::bracket
                                              : W::automatic;
  if (opt.fit_constants) {
    po.memory_strain = 1.0;  // replaced by the fit
    run.constants_fit = calibrate::fit_memory_strain(sweeps, measured, po, opt.progress);
    run.constants.memory_strain = run.constants_fit->memory_strain;
    run.constants.source = "fitted by this run";
  } else {
    run.constants = calibrate::read_mscr_constants(
        opt.constants.empty() ? default_mscr_constants_path() : opt.constants);
    po.memory_strain = run.constants.memory_strain;
    po.material = opt.material;
    std::optional<calibrate::MscrSummary> m;
    if (!measured.empty()) m = calibrate::summarise_mscr(measured, opt.material);
    po.temp_C = opt.temp_C ? *opt.temp_C : (m ? m->T_C : 64.0);
    if (m && std::abs(m->T_C - po.temp_C) > opt.temp_tolerance_C)
      throw Error("--temp = " + format_value(po.temp_C) + " C but the measured MSCR file " +
                  opt.measured + " holds " + opt.material + " at " + format_value(m->T_C) +
                  " C: predict at the measured temperature to compare");
    const std::vector<double> Ts = sweeps.select(opt.material).temperatures();
    if (po.temp_C < Ts.front() || po.temp_C > Ts.back())
      throw Error("MSCR temperature " + format_value(po.temp_C) +
                  " C must lie within the "
                  "sweeps' temperatures of " +
                  opt.material + " (" + format_value(Ts.front()) + " to " +
                  format_value(Ts.back()) + " C): shift factors are not extrapolated");
    if (opt.progress)
      opt.progress("vedem mscr: " + opt.material + " at " + format_value(po.temp_C) +
                   " C: fitting the sweeps, predicting and diagnosing (about 20 fits) ...");
    run.diagnosis = diagnose::diagnose_mscr(sweeps, po, m);
    if (!opt.dem.empty())
      run.dem =
          mscr_command::run_mscr_dem(opt.dem, run.diagnosis->baseline, po.protocol, opt.progress);
  }
  OutputDir dir(opt.out_dir, "vedem mscr", OutputDirPolicy{opt.overwrite, false, false});
  mscr_command::write_outputs(run, opt, po, seconds_since(started));
  dir.commit();
  run.lines = mscr_command::report_lines(run, opt, seconds_since(started));
  return run;
}

}  // namespace vedem
