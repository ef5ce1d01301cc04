#include "vedem/core/log_spaced.hpp"

#include <cmath>
#include <string>

#include "vedem/core/error.hpp"

namespace vedem {

std::vector<double> log_spaced(double lo, double hi, int n) {
  require_positive_finite("lo", lo);
  require_positive_finite("hi", hi);
  if (n < 2) throw Error("log_spaced: n = " + std::to_string(n) + " must be at least 2");
  std::vector<double> f(static_cast<std::size_t>(n));
  const double a = std::log10(lo), b = std::log10(hi);
  for (int k = 0; k < n; ++k) f[k] = std::pow(10.0, a + (b - a) * k / (n - 1));
  f.front() = lo;
  f.back() = hi;
  return f;
}

}  // namespace vedem
