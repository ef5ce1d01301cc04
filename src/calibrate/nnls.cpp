#include "vedem/calibrate/nnls.hpp"

#include <limits>
#include <vector>

#include "vedem/core/error.hpp"

namespace vedem::calibrate {

NnlsResult nnls(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, double tol, int max_it) {
  const Eigen::Index m = A.rows(), n = A.cols();
  if (b.size() != m)
    throw Error("nnls: A has " + std::to_string(m) + " rows but b has " + std::to_string(b.size()));
  if (!A.allFinite() || !b.allFinite()) throw Error("nnls: A or b holds a non-finite value");
  if (tol <= 0.0)
    tol = 10.0 * std::numeric_limits<double>::epsilon() * A.cwiseAbs().colwise().sum().maxCoeff() *
          static_cast<double>(std::max(m, n));
  if (max_it <= 0) max_it = static_cast<int>(3 * n);

  NnlsResult r;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  std::vector<bool> passive(static_cast<std::size_t>(n), false);
  std::vector<bool> blocked(static_cast<std::size_t>(n), false);
  Eigen::VectorXd w = A.transpose() * (b - A * x);

  // Least squares on the passive set; entries outside it are 0.
  auto solve_passive = [&]() {
    std::vector<Eigen::Index> idx;
    for (Eigen::Index j = 0; j < n; ++j)
      if (passive[static_cast<std::size_t>(j)]) idx.push_back(j);
    Eigen::MatrixXd Ap(m, static_cast<Eigen::Index>(idx.size()));
    for (std::size_t k = 0; k < idx.size(); ++k)
      Ap.col(static_cast<Eigen::Index>(k)) = A.col(idx[k]);
    const Eigen::VectorXd zp = Ap.colPivHouseholderQr().solve(b);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
    for (std::size_t k = 0; k < idx.size(); ++k) z[idx[k]] = zp[static_cast<Eigen::Index>(k)];
    return z;
  };

  while (r.iterations < max_it) {
    // The most promising variable not yet free.
    Eigen::Index t = -1;
    double wmax = tol;
    for (Eigen::Index j = 0; j < n; ++j)
      if (!passive[static_cast<std::size_t>(j)] && !blocked[static_cast<std::size_t>(j)] &&
          w[j] > wmax) {
        wmax = w[j];
        t = j;
      }
    if (t < 0) {
      r.converged = true;
      break;
    }
    ++r.iterations;
    passive[static_cast<std::size_t>(t)] = true;
    for (int inner = 0; inner <= n; ++inner) {
      Eigen::VectorXd z = solve_passive();
      if (inner == 0 && z[t] <= 0.0) {
        // Degenerate (t is dependent on the free set to round-off): leave it out for good.
        passive[static_cast<std::size_t>(t)] = false;
        blocked[static_cast<std::size_t>(t)] = true;
        break;
      }
      bool feasible = true;
      for (Eigen::Index j = 0; j < n; ++j)
        if (passive[static_cast<std::size_t>(j)] && z[j] <= 0.0) feasible = false;
      if (feasible) {
        x = z;
        break;
      }
      // Step from x towards z as far as feasibility allows, and drop the variables that hit 0.
      double alpha = 1.0;
      for (Eigen::Index j = 0; j < n; ++j)
        if (passive[static_cast<std::size_t>(j)] && z[j] <= 0.0)
          alpha = std::min(alpha, x[j] / (x[j] - z[j]));
      x += alpha * (z - x);
      const double xtol = 100.0 * std::numeric_limits<double>::epsilon() * x.cwiseAbs().maxCoeff();
      for (Eigen::Index j = 0; j < n; ++j)
        if (passive[static_cast<std::size_t>(j)] && x[j] <= xtol) {
          passive[static_cast<std::size_t>(j)] = false;
          x[j] = 0.0;
        }
    }
    w = A.transpose() * (b - A * x);
  }
  r.x = x;
  r.residual_norm = (A * x - b).norm();
  return r;
}

}  // namespace vedem::calibrate
