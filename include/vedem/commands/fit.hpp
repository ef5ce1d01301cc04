// vedem::run_fit: what `vedem fit` does. Reads the measured data (the docs/DESIGN.md section 4 CSV,
// or seed 002's GK parameter table, whose master curve of one mastic then stands in for measured
// data), fits the material with calibrate::fit_material and writes, in the output directory:
//   material.toml     the material file (docs/DESIGN.md section 4), read by `vedem curve
//   --material` and
//                     by scenario files unchanged
//   fit.json          errors per temperature and overall (seed 002 definitions: mean relative error
//                     of |G*| and of phase, %, and the mean phase error in degrees), shift factors,
//                     replicate findings and handling, model-size choice, notes; plus the inputs,
//                     the version and the files written
//   fit_points.csv    every data point with its fitted value (calibrate::write_fit_outputs)
//   master_curve.csv  the data reduced to Tref and the model at each reduced frequency
//   master_model.csv  the model on a fine grid over the reduced range (vedem curve columns)
//   *.png             |G*| and phase master curves (data vs fit) and the Black diagram (gnuplot)
// With delta_scenario, the fitted law at Tref is also put into every bond of that scenario's
// specimen (its plates, Model II with alpha) and delta is calibrated on it (experiment/
// delta_calibration.hpp: frequency-domain solves at the lowest and highest reduced frequency of the
// data); material.toml then holds [dem] delta and alpha, and fit.json a "delta" section.
// Every file is written atomically, and only after the fit has succeeded: bad input leaves nothing.
// Units: Pa, Hz, rad/s, degrees, C.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vedem/calibrate/dataset.hpp"
#include "vedem/calibrate/fit_material.hpp"
#include "vedem/calibrate/point_prediction.hpp"
#include "vedem/experiment/delta_calibration.hpp"

namespace vedem {

struct FitRunOptions {
  std::string data;           // CSV path
  calibrate::FitOptions fit;  // material, model, Tref_C, shift, vertical, ...
  bool shift_given = false;   // false: shift "free" with 2+ temperatures, "none" with one
  std::string out_dir;
  bool plots = true;
  // --overwrite: replace a previous vedem run in out_dir (only the files its summary.json lists);
  // without it such a directory is refused (run/output_dir.hpp).
  bool overwrite = false;
  // Scenario whose specimen and plates calibrate delta ("" = no delta calibration; material.toml
  // then has no [dem] table). Its [material] is not read.
  std::string delta_scenario;
  // Other measured points of the material to predict with the fitted law ("" = none), e.g. the
  // grading checks data/tfhrc_ptf_htpg_lanes1-5.csv: DIR/predicted_points.csv and fit.json
  // "predicted" (errors per temperature with the fit's shift and with WLF; points beyond the
  // fitted temperatures marked extrapolated; calibrate/point_prediction.hpp).
  std::string predict;
  // Tangential / normal ratio for the delta calibration (default: the scenario's [material] alpha
  // when it gives one, else 1).
  std::optional<double> alpha;
  // Called once the data are read and checked, before the fit (may be empty).
  std::function<void(const std::string&)> progress;
  // Throws vedem::Error (run/option_error.hpp form) for an empty data path or out_dir, or an
  // alpha that is not positive and finite; then checks `fit` (calibrate::FitOptions::validate).
  void validate() const;
};

struct FitRun {
  calibrate::FitResult result;
  std::string data_description;  // what was fitted, one line
  std::vector<std::string> files;
  std::string plot_note;  // one line
  // Set when delta was calibrated (FitRunOptions::delta_scenario).
  std::optional<DeltaCalibration> delta;
  std::size_t delta_particles = 0;
  std::optional<calibrate::PointPrediction> prediction;  // FitRunOptions::predict
  std::vector<std::string> lines;                        // the report the command prints
  // Plausibility warnings on the data (calibrate::Dataset::warnings: unused columns, inertia-
  // affected points, phases that look like radians); the program prints them on stderr, and
  // fit.json and summary.json list them as "warnings".
  std::vector<std::string> warnings;
};

// True when the CSV has the columns of data/seed002_gk_params.csv (mastic, Tref_C, element,
// E_kPa, C_kPa_s).
bool is_seed002_table(const std::string& path);

// The seed 002 GK master curve of `mastic` at Tref (30 or 50 C; optional when the table has only
// one for the mastic) as measured data: 10 points per decade over the master curve's frequency
// range (calibrate/seed002.hpp). Throws vedem::Error naming the mastic or temperature and the ones
// available.
calibrate::Dataset seed002_dataset(const std::string& table_path, const std::string& mastic,
                                   std::optional<double> Tref_C,
                                   std::string* description = nullptr);

// The data reduced to Tref and the model: one row per data point, columns
// T_C,rep,omega_rad_s,aT,bT,omega_reduced_rad_s,freq_reduced_Hz,Gstar_reduced_Pa,phase_deg,
// Gstar_model_Pa,phase_model_deg,used  (Gstar_reduced = |G*| / bT, model at aT w).
std::string master_curve_csv(const calibrate::FitResult& result);

// Validates the options, fits and writes every output (see the top of this file).
FitRun run_fit(const FitRunOptions& options);

}  // namespace vedem
