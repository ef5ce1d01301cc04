// vedem::run_diagnose: what `vedem diagnose` does. Reads the measured data (DESIGN.md section 4
// CSV), runs the discrepancy analysis of diagnose/diagnose.hpp with the named baseline law and
// writes, in the output directory, only after the analysis has succeeded and each atomically:
//   diagnosis.json          the contract of DESIGN.md section 4: baseline {model, errors}, causes
//                           (ranked; the first is the named cause) with evidence, where and score
//                           (BIC gain), extended {model, errors}, gain (errors before/after per the
//                           seed 002 definitions and in degrees, BIC and chi2 before/after); plus
//                           the noise, the model-free checks, every step's hypotheses, errors per
//                           temperature, the inputs and the files written
//   report.md               a short report in words
//   points.csv              every point: measured, baseline and extended predictions, residuals
//   curves.csv              both laws' master curves at Tref (shear) on a fine grid
//   extended_material.toml  the extended law as a material file, when it has one (a shear GK law
//                           with its shift table; vertical shifts included)
//   *.png                   data vs baseline vs extended in |G*|, phase and Black space; residuals
//                           by reduced frequency and by temperature (gnuplot)
// Units: Pa, Hz, rad/s, deg, C.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "vedem/diagnose/diagnose.hpp"

namespace vedem {

struct DiagnoseRunOptions {
  std::string data;  // CSV path
  diagnose::DiagnoseOptions diagnose;
  std::string dem_scenario;  // --dem (not implemented: rejected with a clear error)
  std::string out_dir;
  bool plots = true;
  std::function<void(const std::string&)> progress;  // may be empty
};

struct DiagnoseRun {
  diagnose::Diagnosis diagnosis;
  std::string data_description;
  std::vector<std::string> files;
  std::string plot_note;
};

DiagnoseRun run_diagnose(const DiagnoseRunOptions& options);

}  // namespace vedem
