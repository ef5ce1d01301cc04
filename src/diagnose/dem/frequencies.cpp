#include "vedem/diagnose/dem/frequencies.hpp"

#include <algorithm>
#include <cmath>

#include "vedem/core/constants.hpp"
#include "vedem/core/log_spaced.hpp"

namespace vedem::diagnose::dem {

std::pair<double, double> reduced_range(const ExtendedModel& m,
                                        const std::vector<DataPoint>& points) {
  double lo = 1e300, hi = 0.0;
  for (const auto& p : points) {
    const double fr =
        p.omega_rad_s / (2 * kPi) * std::pow(10.0, m.log10_aT[static_cast<std::size_t>(p.group)]);
    lo = std::min(lo, fr);
    hi = std::max(hi, fr);
  }
  return {lo, hi};
}

std::vector<double> calibration_grid(double lo_Hz, double hi_Hz) {
  const int n = std::max(2, static_cast<int>(std::ceil(4.0 * std::log10(hi_Hz / lo_Hz))) + 1);
  return log_spaced(lo_Hz, hi_Hz, n);
}

std::vector<double> chosen_frequencies(std::vector<double> f, int n) {
  std::sort(f.begin(), f.end());
  f.erase(std::unique(f.begin(), f.end(),
                      [](double a, double b) { return std::abs(a / b - 1.0) < 1e-9; }),
          f.end());
  if (static_cast<int>(f.size()) <= n) return f;
  return log_spaced(f.front(), f.back(), n);
}

std::complex<double> ratio_at(const std::vector<double>& f,
                              const std::vector<std::complex<double>>& r, double x) {
  if (f.size() == 1 || x <= f.front()) return r.front();
  if (x >= f.back()) return r.back();
  const std::size_t i =
      static_cast<std::size_t>(std::upper_bound(f.begin(), f.end(), x) - f.begin());
  const double t = std::log(x / f[i - 1]) / std::log(f[i] / f[i - 1]);
  const std::complex<double> a = std::log(r[i - 1]), b = std::log(r[i]);
  return std::exp(a + t * (b - a));
}

}  // namespace vedem::diagnose::dem
