#include "vedem/experiment/harmonic_fit.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "vedem/core/error.hpp"

namespace vedem {

HarmonicFit fit_harmonic(const std::vector<double>& t, const std::vector<double>& x, double omega) {
  if (t.size() != x.size())
    throw Error("fit_harmonic: " + std::to_string(t.size()) + " times but " +
                std::to_string(x.size()) + " values");
  if (t.size() < 5)
    throw Error("fit_harmonic: needs at least 5 samples, has " + std::to_string(t.size()));
  const Eigen::Index n = static_cast<Eigen::Index>(t.size());
  // Centre and scale time so the drift column is as well conditioned as the others.
  const double tm = 0.5 * (t.front() + t.back()),
               ts = std::max(0.5 * (t.back() - t.front()), 1e-300);
  Eigen::MatrixXd A(n, 4);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    A(i, 0) = 1.0;
    A(i, 1) = (t[i] - tm) / ts;
    A(i, 2) = std::sin(omega * t[i]);
    A(i, 3) = std::cos(omega * t[i]);
    b(i) = x[i];
  }
  const Eigen::Vector4d p = A.colPivHouseholderQr().solve(b);
  HarmonicFit f;
  f.drift = p(1) / ts;
  f.offset = p(0) - f.drift * tm;
  f.sin_coef = p(2);
  f.cos_coef = p(3);
  f.amplitude = std::hypot(p(2), p(3));
  f.phase_rad = std::atan2(p(3), p(2));
  f.residual_rms = std::sqrt((A * p - b).squaredNorm() / static_cast<double>(n));
  return f;
}

}  // namespace vedem
