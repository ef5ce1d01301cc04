// vedem log-spaced grids: n values from lo to hi with equal ratios between neighbours,
//   x_k = 10^(log10 lo + (log10 hi - log10 lo) k / (n - 1)),  k = 0 .. n - 1,
// both ends exact (x_0 = lo, x_{n-1} = hi). Units: those of lo and hi (frequencies in Hz, times in
// s).
#pragma once

#include <vector>

namespace vedem {

// lo, hi positive and finite, n >= 2 (vedem::Error otherwise, naming the argument and the rule).
std::vector<double> log_spaced(double lo, double hi, int n);

}  // namespace vedem
