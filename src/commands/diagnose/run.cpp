// run_diagnose: `vedem diagnose` as a library function (commands/diagnose.hpp). It reads and
// checks every input, runs the macroscopic diagnosis, carries it to the DEM of each --dem scenario
// (diagnose/dem/) and hands the results to the writers (write.hpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "commands/diagnose/write.hpp"
#include "vedem/calibrate/data_files.hpp"
#include "vedem/calibrate/dataset.hpp"
#include "vedem/calibrate/isotherm_grouping.hpp"
#include "vedem/commands/diagnose.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/diagnose/dem/dem_diagnosis.hpp"
#include "vedem/diagnose/extended_prediction.hpp"
#include "vedem/run/output_dir.hpp"
#include "vedem/scenario/scenario.hpp"

namespace vedem {

void DiagnoseRunOptions::validate() const {
  if (out_dir.empty()) throw Error("--out must name an output directory");
  diagnose.validate();
  if (!std::isfinite(temp_tolerance_C) || temp_tolerance_C < 0.0)
    throw Error("--temp-tolerance = " + format_value(temp_tolerance_C) +
                " must be a finite temperature difference >= 0 C");
  if (dem_frequencies_per_temperature < 2)
    throw Error("dem_frequencies_per_temperature = " +
                std::to_string(dem_frequencies_per_temperature) + " must be at least 2");
  if (dem_aggregate_fraction) {
    const double f = *dem_aggregate_fraction;
    if (!(f > 0.0 && f < 1.0))
      throw Error("--dem-aggregate-fraction = " + format_value(f) +
                  " must lie in (0, 1): the aggregate's share of the particle volume (the mastic "
                  "keeps the rest)");
    if (dem_scenario.empty() && dem_scenarios.empty())
      throw Error("--dem-aggregate-fraction = " + format_value(f) +
                  " needs --dem (the aggregate phase is a DEM specimen's)");
  }
}

std::vector<std::string> DiagnoseRunOptions::dem_paths() const {
  std::vector<std::string> paths = dem_scenarios;
  if (!dem_scenario.empty()) paths.push_back(dem_scenario);
  return paths;
}

namespace {

using calibrate::ModulusKind;

// The scenario of --dem, read and checked before anything else is done (its [material] is not
// read: the law is the diagnosis').
Scenario read_dem_scenario(const std::string& path) {
  Scenario s;
  try {
    ScenarioReadOptions ro;
    ro.load_materials = false;
    s = read_scenario(path, ro);
  } catch (const Error& e) {
    throw Error("--dem " + path + ": " + e.what());
  }
  if (s.test.kind != TestKind::dsr && s.test.kind != TestKind::uniaxial)
    throw Error("--dem " + path + ": [test] kind = \"" + test_kind_name(s.test.kind) +
                "\" must be \"dsr\" (compared with the data's shear rows) or \"uniaxial\" "
                "(compared with their axial rows); creep and relaxation are not supported by "
                "diagnose");
  return s;
}

// The --dem scenarios, at most one per test kind.
struct DemScenarios {
  std::optional<Scenario> dsr, uniaxial;
  std::string dsr_path, uniaxial_path;
};

DemScenarios read_dem_scenarios(const std::vector<std::string>& paths) {
  DemScenarios out;
  for (const auto& p : paths) {
    Scenario sc = read_dem_scenario(p);
    const bool uni = sc.test.kind == TestKind::uniaxial;
    std::string& have = uni ? out.uniaxial_path : out.dsr_path;
    if (!have.empty())
      throw Error("--dem " + p + ": a second " + (uni ? "uniaxial" : "dsr") + " scenario (after " +
                  have + "); give at most one dsr and one uniaxial scenario");
    have = p;
    (uni ? out.uniaxial : out.dsr) = std::move(sc);
  }
  return out;
}

// The data's description for the report, after checking --tref against the material's
// temperatures and that each --dem scenario has rows of its kind.
std::string check_data(const calibrate::Dataset& data, const DiagnoseRunOptions& opt,
                       const DemScenarios& dem) {
  const calibrate::Dataset mine = data.select(opt.diagnose.material);
  const auto Ts = mine.temperatures();
  if (opt.diagnose.Tref_C &&
      (*opt.diagnose.Tref_C < Ts.front() || *opt.diagnose.Tref_C > Ts.back()))
    throw Error("--tref = " + format_value(*opt.diagnose.Tref_C) +
                " must lie within the measured temperatures (" + format_value(Ts.front()) + " to " +
                format_value(Ts.back()) + " C)");
  std::string t;
  // A mean of measured temperatures (isotherm label) is printed to 4 significant digits.
  for (double T : Ts)
    t += (t.empty() ? "" : ", ") +
         (format_value(T).size() > 8 ? format_significant(T, 4) : format_value(T));
  const std::string description =
      opt.data + ": " +
      (mine.points.front().material.empty() ? std::string("(no material column)")
                                            : mine.points.front().material) +
      ", " + std::to_string(mine.points.size()) + " points at " + std::to_string(Ts.size()) +
      " temperatures (" + t + " C)";
  auto has = [&](ModulusKind k) {
    return std::any_of(mine.points.begin(), mine.points.end(),
                       [k](const calibrate::Measurement& p) { return p.kind == k; });
  };
  if (dem.uniaxial && !has(ModulusKind::axial))
    throw Error("--dem " + dem.uniaxial_path +
                ": a uniaxial scenario is compared with the data's axial rows (Estar_Pa), and " +
                opt.data + " has none; give a dsr scenario for shear rows");
  if (dem.dsr && !has(ModulusKind::shear))
    throw Error("--dem " + dem.dsr_path +
                ": a dsr scenario is compared with the data's shear rows (Gstar_Pa), and " +
                opt.data + " has none; give a uniaxial scenario for axial rows");
  return description;
}

}  // namespace

DiagnoseRun run_diagnose(const DiagnoseRunOptions& opt) {
  const auto t_run = std::chrono::steady_clock::now();
  opt.validate();
  check_output_dir(opt.out_dir, "vedem diagnose", OutputDirPolicy{opt.overwrite, false, false});
  const DemScenarios dem = read_dem_scenarios(opt.dem_paths());
  DiagnoseRun run;
  // Measured temperatures grouped into isotherms; the diagnosis (its leave-one-isotherm-out and
  // per-temperature checks) works at the isotherms' mean temperatures.
  calibrate::Dataset data = calibrate::at_isotherm_labels(calibrate::read_measured_data(opt.data),
                                                          opt.temp_tolerance_C, "--temp-tolerance");
  if (!opt.replicates.empty()) {
    std::vector<calibrate::Measurement> kept;
    std::set<int> seen;
    for (const auto& m : data.points)
      if (std::find(opt.replicates.begin(), opt.replicates.end(), m.rep) != opt.replicates.end() &&
          (opt.diagnose.material.empty() || m.material == opt.diagnose.material)) {
        kept.push_back(m);
        seen.insert(m.rep);
      }
    for (int r : opt.replicates)
      if (!seen.count(r))
        throw Error(opt.data + ": --replicates " + std::to_string(r) + ": no rows of replicate " +
                    std::to_string(r) +
                    (opt.diagnose.material.empty() ? "" : " of " + opt.diagnose.material));
    data.points = std::move(kept);
  }
  run.warnings = data.warnings;
  run.data_description = check_data(data, opt, dem);
  if (opt.progress)
    opt.progress("vedem diagnose: " + run.data_description + ", baseline " + opt.diagnose.model +
                 " ...");
  run.diagnosis = diagnose::diagnose(data, opt.diagnose);
  if (!opt.predict.empty()) {
    const calibrate::Dataset points = calibrate::read_measured_data(opt.predict);
    const std::string& mat = run.diagnosis.material;
    run.predicted_baseline = calibrate::predict_points(
        diagnose::extended_point_law(run.diagnosis.baseline.model, mat, opt.temp_tolerance_C),
        points);
    run.predicted_extended = calibrate::predict_points(
        diagnose::extended_point_law(run.diagnosis.extended, mat, opt.temp_tolerance_C), points);
  }
  diagnose::dem::DemDiagnosisOptions dopt;
  dopt.frequencies_per_temperature = opt.dem_frequencies_per_temperature;
  dopt.progress = opt.progress;
  dopt.aggregate_fraction = opt.dem_aggregate_fraction;
  if (dem.dsr) run.dem = diagnose::dem::diagnose_dem(*dem.dsr, dem.dsr_path, run.diagnosis, dopt);
  dopt.aggregate_fraction.reset();  // the aggregate phase is a dsr scenario's
  if (dem.uniaxial)
    run.dem_uniaxial =
        diagnose::dem::diagnose_dem(*dem.uniaxial, dem.uniaxial_path, run.diagnosis, dopt);
  // complete or absent: a failure while writing removes what this run wrote (output_dir.hpp)
  OutputDir dir(opt.out_dir, "vedem diagnose", OutputDirPolicy{opt.overwrite, false, false});
  diagnose_output::write_outputs(opt, t_run, run);
  dir.commit();
  return run;
}

}  // namespace vedem
