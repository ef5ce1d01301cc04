// vedem::check_jacobian: an analytic Jacobian J = df/dx of y = f(x) (R^n -> R^m) against central
// finite differences, in the spirit of Ceres' GradientChecker. One copy for the tests and the
// library (the verify command).
//
// Differences. Every variable gets the same step h = relative_step * scale (scale: the typical size
// of the variables, in their units, so the variables must share one scale):
//   D_ij = (f_i(x + h e_j) - f_i(x - h e_j)) / ((x_j + h) - (x_j - h)),
// the denominator being the difference of the two points as stored (that removes the error of
// representing x_j +- h). The error of D_ij is the truncation h^2 f_i''' / 6 (zero for a linear f)
// plus the round-off of the two evaluations, about eps * (sum of the magnitudes of the terms of
// f_i) / h; relative_step = cbrt(eps) ~ 6e-6 balances the two for an f that varies on the scale of
// x.
//
// The norm (one, for every check): the error of an entry relative to its row,
//   e_ij = |D_ij - J_ij| / S_i,   S_i = max_k |J_ik| (the largest analytic entry of row i),
// and max_error = max over all entries of e_ij (e_ij = +inf when S_i = 0 and D_ij != 0: the
// analytic row is missing). Why rows: row i is one output f_i, and both parts of the
// finite-difference error of every entry of that row scale with that output's sensitivities, i.e.
// with S_i. An entry's own magnitude would fail small or zero entries on round-off alone; a column
// scale mixes outputs of different size and units (in the DEM system accelerations ~1e13 beside
// slip rates ~1e6) and would hide an error in the small rows.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace vedem {

// y = f(x): writes the m outputs into y, which arrives with size m.
using JacobianFunction = std::function<void(const std::vector<double>& x, std::vector<double>& y)>;
// The analytic entry J(row, col) = d f_row / d x_col.
using JacobianEntry = std::function<double(std::int64_t row, std::int64_t col)>;

struct JacobianCheckOptions {
  double scale = 1.0;                // typical size of the variables x, in their units (> 0)
  double relative_step = 6.0555e-6;  // h = relative_step * scale (> 0); default ~ cbrt(eps)
  double tolerance = 1e-6;           // an entry fails when e_ij > tolerance (> 0)
  // Throws vedem::Error naming JacobianCheckOptions, the field, its value and the rule.
  void validate() const;
};

struct JacobianCheckResult {
  double max_error = 0.0;           // max over entries of e_ij (header comment); NaN if f gave NaN
  std::int64_t row = -1, col = -1;  // where it occurred (-1 when every e_ij is 0)
  double analytic = 0.0;            // J_ij there
  double finite_difference = 0.0;   // D_ij there
  double row_scale = 0.0;           // S_i there
  double step = 0.0;                // h
  double tolerance = 0.0;           // the options' tolerance
  std::int64_t rows = 0, cols = 0;  // m, n
  std::int64_t entries = 0;         // entries compared: m n
  std::int64_t failures = 0;        // entries with e_ij > tolerance (or NaN)
  std::int64_t evaluations = 0;     // calls of f: 2 n
  bool passed() const { return failures == 0; }
  // One line: the max error, where, the two entries, the row scale, the step and the counts.
  std::string text() const;
};

// Analytic Jacobian as entries (called m n times for the row scales and m n times for the check).
JacobianCheckResult check_jacobian(const JacobianFunction& f, const std::vector<double>& x,
                                   std::int64_t rows, const JacobianEntry& analytic,
                                   const JacobianCheckOptions& options = {});

// Analytic Jacobian dense, row major: entry (i, j) at row_major[i * n + j], size m n.
JacobianCheckResult check_jacobian_dense(const JacobianFunction& f, const std::vector<double>& x,
                                         std::int64_t rows, const std::vector<double>& row_major,
                                         const JacobianCheckOptions& options = {});

// Analytic Jacobian in compressed sparse columns (m rows, n = x.size() columns): column j holds
// row_ind[k], values[k] for k in [col_ptr[j], col_ptr[j + 1]); entries not stored are zero.
JacobianCheckResult check_jacobian_csc(const JacobianFunction& f, const std::vector<double>& x,
                                       std::int64_t rows, const std::vector<std::int64_t>& col_ptr,
                                       const std::vector<std::int64_t>& row_ind,
                                       const std::vector<double>& values,
                                       const JacobianCheckOptions& options = {});

}  // namespace vedem
