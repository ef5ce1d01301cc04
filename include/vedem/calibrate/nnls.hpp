// vedem::calibrate::nnls: non-negative least squares by the active-set method of Lawson and
// Hanson (Solving Least Squares Problems, 1974, ch. 23):
//   minimise || A x - b ||_2  subject to  x >= 0
// Used to find GK compliances on a fixed grid of retardation times, where J*(w) is linear in
// 1/E_m, 1/C_m and 1/E_i. Unitless (units are those of A and b).
#pragma once

#include <Eigen/Dense>

namespace vedem::calibrate {

struct NnlsResult {
  Eigen::VectorXd x;
  double residual_norm = 0.0;  // ||A x - b||
  int iterations = 0;          // outer iterations (variables added)
  bool converged = false;      // Kuhn-Tucker conditions met within the tolerance
};

// tolerance <= 0: 10 eps ||A||_1 max(m, n) (the usual default). max_iterations <= 0: 3 n.
// Throws vedem::Error when A and b do not match or hold a non-finite value.
NnlsResult nnls(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, double tolerance = 0.0,
                int max_iterations = 0);

}  // namespace vedem::calibrate
