// CondensedSolver::condensed_lower(): the lower triangle of the matrix S the solver factors (the
// bench compares linear solvers on it). With b = [0 | b_v | 0] the condensed right-hand side is
// M b_v (condensed_solver.hpp), so the solve's x_q must satisfy S x_q = M b_v with S rebuilt from
// condensed_lower(): that ties the exposed matrix to the one factored.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "../system/small_specimen.hpp"
#include "vedem/integrate/condensed_solver.hpp"

using namespace vedem;
using namespace vedem::testing;

TEST_CASE("condensed_lower is the lower triangle of the factored S", "[condensed]") {
  const Specimen s = small_specimen(3, 3, 4, true);
  const auto mats = two_phase_materials();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (const SystemOptions& o : all_plate_options()) {
    const DemSystem sys(s, mats, o);
    CondensedSolver cs(sys);
    CHECK(cs.condensed_lower().nnz() == 0);  // nothing assembled before the first factor()
    for (double gamma : {1e-5, 1e-2}) {
      cs.factor(gamma);
      const CscMatrix S = cs.condensed_lower();
      const std::int64_t n = cs.condensed_size();
      REQUIRE(S.rows == n);
      REQUIRE(S.cols == n);
      REQUIRE(S.nnz() == cs.condensed_nonzeros());
      for (std::int64_t c = 0; c < n; ++c)
        for (std::int64_t k = S.col_ptr[c]; k < S.col_ptr[c + 1]; ++k) {
          CHECK(S.row_ind[k] >= c);                                      // lower triangle
          if (k > S.col_ptr[c]) CHECK(S.row_ind[k] > S.row_ind[k - 1]);  // sorted
        }
      // x = solve([0 | b_v | 0]); y = S x_q by both triangles of S; r = M b_v.
      std::vector<double> b(sys.state_size(), 0.0), x(sys.state_size());
      for (std::int64_t i = 0; i < n; ++i) b[n + i] = U(rng);
      cs.solve(b.data(), x.data());
      std::vector<double> y(n, 0.0), r(n, 0.0);
      double s_max = 0.0, x_max = 0.0;
      for (std::int64_t c = 0; c < n; ++c) {
        x_max = std::max(x_max, std::abs(x[c]));
        for (std::int64_t k = S.col_ptr[c]; k < S.col_ptr[c + 1]; ++k) {
          const std::int64_t row = S.row_ind[k];
          s_max = std::max(s_max, std::abs(S.values[k]));
          y[row] += S.values[k] * x[c];
          if (row != c) y[c] += S.values[k] * x[row];
        }
      }
      const int nodes = sys.free_particles() + (sys.plate_node() >= 0 ? 1 : 0);
      for (int node = 0; node < nodes; ++node) {
        const std::vector<double> M = sys.mass_block(node);
        const int d = sys.node_dof(node);
        const std::int64_t off = sys.node_offset(node);
        for (int i = 0; i < d; ++i)
          for (int j = 0; j < d; ++j)
            r[off + i] += M[static_cast<std::size_t>(i) * d + j] * b[n + off + j];
      }
      // A Cholesky solve is backward stable: |S x - r| <= c n eps |S| |x| with c of order one;
      // 1e-10 of |S| |x| leaves room for c n (n is a few hundred here) and fails for any other
      // matrix than the one factored (a wrong entry shows at its own size).
      double worst = 0.0;
      for (std::int64_t i = 0; i < n; ++i) worst = std::max(worst, std::abs(y[i] - r[i]));
      CHECK(worst <= 1e-10 * s_max * x_max);
    }
  }
}
