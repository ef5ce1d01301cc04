// vedem::run_diagnose: what `vedem diagnose` does. Reads the measured data (docs/DESIGN.md section
// 4 CSV), runs the discrepancy analysis of diagnose/diagnose.hpp with the named baseline law, with
// --dem carries it to the DEM of each scenario (diagnose/dem/dem_diagnosis.hpp: the algorithms,
// equations and units are in the headers of diagnose/dem/), and writes, in the output directory,
// only after the analysis has succeeded and each atomically:
//   diagnosis.json          the contract of docs/DESIGN.md section 4: baseline {model, errors},
//   causes
//                           (ranked; the first is the named cause) with evidence, where and score
//                           (BIC gain), extended {model, errors}, gain (errors before/after per the
//                           seed 002 definitions and in degrees, BIC and chi2 before/after); plus
//                           the noise, the model-free checks, every step's hypotheses, errors per
//                           temperature, the inputs and the files written
//   summary.json            the inputs, the headline results, wall time and files (run_summary.hpp)
//   report.md               a short report in words
//   points.csv              every point: measured, baseline and extended predictions, residuals
//   curves.csv              both laws' master curves at Tref (shear) on a fine grid
//   extended_material.toml  the extended law as a material file, when it has one (a shear GK law
//                           with its shift table; vertical shifts included)
//   *.png                   data vs baseline vs extended in |G*|, phase and Black space; residuals
//                           by reduced frequency and by temperature (gnuplot, diagnose_plots.gp);
//                           with --dem also diagnose_error_budget.png (the budget as bars, log
//                           scale)
//   error_budget.csv        with --dem: the budget, one row per part (|G*| %, phase deg)
// With --dem SCENARIO.toml (diagnosis.json "dem", report.md "DEM" section): the scenario's
// specimen, plates and DSR test (its [material] is not read: the law is the diagnosis'), with the
// fitted law in every bond (Model II, the scenario's alpha or 1): per law the delta, the DEM at
// every isotherm's physical frequencies, the error budget (model form, DEM homogenisation,
// integration, signal reading, total) and the Table 6-style rows; with a solid extended law the
// aggregate-phase DEM ("extended_aggregate"). A second --dem may give a uniaxial
// (tension-compression) scenario (diagnosis.json "dem_uniaxial", report.md "DEM, uniaxial",
// error_budget_uniaxial.csv, diagnose_error_budget_uniaxial.png), compared with the data's axial
// rows. At most one scenario per kind; a uniaxial scenario needs axial rows and a dsr one shear
// rows (vedem::Error naming the scenario otherwise). A law with a separate axial chain takes
// Model I bonds ("model_I_calibration", and "extended_model_I_direct" when the calibration
// succeeded). The aggregate-phase DEM is run for a dsr scenario only.
// Units: Pa, Hz, rad/s, deg, C.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vedem/calibrate/point_prediction.hpp"
#include "vedem/diagnose/dem/dem_diagnosis.hpp"
#include "vedem/diagnose/diagnose.hpp"

namespace vedem {

// The DEM results run_diagnose returns (diagnose/dem/).
using diagnose::dem::DemAggregateRun;
using diagnose::dem::DemDiagnosis;
using diagnose::dem::DemIntegrationCheck;
using diagnose::dem::DemLawRun;
using diagnose::dem::ModelICalibration;

struct DiagnoseRunOptions {
  std::string data;  // CSV path, AMPT summary or glob of them (calibrate/data_files.hpp)
  diagnose::DiagnoseOptions diagnose;
  // --dem: scenarios (specimen, plates, test), at most one dsr and one uniaxial; dem_scenario
  // (when not empty) is one more, for callers that give one. None: macro only.
  std::vector<std::string> dem_scenarios;
  std::string dem_scenario;
  int dem_frequencies_per_temperature = 10;  // DEM solves per isotherm (>= 2)
  // --temp-tolerance [C]: measured temperatures closer than this form one isotherm
  // (calibrate/isotherm_grouping.hpp); the diagnosis works on the isotherms' mean temperatures.
  double temp_tolerance_C = 1.0;
  // --replicates: only these replicates' rows are diagnosed (empty: all); a listed replicate
  // without rows is refused.
  std::vector<int> replicates;
  // --predict POINTS.csv: other measured points of the material (e.g. grading checks) predicted
  // by the baseline and by the extended law (diagnose/extended_prediction.hpp); "" = none.
  std::string predict;
  // Aggregate volume fraction of the aggregate-phase DEM, in (0, 1); empty: the scenario's
  // [[specimen.phases]] "aggregate", else 0.85 (diagnose/dem/aggregate_skeleton.hpp).
  std::optional<double> dem_aggregate_fraction;
  std::string out_dir;
  bool plots = true;
  // --overwrite: replace a previous vedem run in out_dir (only the files its summary.json lists);
  // without it such a directory is refused (run/output_dir.hpp).
  bool overwrite = false;
  std::function<void(const std::string&)> progress;  // may be empty
  // vedem::Error naming the option (--out, --dem-aggregate-fraction, ...), its value and the rule;
  // diagnose.validate() included.
  void validate() const;
  // The --dem scenarios in order: dem_scenarios, then dem_scenario when given.
  std::vector<std::string> dem_paths() const;
};

struct DiagnoseRun {
  diagnose::Diagnosis diagnosis;
  std::string data_description;
  std::vector<std::string> files;
  std::string plot_note;
  std::optional<DemDiagnosis> dem;           // with a dsr --dem scenario
  std::optional<DemDiagnosis> dem_uniaxial;  // with a uniaxial --dem scenario
  // Plausibility warnings on the data (calibrate::Dataset::warnings); the program prints them on
  // stderr, and diagnosis.json and summary.json list them as "warnings".
  std::vector<std::string> warnings;
  // With --predict: the baseline's and the extended law's predictions of its points.
  std::optional<calibrate::PointPrediction> predicted_baseline, predicted_extended;
};

DiagnoseRun run_diagnose(const DiagnoseRunOptions& options);

}  // namespace vedem
