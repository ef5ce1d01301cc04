// The multigrid-preconditioned CG solve of the condensed particle system (linear_solver = "amg")
// against the direct CHOLMOD solve: the stopping rule it promises CVODE, its agreement with the
// direct solution, and iteration counts that do not grow with the specimen.
#include <Eigen/Sparse>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "../system/small_specimen.hpp"
#include "newton_matrix.hpp"
#include "vedem/integrate/amg_solver.hpp"
#include "vedem/integrate/condensed_solver.hpp"

using namespace vedem;
using namespace vedem::testing;

namespace {

CondensedOptions amg_options(double rtol) {
  CondensedOptions o;
  o.particle_solver = ParticleSolver::amg;
  o.amg.rtol = rtol;
  return o;
}

}  // namespace

TEST_CASE("amg condensed solve meets CVODE's weighted-residual rule for every plate option") {
  const Specimen s = small_specimen(5, 5, 6, true);
  const auto mats = two_phase_materials();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0), W(0.5, 2.0);
  for (const SystemOptions& o : all_plate_options()) {
    const DemSystem sys(s, mats, o);
    CondensedSolver amg(sys, amg_options(1e-10)), direct(sys);
    const std::int64_t n = sys.state_size(), nd = sys.dof();
    for (double gamma : {1e-7, 1e-4, 1e-1, 10.0}) {
      INFO("mode " << int(o.mode) << " drive " << int(o.drive) << " bonding " << int(o.plates)
                   << " gamma " << gamma);
      const Eigen::SparseMatrix<double> P = newton_matrix(sys, gamma);
      // A Newton system as CVODE poses it: weights 1 / (state scale), a correction x of about
      // one weighted unit per entry (displacements 1e-9 m, velocities 1e-9 m / gamma, internal
      // displacements 1e-9 m, rotations 1e-5 rad), b = P x.
      Eigen::VectorXd x_true(n), w(n);
      for (std::int64_t i = 0; i < n; ++i) {
        const bool rot = i < 2 * nd && (i % nd) % 6 >= 3;
        double scale = rot ? 1e-5 : 1e-9;
        if (i >= nd && i < 2 * nd) scale /= gamma;
        w[i] = W(rng) / scale;
        x_true[i] = scale * U(rng);
      }
      const Eigen::VectorXd b = P * x_true;
      amg.factor(gamma);
      direct.factor(gamma);
      // CVODE's rule ||w (P x - b)||_2 <= tol, asked at 1e-3 of ||w b|| (CVODE asks 0.05 of its
      // error-test constant, a reduction of this order); the direct solve shows it is well above
      // round-off.
      const double tol = 1e-3 * w.cwiseProduct(b).norm();
      Eigen::VectorXd x(n), xd(n);
      amg.solve(b.data(), x.data(), w.data(), tol);
      direct.solve(b.data(), xd.data());
      const double res = w.cwiseProduct(P * x - b).norm();
      const double res_direct = w.cwiseProduct(P * xd - b).norm();
      INFO("residual amg " << res << ", direct " << res_direct << ", tol " << tol);
      CHECK(res_direct <= 1e-2 * tol);
      CHECK(res <= tol);
      CHECK(amg.amg_summary().last_iterations >= 1);
    }
    // One hierarchy, refreshed at every new gamma.
    CHECK(amg.amg_summary().setups == 4);
    CHECK(amg.factorizations() == 4);
  }
}

TEST_CASE("amg condensed solution equals the direct one to the bound its residual sets") {
  const Specimen s = small_specimen(6, 6, 8, true);
  const auto mats = two_phase_materials();
  SystemOptions o;  // torsion, prescribed rigid plates: S alone carries the particles
  const DemSystem sys(s, mats, o);
  CondensedSolver direct(sys);
  CondensedSolver amg(sys, amg_options(1e-12));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const std::int64_t n = sys.state_size(), nd = sys.dof();
  for (double gamma : {1e-6, 1e-3, 1.0}) {
    INFO("gamma " << gamma);
    direct.factor(gamma);
    amg.factor(gamma);
    std::vector<double> b(static_cast<std::size_t>(n));
    for (double& e : b) e = U(rng);
    std::vector<double> xd(b.size()), xa(b.size());
    direct.solve(b.data(), xd.data());
    amg.solve(b.data(), xa.data());
    // Particle DOFs: CG stops at ||D (r - S x)|| <= 1e-12 ||D r||, so the relative error of D^-1
    // x is at most cond(D S D) 1e-12; cond stays below 1e5 on this 288-particle block (its
    // stiffness spread is that of the bond areas and two phases), hence 1e-7.
    double dq = 0.0, nq = 0.0;
    for (std::int64_t i = 0; i < nd; ++i) {
      dq += (xa[i] - xd[i]) * (xa[i] - xd[i]);
      nq += xd[i] * xd[i];
    }
    CHECK(std::sqrt(dq) <= 1e-7 * std::sqrt(nq));
  }
}

TEST_CASE("amg iterations do not grow with the specimen") {
  // Stiffness-dominated steps (gamma = 1 s: S ~ gamma K, the elasticity-like operator multigrid
  // is for), rtol 1e-8. Smoothed aggregation with the rigid-body near null space converges at a
  // rate independent of size; a growth beyond 1.5x from 288 to 3,872 particles (13x) would mean
  // the hierarchy does not capture the smooth modes (plain Jacobi-preconditioned CG grows as
  // the square root of the condition number, ~N^(1/3): 2.4x over this range).
  const auto mats = two_phase_materials();
  std::vector<int> its;
  for (int k : {6, 11, 16}) {
    const DemSystem sys(small_specimen(k, k, k + k / 3, true), mats, SystemOptions{});
    CondensedSolver amg(sys, amg_options(1e-8));
    amg.factor(1.0);
    std::vector<double> b(static_cast<std::size_t>(sys.state_size()), 0.0), x(b.size());
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    for (double& e : b) e = U(rng);
    amg.solve(b.data(), x.data());
    its.push_back(amg.amg_summary().last_iterations);
    INFO(sys.free_particles() << " free particles: " << its.back() << " iterations, "
                              << amg.amg_summary().levels << " levels");
    CHECK(amg.amg_summary().levels >= 2);
  }
  INFO("iterations " << its[0] << ", " << its[1] << ", " << its[2]);
  CHECK(its[2] <= 1.5 * its[0]);
  CHECK(its[2] <= 60);
}

TEST_CASE("amg solver options name the violated rule; a failed solve says how far it got") {
  AmgOptions o;
  o.rtol = 0.0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("amg rtol = 0 must be in (0, 1)"));
  o = AmgOptions{};
  o.max_iterations = 0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("amg max_iterations = 0 must be >= 1"));
  const DemSystem sys(small_specimen(5, 5, 6, true), two_phase_materials(), SystemOptions{});
  CondensedOptions co = amg_options(1e-12);
  co.amg.max_iterations = 1;
  CondensedSolver amg(sys, co);
  amg.factor(1.0);
  std::vector<double> b(static_cast<std::size_t>(sys.state_size()), 1.0);
  CHECK_THROWS_WITH(amg.solve(b.data(), b.data()), Catch::Contains("CG did not converge") &&
                                                       Catch::Contains("after 1 iterations"));
}

TEST_CASE(
    "amg solver built from a full pattern with values written in place equals the one built "
    "from the lower triangle") {
  // A chain of 30 nodes of 6 unknowns, S = tridiagonal blocks: diagonal 3 I + B, neighbours -I
  // (strictly diagonally dominant: SPD), B a fixed symmetric coupling inside each node.
  const int nodes = 30, n = 6 * nodes;
  auto entry = [](int r, int c) {
    const int nr = r / 6, nc = c / 6, kr = r % 6, kc = c % 6;
    if (nr == nc) return (kr == kc ? 3.0 : 0.0) + 0.1 / (1.0 + kr + kc);
    if (std::abs(nr - nc) == 1) return kr == kc ? -1.0 : 0.0;
    return 0.0;
  };
  CscMatrix lower;
  lower.rows = lower.cols = n;
  lower.col_ptr.push_back(0);
  CsrPattern full;
  full.rows = n;
  full.row_ptr.push_back(0);
  for (int c = 0; c < n; ++c) {
    for (int r = c; r < n; ++r)
      if (std::abs(r / 6 - c / 6) <= 1) {
        lower.row_ind.push_back(r);
        lower.values.push_back(entry(r, c));
      }
    lower.col_ptr.push_back(static_cast<std::int64_t>(lower.row_ind.size()));
  }
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c)
      if (std::abs(r / 6 - c / 6) <= 1) full.col.push_back(c);
    full.row_ptr.push_back(static_cast<std::int64_t>(full.col.size()));
  }
  const CsrPattern full_copy = full;
  std::vector<double> scale(n), modes(n, 0.0);
  for (int i = 0; i < n; ++i) scale[i] = 1.0 + 0.01 * (i % 7);
  for (int i = 0; i < n; i += 6) modes[i] = 1.0;  // one smooth mode: the first unknown of each node
  AmgOptions o;
  o.rtol = 1e-12;
  AmgSolver from_lower(lower, 6, scale, modes, 1, o);
  AmgSolver from_full(std::move(full), 6, scale, modes, 1, o);
  from_full.assign([&](double* v) {
    for (int r = 0; r < n; ++r)
      for (std::int64_t k = full_copy.row_ptr[r]; k < full_copy.row_ptr[r + 1]; ++k)
        v[k] += entry(r, full_copy.col[static_cast<std::size_t>(k)]);
  });
  std::vector<double> b(n), x1(n), x2(n);
  for (int i = 0; i < n; ++i) b[i] = std::sin(0.3 * i);
  from_lower.solve(b.data(), x1.data());
  from_full.solve(b.data(), x2.data());
  double d2 = 0.0, n2 = 0.0;
  for (int i = 0; i < n; ++i) {
    d2 += (x1[i] - x2[i]) * (x1[i] - x2[i]);
    n2 += x1[i] * x1[i];
  }
  // Both solve the same scaled matrix to a relative residual of 1e-12; cond(S) < 10 here
  // (Gershgorin: eigenvalues in [0.5, 5.6]), so the solutions agree to about 1e-11.
  CHECK(std::sqrt(d2 / n2) < 1e-10);
  // Each way of giving values refuses the other.
  CHECK_THROWS_WITH(from_lower.assign([](double*) {}), Catch::Contains("full pattern"));
  CHECK_THROWS_WITH(from_full.update(lower.values), Catch::Contains("assign()"));
  // A pattern that is not a multiple of the block, or not sorted, is refused by name.
  CsrPattern odd = full_copy;
  odd.rows = n - 1;
  CHECK_THROWS_WITH(AmgSolver(odd, 6, scale, modes, 1, o),
                    Catch::Contains("multiple of block_size"));
  CsrPattern unsorted = full_copy;
  std::swap(unsorted.col[0], unsorted.col[1]);
  CHECK_THROWS_WITH(AmgSolver(unsorted, 6, scale, modes, 1, o), Catch::Contains("not sorted"));
}
