// vedem::run_mscr: what `vedem mscr` does. Predicts the MSCR test (AASHTO T 350-19: 10 cycles
// of 1 s creep and 9 s recovery at each of 0.1 and 3.2 kPa) of one binder from its frequency
// sweeps alone, with the linear GK law and with the extended (flow-memory) law whose constant
// gamma_c the project ships (data/mscr_constants.toml); compares both with measured MSCR results
// when given (they never enter the prediction), names what the prediction rests on and the
// causes of its misses (diagnose/mscr_diagnosis.hpp). Writes, atomically and only on success:
//   mscr.json        inputs, protocol, constants, calibration, predicted.linear and
//                    predicted.extended (R_0.1kPa_fraction, R_3.2kPa_fraction, Jnr_0.1kPa_1_kPa,
//                    Jnr_3.2kPa_1_kPa, Jnr_diff_fraction, R_diff_fraction), measured, errors,
//                    diagnosis (causes, sensitivities, reduced-time shares)
//   mscr_curve.csv   strain-time curves of both laws; mscr_cycles.csv: per-cycle strains, R, Jnr
//   mscr_strain.png, mscr_cycles.png (gnuplot), report.md, summary.json
// With dem: the same protocol through the DEM of that scenario's specimen with the fitted law in
// every bond, linear and flow-memory bonds (mscr.json "dem": R, Jnr, steps, wall time, and the
// macroscopic law under the same ramped load).
// With fit_constants: gamma_c fitted on every binder of the measured file (each from its own
// sweeps) with leave-one-out predictions (calibrate/memory_strain_fit.hpp); writes
// mscr_constants.toml (the file to ship in data/), constants_fit.json, report.md, summary.json.
// Units: SI in code; R fractions and Jnr in 1/kPa in the files, as the MSCR data file.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vedem/calibrate/memory_strain_fit.hpp"
#include "vedem/diagnose/mscr_diagnosis.hpp"
#include "vedem/experiment/mscr_test.hpp"

namespace vedem {

struct MscrRunOptions {
  std::string data;              // sweeps CSV (docs/DESIGN.md section 4)
  std::string material;          // required unless fit_constants
  std::optional<double> temp_C;  // default: the measured file's temperature, else 64 C
  std::string measured;          // MSCR results CSV ("" = none)
  std::string dem;               // scenario ([test] kind = "mscr") for the DEM run ("" = none)
  std::string constants;         // "" = data/mscr_constants.toml of the source tree
  int conditioning_cycles = 0;   // 10 reproduces T 350-14
  // "auto": the local window when the isotherms fail the van Gurp-Palmen check, else every
  // isotherm; "all": every isotherm of the sweeps; "bracket": only those bracketing the MSCR
  // temperature (calibrate::MscrPredictionOptions::isotherms).
  std::string isotherms = "auto";
  bool fit_constants = false;
  bool plots = true;
  bool overwrite = false;
  double temp_tolerance_C = 1.0;
  std::string out_dir;
  std::function<void(const std::string&)> progress;
  void validate() const;  // names the option, the value and the rule
};

// --dem: the protocol through the DEM of a scenario's specimen with the fitted law in its bonds
// (src/commands/mscr/dem.hpp says how).
struct MscrDemLawRun {
  std::string law;  // "linear" | "extended"
  MscrTestResult dem;
  MscrResult macro_ramped;  // the law's exact response to the same ramped load
};
struct MscrDemRun {
  std::string scenario;
  std::size_t particles = 0, contacts = 0;
  double delta = 0.0, alpha = 1.0, delta_spread = 0.0;
  std::string integrator;  // "cvode" | "explicit"
  double rtol = 0.0;
  double build_s = 0.0;  // specimen and delta calibration [s]
  MscrDemLawRun linear, extended;
};

struct MscrRun {
  std::optional<diagnose::MscrDiagnosis> diagnosis;         // prediction mode
  std::optional<calibrate::MemoryStrainFit> constants_fit;  // fit_constants mode
  calibrate::MscrConstants constants;
  std::optional<MscrDemRun> dem;
  std::vector<std::string> files;
  std::vector<std::string> lines;  // the report printed on stdout
};

MscrRun run_mscr(const MscrRunOptions& options);

// The shipped constants file (VEDEM_SOURCE_DIR/data/mscr_constants.toml).
std::string default_mscr_constants_path();

}  // namespace vedem
