// The outputs of `vedem fit` (commands/fit.hpp) from the finished fit: material.toml, fit.json,
// fit_points.csv, master_curve.csv, master_model.csv, the plots and summary.json. Internal to the
// fit command.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "vedem/calibrate/fit_material.hpp"
#include "vedem/commands/fit.hpp"
#include "vedem/io/material_file.hpp"

namespace vedem::fit_command {

// What the writers need beside the FitRun.
struct FitOutputInputs {
  const FitRunOptions* options = nullptr;
  calibrate::FitOptions fit;          // the options the fit ran with (shift chosen)
  double omega_reduced_lo_rad_s = 0;  // the data's reduced angular frequency range [rad/s]
  double omega_reduced_hi_rad_s = 0;
  std::chrono::steady_clock::time_point started;  // for summary.json "wall_s"
};

// Writes every output into options->out_dir, material.toml from `material` ([dem] delta and
// alpha when calibrated); sets run.files and run.plot_note.
void write_fit_outputs(FitRun& run, const FitOutputInputs& in, const io::MaterialFile& material);

// The report the command prints: the data, the model and shift, the errors overall and per
// temperature, the replicates, notes, delta, the plots and the files written in wall_s [s].
std::vector<std::string> fit_report(const FitRun& run, const FitRunOptions& options, double wall_s);

}  // namespace vedem::fit_command
