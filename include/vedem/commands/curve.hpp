// The analytic curve of `vedem curve`: the macroscopic law evaluated at a list of frequencies.
// Columns (SI): freq_Hz, omega_rad_s = 2 pi f, Gstar_Pa = |G*|, phase_deg = atan2(G'', G'),
// Gp_Pa = G' = Re G*, Gpp_Pa = G'' = Im G*, Jp_1_Pa = J' = Re J*, Jpp_1_Pa = J'' = -Im J*
// (J* = 1/G* = J' - i J'', so J'' >= 0), every number with 17 significant digits.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "vedem/core/log_spaced.hpp"  // log_spaced (used with parse_frequency_spec)
#include "vedem/rheology/gk_model.hpp"

namespace vedem {

// Parses a frequency list: "0.1,1,10" (comma-separated Hz) or "LO:HI:N" (N >= 2 log-spaced points
// from LO to HI inclusive, 0 < LO < HI). Throws vedem::Error naming `option`, the value and the rule.
std::vector<double> parse_frequency_spec(std::string_view text, const std::string& option = "--freq-hz");

inline constexpr const char* kCurveHeader = "freq_Hz,omega_rad_s,Gstar_Pa,phase_deg,Gp_Pa,Gpp_Pa,Jp_1_Pa,Jpp_1_Pa";

// The CSV text (header line, one row per frequency).
std::string curve_csv(const GKModel& model, const std::vector<double>& freq_Hz);

}  // namespace vedem
