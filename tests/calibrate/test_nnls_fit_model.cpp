// Tests of the NNLS solver and the GK/Burgers model fits (gradient, recovery of known laws).
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "synthetic.hpp"
#include "vedem/calibrate/fit_model.hpp"
#include "vedem/calibrate/nnls.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/jacobian_check.hpp"

using namespace vedem;
using namespace vedem::calibrate;

namespace {
// A deterministic, well-conditioned test matrix.
Eigen::MatrixXd test_matrix(int m, int n) {
  Eigen::MatrixXd A(m, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j)
      A(i, j) = std::sin(1.0 + 0.7 * i + 1.3 * j * j) + (i == j ? 2.0 : 0.0);
  return A;
}

std::vector<MasterPoint> curve_points(const GKModel& g, double lo, double hi, int n) {
  std::vector<MasterPoint> p;
  for (int i = 0; i <= n; ++i) {
    const double w = std::pow(10.0, lo + (hi - lo) * i / n);
    p.push_back(MasterPoint{w, g.modulus_abs_Pa(w), g.phase_deg(w)});
  }
  return p;
}
}  // namespace

TEST_CASE("nnls: a non-negative exact solution is recovered", "[nnls]") {
  const Eigen::MatrixXd A = test_matrix(20, 5);
  Eigen::VectorXd x(5);
  x << 1.0, 0.0, 2.5, 0.0, 0.3;
  const NnlsResult r = nnls(A, A * x);
  REQUIRE(r.converged);
  // Exact data: the active set ends on the true support, so only round-off remains.
  CHECK((r.x - x).norm() < 1e-12);
  CHECK(r.residual_norm < 1e-12);
}

TEST_CASE("nnls: the constrained optimum equals the best feasible subset (brute force)", "[nnls]") {
  const Eigen::MatrixXd A = test_matrix(12, 5);
  Eigen::VectorXd b(12);
  for (int i = 0; i < 12; ++i) b[i] = std::cos(0.9 * i) - 0.4;  // unconstrained LS has negatives
  const Eigen::VectorXd xls = A.colPivHouseholderQr().solve(b);
  REQUIRE(xls.minCoeff() < 0.0);
  const NnlsResult r = nnls(A, b);
  REQUIRE(r.converged);
  CHECK(r.x.minCoeff() >= 0.0);
  // Kuhn-Tucker: gradient w = A^T (b - A x) is <= 0 on the zero set and 0 on the free set.
  const Eigen::VectorXd w = A.transpose() * (b - A * r.x);
  for (int j = 0; j < 5; ++j) {
    if (r.x[j] > 0)
      CHECK(std::abs(w[j]) < 1e-10);
    else
      CHECK(w[j] < 1e-10);
  }
  double best = 1e300;
  for (int mask = 0; mask < 32; ++mask) {
    std::vector<int> cols;
    for (int j = 0; j < 5; ++j)
      if (mask & (1 << j)) cols.push_back(j);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(5);
    if (!cols.empty()) {
      Eigen::MatrixXd As(12, static_cast<Eigen::Index>(cols.size()));
      for (std::size_t k = 0; k < cols.size(); ++k)
        As.col(static_cast<Eigen::Index>(k)) = A.col(cols[k]);
      const Eigen::VectorXd z = As.colPivHouseholderQr().solve(b);
      if (z.minCoeff() < 0) continue;
      for (std::size_t k = 0; k < cols.size(); ++k) x[cols[k]] = z[static_cast<Eigen::Index>(k)];
    }
    best = std::min(best, (A * x - b).norm());
  }
  CHECK(r.residual_norm == Approx(best).epsilon(1e-12));
  CHECK_THROWS_WITH(nnls(A, Eigen::VectorXd::Zero(3)), Catch::Contains("12 rows but b has 3"));
}

TEST_CASE("gk_objective: the analytic gradient matches central differences", "[fit]") {
  const GKModel g = GKModel::generalized_kelvin(1e9, 1e6, {{2e8, 2e4}, {5e7, 5e5}, {1e7, 1e6}});
  const auto pts = curve_points(g, -3, 4, 40);
  // A point away from the optimum (log-parameters perturbed), so every component is non-zero.
  std::vector<double> p{std::log(1.3e-9), std::log(0.7e-6)};
  for (const auto& k : g.kelvin()) {
    p.push_back(std::log(1.2 / k.E_Pa));
    p.push_back(std::log(0.8 * k.tau_s()));
  }
  for (Objective obj : {Objective::log, Objective::seed002}) {
    std::vector<double> grad;
    const double f = gk_objective(pts, p, obj, &grad);
    REQUIRE(f > 0.0);
    // The gradient as the one row of the Jacobian of f (core/jacobian_check.hpp: errors relative
    // to the largest gradient component S). Central differences in log-parameters, h = 1e-5:
    // truncation ~ h^2 f''' / 6 ~ 1e-10 of S (f varies on the scale 1 of a log-parameter) and
    // round-off ~ eps f / h ~ 2e-11 f / S of it; the bound 1e-6 leaves room for f''' and f / S
    // of a few hundred.
    const JacobianFunction objective = [&](const std::vector<double>& q, std::vector<double>& y) {
      y[0] = gk_objective(pts, q, obj, nullptr);
    };
    JacobianCheckOptions o;
    o.scale = 1.0;
    o.relative_step = 1e-5;
    o.tolerance = 1e-6;
    const JacobianCheckResult r = check_jacobian_dense(objective, p, 1, grad, o);
    INFO("objective " << (obj == Objective::log ? "log" : "seed002") << ": " << r.text());
    CHECK(r.passed());
  }
}

TEST_CASE("fit_burgers recovers a Burgers law from its own curve", "[fit]") {
  const GKModel truth = GKModel::burgers(3e8, 2e6, 5e7, 4e5);
  const auto pts = curve_points(truth, -3, 3, 60);
  for (Objective obj : {Objective::log, Objective::seed002}) {
    ModelFitOptions o;
    o.objective = obj;
    const ModelFit f = fit_burgers(pts, o);
    REQUIRE(f.model.kelvin_count() == 1);
    // Exact data, 4 parameters: the tau scan plus NNLS lands next to the optimum and L-BFGS
    // converges to ~1e-8 relative in every parameter (measured); 1e-5 leaves room for a
    // different path of the optimizer on another platform, and still fails a wrong answer.
    CHECK(f.model.Em_Pa() == Approx(3e8).epsilon(1e-5));
    CHECK(f.model.Cm_Pa_s() == Approx(2e6).epsilon(1e-5));
    CHECK(f.model.kelvin()[0].E_Pa == Approx(5e7).epsilon(1e-5));
    CHECK(f.model.kelvin()[0].C_Pa_s == Approx(4e5).epsilon(1e-5));
    CHECK(f.errors.Gstar_pct < 1e-4);
    CHECK(f.errors.phase_deg < 1e-4);
  }
}

TEST_CASE("select_gk recovers a smooth 20-element spectrum over 9 decades", "[fit]") {
  const GKModel truth = testing::binder_truth();
  const auto pts = curve_points(truth, -3.5, 5.5, 90);
  const ModelSelection s = select_gk(pts, 0, 0.0, 0.0);
  REQUIRE(s.report.chosen >= 0);
  const ModelFit& f = s.best;
  INFO("N = " << f.model.kelvin_count() << ", " << f.errors.text());
  // A discrete GK on a log grid of ~2 elements per decade reproduces this smooth spectrum to a
  // few 1e-3 % and 1e-3 deg on average (measured 0.0035 % and 0.0024 deg with N = 19; the
  // largest errors, 0.05 % and 0.04 deg, sit at the ends of the range where the grid ends).
  CHECK(f.errors.Gstar_pct < 0.02);
  CHECK(f.errors.phase_deg < 0.01);
  CHECK(f.model.kelvin_count() >= 8);
  // Between the data points the fit follows the truth as closely (measured 0.055 %, 0.028 deg).
  for (double lw = -3.4; lw <= 5.4; lw += 0.013) {
    const double w = std::pow(10.0, lw);
    CHECK(std::abs(f.model.modulus_abs_Pa(w) / truth.modulus_abs_Pa(w) - 1.0) < 1.5e-3);
    CHECK(std::abs(f.model.phase_deg(w) - truth.phase_deg(w)) < 0.05);
  }
  // Candidates were tried in order and the scan stopped by the patience rule or N_max.
  CHECK(s.report.candidates.front().grid_size == 1);
  CHECK(s.report.candidates.front().errors.Gstar_pct > 10.0);  // a Burgers cannot do this
}

TEST_CASE("model fits reject bad input", "[fit]") {
  CHECK_THROWS_WITH(fit_gk({{1, 1e6, 40}, {2, 2e6, 41}}, 3), Catch::Contains("at least 3 points"));
  CHECK_THROWS_WITH(fit_gk({{1, 1e6, 40}, {2, 2e6, 41}, {3, 3e6, 95}}, 1),
                    Catch::Contains("must be in (0, 90]"));
  CHECK_THROWS_WITH(fit_gk({{1, 1e6, 40}, {2, 2e6, 41}, {3, 3e6, 42}}, 0),
                    Catch::Contains("at least 1"));
  CHECK_THROWS_WITH(fit_gk({{1, 1e6, 40}, {2, 2e6, 41}, {3, 3e6, 42}}, 5),
                    Catch::Contains("cannot determine"));
  CHECK_THROWS_WITH(parse_objective("l2"), Catch::Contains("objective = 'l2'"));
}
