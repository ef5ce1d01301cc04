// The condensed Newton solve equals a direct sparse LU solve of (I - gamma J) x = b.
#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <catch2/catch.hpp>
#include <random>

#include "../system/small_specimen.hpp"
#include "newton_matrix.hpp"
#include "vedem/integrate/condensed_solver.hpp"

using namespace vedem;
using namespace vedem::testing;

TEST_CASE("condensed solve equals the full sparse LU solve for every plate option and step size") {
  const Specimen s = small_specimen(3, 3, 4, true);
  const auto mats = two_phase_materials();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (const SystemOptions& o : all_plate_options()) {
    const PlateMode mode = o.mode;
    const PlateDrive drive = o.drive;
    const PlateBonding bonding = o.plates;
    const DemSystem sys(s, mats, o);
    CondensedSolver cs(sys);
    for (double gamma : {1e-8, 1e-5, 1e-2, 10.0}) {
      const Eigen::SparseMatrix<double> P = newton_matrix(sys, gamma);
      Eigen::SparseLU<Eigen::SparseMatrix<double>> lu(P);
      REQUIRE(lu.info() == Eigen::Success);
      Eigen::VectorXd b(P.rows());
      for (int i = 0; i < b.size(); ++i) b[i] = U(rng);
      const Eigen::VectorXd x_lu = lu.solve(b);
      cs.factor(gamma);
      Eigen::VectorXd x = b;
      cs.solve(x.data(), x.data());  // in place: x aliases b
      INFO("mode " << int(mode) << " drive " << int(drive) << " bonding " << int(bonding)
                   << " gamma " << gamma);
      // Backward error (normwise, relative to |P| |x| + |b|) at round-off for every option.
      // The forward difference to the LU solution is bounded by the condition number of P,
      // which in these unscaled units (m, m/s, internal displacements; |J| ~ k/m ~ 1e12 1/s^2)
      // is small only for the rigid prescribed plate at moderate gamma: compared there.
      const double res = (P * x - b).norm() / ((P.cwiseAbs() * x.cwiseAbs()).norm() + b.norm());
      const double res_lu =
          (P * x_lu - b).norm() / ((P.cwiseAbs() * x_lu.cwiseAbs()).norm() + b.norm());
      INFO("backward error condensed " << res << ", LU " << res_lu << "; difference "
                                       << (x - x_lu).norm() / x_lu.norm());
      CHECK(res <= 1e-14);
      if (bonding == PlateBonding::rigid && drive == PlateDrive::prescribed && gamma <= 1e-2)
        CHECK((x - x_lu).norm() <= 1e-8 * x_lu.norm());
    }
    CHECK(cs.factorizations() == 4);
    CHECK(cs.condensed_size() == sys.dof());
    // Chains are grouped by shape: the mastic's GK9 (normal and alpha-scaled tangential alike),
    // the aggregate's Burgers normal and solid tangential, the pair's Maxwell; at most 4 shapes
    // however many contacts (the specimen has dozens), at least the mastic's.
    INFO(sys.contacts().size() << " contacts");
    CHECK(cs.chain_shapes() >= 1);
    CHECK(cs.chain_shapes() <= 4);
  }
}

TEST_CASE("condensed solver refuses to solve before factoring and rejects a bad gamma") {
  const DemSystem sys(small_specimen(3, 3, 3, true), two_phase_materials(), SystemOptions{});
  CondensedSolver cs(sys);
  std::vector<double> b(sys.state_size(), 1.0);
  CHECK_THROWS_WITH(cs.solve(b.data(), b.data()), Catch::Contains("solve before factor"));
  CHECK_THROWS_WITH(cs.factor(-1.0), Catch::Contains("gamma"));
}

TEST_CASE("condensed solver: a stored factor solves as a fresh one; the rule and the budget hold") {
  const Specimen s = small_specimen(3, 3, 4, true);
  const DemSystem sys(s, two_phase_materials(), SystemOptions{});
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<double> b(static_cast<std::size_t>(sys.state_size()));
  for (double& v : b) v = U(rng);
  auto solve_at = [&](CondensedSolver& cs) {
    std::vector<double> x(b.size());
    cs.solve(b.data(), x.data());
    return x;
  };
  CondensedSolver fresh(sys);
  fresh.factor(1e-3);
  const std::vector<double> x1 = solve_at(fresh);

  CondensedSolver cs(sys);
  CHECK(cs.factors_stored() == 0);
  CHECK_FALSE(cs.use_cached(1e-3, 0.2));  // nothing stored yet
  cs.factor(1e-3);
  cs.factor(1e-2);
  cs.factor(1e-1);
  CHECK(cs.factors_stored() == 3);  // the default budget holds many factors of this size
  // 1.1e-3 is within 20 % of 1e-3 only: that factor becomes the current one, gamma() its gamma.
  REQUIRE(cs.use_cached(1.1e-3, 0.2));
  CHECK(cs.gamma() == 1e-3);
  CHECK(cs.factor_reuses() == 1);
  CHECK(cs.factorizations() == 3);
  // The same numbers as a solver that factored at 1e-3 itself: the stored factor and the
  // elimination of that gamma, exactly.
  CHECK(solve_at(cs) == x1);
  CHECK_FALSE(cs.use_cached(3e-3, 0.2));  // 3e-3 is within 20 % of none
  CHECK(cs.gamma() == 1e-3);              // unchanged
  // The nearest of two candidates: 1.5e-2 is within 60 % of 1e-2 (50 %) and of 1e-1 (85 % away:
  // not) -> 1e-2.
  REQUIRE(cs.use_cached(1.5e-2, 0.6));
  CHECK(cs.gamma() == 1e-2);

  // No budget: only the factor in use; the earlier gammas are gone.
  CondensedOptions none;
  none.factor_cache_bytes = 0.0;
  CondensedSolver one(sys, none);
  one.factor(1e-3);
  one.factor(1e-2);
  CHECK(one.factors_stored() == 1);
  CHECK_FALSE(one.use_cached(1e-3, 0.2));
  CHECK(one.use_cached(1.05e-2, 0.2));  // the current one is still found
  // A budget for about two factors: the least recently used one is replaced by the third.
  CondensedOptions two;
  {
    CondensedSolver probe(sys, none);
    probe.factor(1e-3);
    two.factor_cache_bytes = 2.5 * probe.factor_bytes();
  }
  CondensedSolver lru(sys, two);
  lru.factor(1e-3);
  lru.factor(1e-2);
  REQUIRE(lru.use_cached(1e-3, 0.0));  // 1e-3 used last: 1e-2 is now the oldest
  lru.factor(1e-1);
  CHECK(lru.factors_stored() == 2);
  CHECK(lru.use_cached(1e-3, 0.0));
  CHECK_FALSE(lru.use_cached(1e-2, 0.0));
  CHECK(lru.use_cached(1e-1, 0.0));

  // The amg solver stores nothing.
  CondensedOptions amg;
  amg.particle_solver = ParticleSolver::amg;
  CondensedSolver a(sys, amg);
  a.factor(1e-3);
  CHECK_FALSE(a.use_cached(1e-3, 0.2));
  CondensedOptions bad;
  bad.factor_cache_bytes = -1.0;
  CHECK_THROWS_WITH(CondensedSolver(sys, bad),
                    Catch::Contains("factor_cache_bytes = -1 must be non-negative"));
}
