// vedem run: a list of frequencies as a command line gives it (its grids: core/log_spaced.hpp).
// Used by `vedem curve` (--freq-hz), `vedem fit` (its model grid) and `vedem diagnose`.
//   "0.1,1,10"  comma-separated frequencies [Hz], each positive and finite;
//   "LO:HI:N"   N >= 2 points log-spaced from LO to HI [Hz] inclusive, 0 < LO < HI:
//               f_k = 10^(log10 LO + (log10 HI - log10 LO) k / (N - 1)), k = 0 .. N - 1.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "vedem/core/log_spaced.hpp"  // the LO:HI:N grids

namespace vedem {

// Parses a frequency list (the forms above). Throws vedem::Error naming `option`, the value and
// the rule.
std::vector<double> parse_frequency_spec(std::string_view text,
                                         const std::string& option = "--freq-hz");

}  // namespace vedem
