// Private: least-squares polynomials in a scaled variable u = (x - centre) / half_width, used by
// the model-free shifting (master_curve.cpp) and the van Gurp-Palmen check.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <vector>

namespace vedem::calibrate::detail {

struct Poly {
  double lo = 0.0, hi = 0.0;  // the x range of the data it was fitted to
  double centre = 0.0, half = 1.0;
  Eigen::VectorXd c;  // coefficients in u, lowest power first
  double rss = 0.0;   // residual sum of squares
  int dof = 0;        // points - coefficients

  double operator()(double x) const {
    const double u = (x - centre) / half;
    double v = 0.0;
    for (int k = static_cast<int>(c.size()) - 1; k >= 0; --k) v = v * u + c[k];
    return v;
  }
};

// Degree is lowered to n - 2 (at least 0) when there are too few points to leave residual freedom.
inline Poly fit_poly(const std::vector<double>& x, const std::vector<double>& y, int degree) {
  Poly p;
  const int n = static_cast<int>(x.size());
  p.lo = x.empty() ? 0.0 : x[0];
  p.hi = p.lo;
  for (double v : x) {
    p.lo = std::min(p.lo, v);
    p.hi = std::max(p.hi, v);
  }
  p.centre = 0.5 * (p.lo + p.hi);
  p.half = p.hi > p.lo ? 0.5 * (p.hi - p.lo) : 1.0;
  const int d = std::max(0, std::min(degree, n - 2));
  Eigen::MatrixXd A(n, d + 1);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    const double u = (x[i] - p.centre) / p.half;
    double pw = 1.0;
    for (int k = 0; k <= d; ++k) {
      A(i, k) = pw;
      pw *= u;
    }
    b[i] = y[i];
  }
  p.c = A.colPivHouseholderQr().solve(b);
  p.rss = (A * p.c - b).squaredNorm();
  p.dof = n - (d + 1);
  return p;
}

}  // namespace vedem::calibrate::detail

namespace vedem::calibrate::detail {

// A curve through data: piecewise-linear interpolation of the points (degree 0; points at one x
// enter as their mean) or a least-squares polynomial (degree 1-6). Evaluated inside [lo, hi] only.
struct Curve {
  double lo = 0.0, hi = 0.0;
  bool linear = true;
  std::vector<double> xs, ys;  // linear: sorted, distinct x
  Poly poly;

  double operator()(double x) const {
    if (!linear) return poly(x);
    if (x <= xs.front()) return ys.front();
    if (x >= xs.back()) return ys.back();
    const auto it = std::upper_bound(xs.begin(), xs.end(), x);
    const std::size_t k = static_cast<std::size_t>(it - xs.begin());
    const double w = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
    return ys[k - 1] + w * (ys[k] - ys[k - 1]);
  }
};

inline Curve make_curve(const std::vector<double>& x, const std::vector<double>& y, int degree) {
  Curve c;
  if (degree > 0) {
    c.linear = false;
    c.poly = fit_poly(x, y, degree);
    c.lo = c.poly.lo;
    c.hi = c.poly.hi;
    return c;
  }
  std::vector<std::size_t> idx(x.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  for (std::size_t i = 0; i < idx.size();) {
    std::size_t j = i;
    double sum = 0.0;
    while (j < idx.size() && x[idx[j]] == x[idx[i]]) sum += y[idx[j++]];
    c.xs.push_back(x[idx[i]]);
    c.ys.push_back(sum / static_cast<double>(j - i));
    i = j;
  }
  c.lo = c.xs.front();
  c.hi = c.xs.back();
  return c;
}

}  // namespace vedem::calibrate::detail
