// vedem::calibrate van Gurp-Palmen check of time-temperature superposition: the phase angle as a
// function of log10|G*| does not depend on horizontal shifts, so for a thermorheologically simple
// material the isotherms fall on one curve in that plane (after the vertical shifts, if any).
// For each pair of adjacent isotherms, the piecewise-linear interpolants phase(log10|G*|) of their
// points are compared over their common |G*| range (64 points):
//   rms_deg = sqrt(mean (phase_A - phase_B)^2),  max_deg = max |phase_A - phase_B|   [deg]
// The check's number is the worst pair's rms; TTS is acceptable when it is at most the tolerance.
#pragma once

#include <string>
#include <vector>

#include "vedem/calibrate/master_curve.hpp"

namespace vedem::calibrate {

struct VgpPair {
  double T_cold_C = 0.0, T_warm_C = 0.0;
  bool overlap = false;  // the isotherms share a |G*| range
  double log10G_lo = 0.0, log10G_hi = 0.0;
  double rms_deg = 0.0, max_deg = 0.0;
};

struct VgpCheck {
  std::vector<VgpPair> pairs;
  double worst_rms_deg = 0.0;  // the check's number
  double tolerance_deg = 0.0;
  bool acceptable = true;
  std::string verdict;  // one line
};

// log10_bT: vertical shifts per isotherm in the order given (empty: none). tolerance_deg > 0.
VgpCheck van_gurp_palmen(const std::vector<Isotherm>& isotherms,
                         const std::vector<double>& log10_bT, double tolerance_deg);

}  // namespace vedem::calibrate
