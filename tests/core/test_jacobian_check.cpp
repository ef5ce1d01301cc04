// Tests of vedem::check_jacobian (jacobian_check.hpp): an exact Jacobian passes in all three forms
// (entries, dense, CSC) with the same result, a wrong entry or a missing row is caught where it is,
// the error of the difference is the truncation the step rule predicts, NaN fails, and bad input
// is a named error.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <vector>

#include "vedem/core/error.hpp"
#include "vedem/core/jacobian_check.hpp"

using namespace vedem;
using Catch::Contains;

namespace {

// f: R^3 -> R^4, smooth, with a constant last output (an all-zero Jacobian row).
void f(const std::vector<double>& x, std::vector<double>& y) {
  y[0] = x[0] * x[0] * x[1];
  y[1] = std::sin(x[1]) + x[2] * x[2] * x[2];
  y[2] = std::exp(x[0]) * x[2];
  y[3] = 5.0;
}

double df(const std::vector<double>& x, std::int64_t i, std::int64_t j) {
  const double J[4][3] = {{2.0 * x[0] * x[1], x[0] * x[0], 0.0},
                          {0.0, std::cos(x[1]), 3.0 * x[2] * x[2]},
                          {std::exp(x[0]) * x[2], 0.0, std::exp(x[0])},
                          {0.0, 0.0, 0.0}};
  return J[i][j];
}

const std::vector<double> kX{0.7, -1.3, 0.4};

std::vector<double> dense(const std::vector<double>& x) {
  std::vector<double> d;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) d.push_back(df(x, i, j));
  return d;
}

// The Jacobian's nonzeros in CSC.
struct Csc {
  std::vector<std::int64_t> col_ptr{0}, row_ind;
  std::vector<double> values;
};

Csc csc(const std::vector<double>& x) {
  Csc c;
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 4; ++i)
      if (df(x, i, j) != 0.0) {
        c.row_ind.push_back(i);
        c.values.push_back(df(x, i, j));
      }
    c.col_ptr.push_back(static_cast<std::int64_t>(c.row_ind.size()));
  }
  return c;
}

}  // namespace

TEST_CASE("check_jacobian: an exact Jacobian passes, in every form with the same result",
          "[core][jacobian_check]") {
  JacobianCheckOptions o;  // scale 1 (the variables are O(1)), h = cbrt(eps) ~ 6e-6
  o.tolerance = 1e-8;
  const auto entry = [](std::int64_t i, std::int64_t j) { return df(kX, i, j); };
  const JacobianCheckResult a = check_jacobian(f, kX, 4, entry, o);
  INFO(a.text());
  // Truncation h^2 |f'''| / 6 ~ 1e-11 and round-off eps |f| / h ~ 4e-11, on entries and row
  // scales of O(1): the error must be of that size, far below 1e-8.
  CHECK(a.passed());
  CHECK(a.max_error < 1e-9);
  CHECK(a.failures == 0);
  CHECK(a.entries == 12);
  CHECK(a.evaluations == 6);
  CHECK(a.rows == 4);
  CHECK(a.cols == 3);
  CHECK(a.step == o.relative_step);
  CHECK(a.row != 3);  // the constant output: both zero, no error

  const Csc c = csc(kX);
  const JacobianCheckResult b = check_jacobian_dense(f, kX, 4, dense(kX), o);
  const JacobianCheckResult s = check_jacobian_csc(f, kX, 4, c.col_ptr, c.row_ind, c.values, o);
  for (const JacobianCheckResult* r : {&b, &s}) {
    // The same differences against the same entries: the same numbers, bit for bit.
    CHECK(r->max_error == a.max_error);
    CHECK(r->row == a.row);
    CHECK(r->col == a.col);
    CHECK(r->finite_difference == a.finite_difference);
    CHECK(r->entries == a.entries);
  }
}

TEST_CASE("check_jacobian: one wrong entry is caught at that entry, a missing row as infinite",
          "[core][jacobian_check]") {
  JacobianCheckOptions o;
  o.tolerance = 1e-8;
  // d f_1 / d x_2 off by 1e-5 of itself: error 1e-5 |J_12| / S_1 (S_1 = |J_12| = 0.48 here).
  std::vector<double> J = dense(kX);
  const double wrong = J[1 * 3 + 2] * (1.0 + 1e-5);
  J[1 * 3 + 2] = wrong;
  const JacobianCheckResult r = check_jacobian_dense(f, kX, 4, J, o);
  INFO(r.text());
  CHECK_FALSE(r.passed());
  CHECK(r.failures == 1);
  CHECK(r.row == 1);
  CHECK(r.col == 2);
  CHECK(r.analytic == wrong);
  CHECK(r.row_scale == std::abs(wrong));  // the largest analytic entry of row 1
  // The error is the planted one up to the difference's own error (~1e-10 of the row).
  CHECK(r.max_error == Approx(1e-5 / (1.0 + 1e-5)).epsilon(1e-4));

  // Row 2 left out of a CSC matrix: the row scale is 0 and the differences are not.
  Csc c = csc(kX);
  Csc no_row2;
  for (int j = 0; j < 3; ++j) {
    for (auto k = c.col_ptr[j]; k < c.col_ptr[j + 1]; ++k)
      if (c.row_ind[k] != 2) {
        no_row2.row_ind.push_back(c.row_ind[k]);
        no_row2.values.push_back(c.values[k]);
      }
    no_row2.col_ptr.push_back(static_cast<std::int64_t>(no_row2.row_ind.size()));
  }
  const JacobianCheckResult m =
      check_jacobian_csc(f, kX, 4, no_row2.col_ptr, no_row2.row_ind, no_row2.values, o);
  INFO(m.text());
  CHECK(m.max_error == std::numeric_limits<double>::infinity());
  CHECK(m.row == 2);
  CHECK(m.failures == 2);  // d f_2 / d x_0 and d f_2 / d x_2
}

TEST_CASE(
    "check_jacobian: the error is the central difference's truncation, h = relative_step * scale",
    "[core][jacobian_check]") {
  // f = x^3 at x = 1: D = ((1 + h)^3 - (1 - h)^3) / 2h = 3 + h^2 exactly, so e = h^2 / 3 with
  // h = 1e-3 * 2 (round-off eps / h ~ 1e-13 is negligible beside 1.3e-6).
  JacobianCheckOptions o;
  o.scale = 2.0;
  o.relative_step = 1e-3;
  o.tolerance = 1e-3;
  const auto cube = [](const std::vector<double>& x, std::vector<double>& y) {
    y[0] = x[0] * x[0] * x[0];
  };
  const JacobianCheckResult r = check_jacobian(
      cube, {1.0}, 1, [](std::int64_t, std::int64_t) { return 3.0; }, o);
  INFO(r.text());
  CHECK(r.step == 2e-3);
  CHECK(r.max_error == Approx(4e-6 / 3.0).epsilon(1e-6));
  CHECK(r.finite_difference == Approx(3.0 + 4e-6).epsilon(1e-12));
  CHECK(r.passed());
  o.tolerance = 1e-6;  // below the truncation: the same difference fails
  CHECK(check_jacobian(
            cube, {1.0}, 1, [](std::int64_t, std::int64_t) { return 3.0; }, o)
            .failures == 1);
}

TEST_CASE("check_jacobian: NaN fails, bad input names the field", "[core][jacobian_check]") {
  const auto nan_f = [](const std::vector<double>& x, std::vector<double>& y) {
    y[0] = x[0] > 0.5 ? std::nan("") : x[0];
  };
  const auto one = [](std::int64_t, std::int64_t) { return 1.0; };
  const JacobianCheckResult r = check_jacobian(nan_f, {0.5}, 1, one);
  CHECK(std::isnan(r.max_error));
  CHECK(r.failures == 1);
  CHECK_FALSE(r.passed());

  JacobianCheckOptions o;
  o.scale = -1.0;
  CHECK_THROWS_WITH(check_jacobian(f, kX, 4, one, o),
                    "JacobianCheckOptions: scale = -1 must be positive and finite");
  o = JacobianCheckOptions{};
  o.tolerance = 0.0;
  CHECK_THROWS_WITH(o.validate(),
                    "JacobianCheckOptions: tolerance = 0 must be positive and finite");
  CHECK_THROWS_WITH(check_jacobian(f, {}, 4, one), Contains("x is empty"));
  CHECK_THROWS_WITH(check_jacobian_dense(f, kX, 4, std::vector<double>(11)),
                    Contains("the matrix has 11 entries, expected rows 4 x cols 3"));
  CHECK_THROWS_WITH(check_jacobian_csc(f, kX, 4, {0, 1, 1, 1}, {7}, {1.0}),
                    Contains("row_ind[0] = 7 is outside [0, rows = 4)"));
  const auto resize = [](const std::vector<double>&, std::vector<double>& y) { y.resize(2); };
  CHECK_THROWS_WITH(check_jacobian(resize, kX, 4, one), Contains("f left y with 2 entries"));
  // A step lost next to a large x.
  o = JacobianCheckOptions{};
  o.relative_step = 1e-20;
  CHECK_THROWS_WITH(check_jacobian(f, {1e3, 1.0, 1.0}, 4, one, o),
                    Contains("vanishes beside x[0]"));
}
