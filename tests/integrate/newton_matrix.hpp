// The Newton matrix I - gamma J of a linear DemSystem (its assembled Jacobian) as an Eigen sparse
// matrix, for comparing the condensed solvers with a plain sparse solve.
#pragma once

#include <Eigen/Sparse>
#include <vector>

#include "vedem/system/dem_system.hpp"

namespace vedem::testing {

inline Eigen::SparseMatrix<double> newton_matrix(const DemSystem& sys, double gamma) {
  const CscMatrix& J = sys.jacobian();
  std::vector<Eigen::Triplet<double>> t;
  for (std::int64_t c = 0; c < J.cols; ++c)
    for (auto k = J.col_ptr[c]; k < J.col_ptr[c + 1]; ++k)
      t.emplace_back(static_cast<int>(J.row_ind[k]), static_cast<int>(c),
                     (J.row_ind[k] == c ? 1.0 : 0.0) - gamma * J.values[k]);
  Eigen::SparseMatrix<double> P(static_cast<int>(J.rows), static_cast<int>(J.cols));
  P.setFromTriplets(t.begin(), t.end());
  P.makeCompressed();
  return P;
}

}  // namespace vedem::testing
