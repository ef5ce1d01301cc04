// vedem::calibrate::predict_mscr_from_sweeps: the MSCR result of a binder predicted from its
// frequency sweeps alone (never from its MSCR data).
// Steps: replicate analysis of the binder's sweeps -> replicates the others outvote at every
// shared temperature are left out (replicate_consensus.hpp; reported) -> fit_material at the test
// temperature as reference (GK, N by BIC, free shifts: the law at T_test itself) -> the MSCR
// protocol (rheology/mscr.hpp) on
//   linear:   the fitted GK law
//   extended: the same law with flow-induced memory loss; the shipped constant
//             (data/mscr_constants.toml) is counted in creep-recovery flow strain, so the law
//             takes gamma_c = constant * eta_cr / C_m (memory_strain_from_cycle_constant), and
//             its memory loss does not depend on which element of the fit carries the flow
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
  // Which isotherms the law is fitted to:
  //   all:       every isotherm (time-temperature superposition over the whole range);
  //   bracket:   only those that bracket temp_C (the nearest measured temperature at or below it
  //              and the nearest at or above; when temp_C is measured, it and its two
  //              neighbours): a local TTS window;
  //   automatic: bracket when the isotherms of the full fit fail the van Gurp-Palmen check
  //              (fit.vgp_tolerance_deg: adjacent isotherms apart in phase at equal |G*|, so
  //              superposing distant ones carries their mismatch into the law at temp_C), else
  //              all. The rule reads the sweeps only (docs/mscr.md).
  enum class Isotherms { automatic, all, bracket };
  Isotherms isotherms = Isotherms::automatic;
  double memory_strain = 0.0;  // the shipped constant gamma_cr for the extended law (> 0)
  FitOptions fit;              // material, Tref_C and replicates are set from the fields above
  void validate() const;
};

struct MscrPrediction {
  FitResult fit;
  bool bracketed = false;     // the fit used the bracketing isotherms only
  std::string window_reason;  // why (the rule and, for automatic, the van Gurp-Palmen verdict)
  // How a bracketed fit placed temp_C between its isotherms (empty: not bracketed, or no wider
  // set of isotherms to borrow the shifts' curvature from).
  std::string tref_shift;
  std::vector<ReplicateOutlier> outliers;  // found (and left out when drop_outliers)
  std::vector<int> replicates_used;
  FlowMemoryLaw linear, extended;
  // eta_cr of the linear law over one cycle of the protocol [Pa s] and eta_cr / C_m (0 for a
  // solid), the factor from the shipped constant to the law's memory_strain.
  double flow_viscosity_Pa_s = 0.0, memory_scale = 0.0;
  // The extended law at a trial constant gamma_cr (the fit of the constant scans it).
  FlowMemoryLaw extended_at(double gamma_cr) const;
  MscrResult linear_result, extended_result;
  // The reduced-frequency range of the fitted data at the test temperature [rad/s] and the
  // band the MSCR protocol probes, from one block of cycles at a stress to a tenth of the creep
  // time: 1 / (cycles period_s) .. 10 / creep_s [rad/s].
  double data_omega_min = 0.0, data_omega_max = 0.0;
  double protocol_omega_min = 0.0, protocol_omega_max = 0.0;
};

MscrPrediction predict_mscr_from_sweeps(const Dataset& sweeps, const MscrPredictionOptions& opt);

}  // namespace vedem::calibrate
