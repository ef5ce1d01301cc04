// vedem::calibrate::predict_mscr_from_sweeps: the MSCR result of a binder predicted from its
// frequency sweeps alone (never from its MSCR data).
// Steps: replicate analysis of the binder's sweeps -> replicates the others outvote at every
// shared temperature are left out (replicate_consensus.hpp; reported) -> fit_material at the test
// temperature as reference (GK, N by BIC, free shifts: the law at T_test itself) -> the MSCR
// protocol (rheology/mscr.hpp) on
//   linear:   the fitted GK law
//   extended: the same law with flow-induced memory loss, gamma_c = the shipped constant
//             (data/mscr_constants.toml; FlowMemoryLaw)
// SI in code (Pa, 1/Pa); the MSCR data file's 1/kPa only where results are written.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "vedem/calibrate/fit_material.hpp"
#include "vedem/calibrate/replicate_consensus.hpp"
#include "vedem/rheology/mscr.hpp"

namespace vedem::calibrate {

// The constants the extension takes from the project, not from the binder.
struct MscrConstants {
  double memory_strain = 0.0;  // gamma_c [-]
  std::string source;          // the file they came from
  std::string fitted_on;       // e.g. "ptf-lane-1..5 (TFHRC), 2026-12-17"
};
// Reads `memory_strain` (and the optional strings `fitted_on`) from a TOML file; errors name the
// file, the key and the rule.
MscrConstants read_mscr_constants(const std::string& path);

struct MscrPredictionOptions {
  std::string material;
  double temp_C = 64.0;
  MscrProtocol protocol;
  bool drop_outliers = true;  // leave out replicates the others outvote
  // Replicates to use before the consensus rule (empty: all).
  std::vector<int> replicates;
  // Isotherms to leave out of the fit (for the sensitivity study), by their temperature [C].
  std::vector<double> exclude_T_C;
  // Fit only the isotherms that bracket temp_C (the nearest measured temperature at or below it
  // and the nearest at or above; when temp_C is measured, it and its two neighbours): a local
  // TTS window, for sweeps whose isotherms do not superpose (see docs/mscr.md).
  bool bracket_isotherms = false;
  double memory_strain = 0.0;  // gamma_c for the extended law (> 0)
  FitOptions fit;              // material, Tref_C and replicates are set from the fields above
  void validate() const;
};

struct MscrPrediction {
  FitResult fit;
  std::vector<ReplicateOutlier> outliers;  // found (and left out when drop_outliers)
  std::vector<int> replicates_used;
  FlowMemoryLaw linear, extended;
  MscrResult linear_result, extended_result;
  // The reduced-frequency range of the fitted data at the test temperature [rad/s] and the
  // band the MSCR protocol probes, from one block of cycles at a stress to a tenth of the creep
  // time: 1 / (cycles period_s) .. 10 / creep_s [rad/s].
  double data_omega_min = 0.0, data_omega_max = 0.0;
  double protocol_omega_min = 0.0, protocol_omega_max = 0.0;
};

MscrPrediction predict_mscr_from_sweeps(const Dataset& sweeps, const MscrPredictionOptions& opt);

}  // namespace vedem::calibrate
