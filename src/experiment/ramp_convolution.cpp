#include "vedem/experiment/ramp_convolution.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "vedem/core/error.hpp"
#include "vedem/rheology/gk_model.hpp"  // kPi

namespace vedem {

namespace {

constexpr int kNodes = 24;

// Gauss-Legendre nodes and weights on [0, 1], by Newton's method on P_n from the usual cosine
// guess.
struct GaussLegendre01 {
  std::vector<double> x, w;
  GaussLegendre01() : x(kNodes), w(kNodes) {
    const int n = kNodes;
    for (int i = 0; i < n; ++i) {
      double z = std::cos(kPi * (i + 0.75) / (n + 0.5)), dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = z;
        for (int k = 2; k <= n; ++k) {
          const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (z * p1 - p0) / (z * z - 1.0);
        const double dz = p1 / dp;
        z -= dz;
        if (std::abs(dz) < 1e-16) break;
      }
      x[i] = 0.5 * (1.0 - z);
      w[i] = 1.0 / ((1.0 - z * z) * dp * dp);  // 2 / ((1 - z^2) P'^2), halved for [0, 1]
    }
  }
};

}  // namespace

double ramp_convolution(const std::function<double(double)>& X, double t_s, double ramp_s) {
  if (!(ramp_s > 0.0) || !std::isfinite(ramp_s))
    throw Error("ramp convolution: ramp_s = " + format_value(ramp_s) +
                " must be positive and finite");
  if (!(t_s >= ramp_s))
    throw Error("ramp convolution: t_s = " + format_value(t_s) +
                " must be at least ramp_s = " + format_value(ramp_s));
  static const GaussLegendre01 q;
  double sum = 0.0;
  for (int k = 0; k < kNodes; ++k) {
    const double u = q.x[k];
    const double dr = 140.0 * u * u * u * (1.0 - u) * (1.0 - u) * (1.0 - u);  // T r'(u T)
    sum += q.w[k] * dr * X(t_s - u * ramp_s);
  }
  return sum;
}

}  // namespace vedem
