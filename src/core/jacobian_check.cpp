// check_jacobian: analytic Jacobian vs central finite differences, error relative to each row's
// largest analytic entry (jacobian_check.hpp).
#include "vedem/core/jacobian_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "vedem/core/error.hpp"

namespace vedem {

namespace {

// Writes analytic column `col` (m entries) into `column`.
using FillColumn = std::function<void(std::int64_t col, std::vector<double>& column)>;

std::string text_of(std::int64_t v) { return std::to_string(v); }

void require_shape(const std::vector<double>& x, std::int64_t rows) {
  if (x.empty()) throw Error("check_jacobian: x is empty (at least one variable is needed)");
  if (rows < 1) throw Error("check_jacobian: rows = " + text_of(rows) + " must be >= 1");
}

// f(x) into y (size rows), refusing a callback that changed the size of y.
void evaluate(const JacobianFunction& f, const std::vector<double>& x, std::vector<double>& y,
              std::int64_t rows) {
  y.assign(static_cast<std::size_t>(rows), 0.0);
  f(x, y);
  if (static_cast<std::int64_t>(y.size()) != rows)
    throw Error("check_jacobian: f left y with " + text_of(static_cast<std::int64_t>(y.size())) +
                " entries, expected rows = " + text_of(rows));
}

// The entry's error relative to its row scale (jacobian_check.hpp).
double entry_error(double fd, double analytic, double row_scale) {
  const double diff = std::abs(fd - analytic);
  if (row_scale > 0.0) return diff / row_scale;
  return diff == 0.0 ? 0.0 : std::numeric_limits<double>::infinity();
}

// The column loop shared by the three forms of the analytic Jacobian.
JacobianCheckResult compare(const JacobianFunction& f, const std::vector<double>& x,
                            std::int64_t rows, const std::vector<double>& row_scale,
                            const FillColumn& fill, const JacobianCheckOptions& o) {
  JacobianCheckResult r;
  r.rows = rows;
  r.cols = static_cast<std::int64_t>(x.size());
  r.step = o.relative_step * o.scale;
  r.tolerance = o.tolerance;
  std::vector<double> xs = x, yp, ym, column(static_cast<std::size_t>(rows));
  for (std::int64_t j = 0; j < r.cols; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    xs[jj] = x[jj] + r.step;
    const double xp = xs[jj];
    evaluate(f, xs, yp, rows);
    xs[jj] = x[jj] - r.step;
    const double xm = xs[jj];
    evaluate(f, xs, ym, rows);
    xs[jj] = x[jj];
    r.evaluations += 2;
    const double dx = xp - xm;  // the step as stored: 2 h up to the representation of x_j +- h
    if (!(dx > 0.0))
      throw Error("check_jacobian: step h = " + format_value(r.step) + " vanishes beside x[" +
                  text_of(j) + "] = " + format_value(x[jj]) + ": raise scale or relative_step");
    fill(j, column);
    for (std::int64_t i = 0; i < rows; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      const double fd = (yp[ii] - ym[ii]) / dx;
      const double e = entry_error(fd, column[ii], row_scale[ii]);
      ++r.entries;
      if (!(e <= o.tolerance)) ++r.failures;
      if (!std::isnan(r.max_error) && (std::isnan(e) || e > r.max_error)) {
        r.max_error = e;
        r.row = i;
        r.col = j;
        r.analytic = column[ii];
        r.finite_difference = fd;
        r.row_scale = row_scale[ii];
      }
    }
  }
  return r;
}

}  // namespace

void JacobianCheckOptions::validate() const {
  const auto rule = [](const char* field, double v) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw Error(std::string("JacobianCheckOptions: ") + field + " = " + format_value(v) +
                  " must be positive and finite");
  };
  rule("scale", scale);
  rule("relative_step", relative_step);
  rule("tolerance", tolerance);
}

std::string JacobianCheckResult::text() const {
  std::ostringstream s;
  s.precision(3);
  s << "max error " << max_error << " (of the row's largest analytic entry)";
  if (row >= 0) {
    s.precision(10);
    s << " at row " << row << ", col " << col << ": analytic " << analytic << ", finite difference "
      << finite_difference << ", row scale " << row_scale;
  }
  s.precision(3);
  s << "; step " << step << "; " << failures << " of " << entries << " entries over " << tolerance
    << "; " << evaluations << " evaluations";
  return s.str();
}

JacobianCheckResult check_jacobian(const JacobianFunction& f, const std::vector<double>& x,
                                   std::int64_t rows, const JacobianEntry& analytic,
                                   const JacobianCheckOptions& options) {
  options.validate();
  require_shape(x, rows);
  const auto cols = static_cast<std::int64_t>(x.size());
  std::vector<double> row_scale(static_cast<std::size_t>(rows), 0.0);
  for (std::int64_t i = 0; i < rows; ++i)
    for (std::int64_t j = 0; j < cols; ++j)
      row_scale[static_cast<std::size_t>(i)] =
          std::max(row_scale[static_cast<std::size_t>(i)], std::abs(analytic(i, j)));
  const FillColumn fill = [&](std::int64_t j, std::vector<double>& column) {
    for (std::int64_t i = 0; i < rows; ++i) column[static_cast<std::size_t>(i)] = analytic(i, j);
  };
  return compare(f, x, rows, row_scale, fill, options);
}

JacobianCheckResult check_jacobian_dense(const JacobianFunction& f, const std::vector<double>& x,
                                         std::int64_t rows, const std::vector<double>& row_major,
                                         const JacobianCheckOptions& options) {
  require_shape(x, rows);
  const auto cols = static_cast<std::int64_t>(x.size());
  if (static_cast<std::int64_t>(row_major.size()) != rows * cols)
    throw Error("check_jacobian_dense: the matrix has " +
                text_of(static_cast<std::int64_t>(row_major.size())) + " entries, expected rows " +
                text_of(rows) + " x cols " + text_of(cols));
  return check_jacobian(
      f, x, rows,
      [&](std::int64_t i, std::int64_t j) {
        return row_major[static_cast<std::size_t>(i * cols + j)];
      },
      options);
}

JacobianCheckResult check_jacobian_csc(const JacobianFunction& f, const std::vector<double>& x,
                                       std::int64_t rows, const std::vector<std::int64_t>& col_ptr,
                                       const std::vector<std::int64_t>& row_ind,
                                       const std::vector<double>& values,
                                       const JacobianCheckOptions& options) {
  options.validate();
  require_shape(x, rows);
  const auto cols = static_cast<std::int64_t>(x.size());
  const auto nnz = static_cast<std::int64_t>(row_ind.size());
  if (static_cast<std::int64_t>(col_ptr.size()) != cols + 1)
    throw Error("check_jacobian_csc: col_ptr has " +
                text_of(static_cast<std::int64_t>(col_ptr.size())) +
                " entries, expected cols + 1 = " + text_of(cols + 1));
  if (static_cast<std::int64_t>(values.size()) != nnz || col_ptr.front() != 0 ||
      col_ptr.back() != nnz)
    throw Error("check_jacobian_csc: col_ptr runs from " + text_of(col_ptr.front()) + " to " +
                text_of(col_ptr.back()) + " but row_ind has " + text_of(nnz) + " and values " +
                text_of(static_cast<std::int64_t>(values.size())) +
                " entries (they must run from 0 to nnz)");
  std::vector<double> row_scale(static_cast<std::size_t>(rows), 0.0);
  for (std::int64_t j = 0; j < cols; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    if (col_ptr[jj + 1] < col_ptr[jj])
      throw Error("check_jacobian_csc: col_ptr decreases at column " + text_of(j));
    for (auto k = col_ptr[jj]; k < col_ptr[jj + 1]; ++k) {
      const std::int64_t i = row_ind[static_cast<std::size_t>(k)];
      if (i < 0 || i >= rows)
        throw Error("check_jacobian_csc: row_ind[" + text_of(k) + "] = " + text_of(i) +
                    " is outside [0, rows = " + text_of(rows) + ")");
    }
  }
  // Column j as a dense vector; entries stored twice are summed (the usual CSC rule).
  const FillColumn fill = [&](std::int64_t j, std::vector<double>& column) {
    std::fill(column.begin(), column.end(), 0.0);
    const auto jj = static_cast<std::size_t>(j);
    for (auto k = col_ptr[jj]; k < col_ptr[jj + 1]; ++k)
      column[static_cast<std::size_t>(row_ind[static_cast<std::size_t>(k)])] +=
          values[static_cast<std::size_t>(k)];
  };
  std::vector<double> column(static_cast<std::size_t>(rows));
  for (std::int64_t j = 0; j < cols; ++j) {
    fill(j, column);
    for (std::size_t i = 0; i < column.size(); ++i)
      row_scale[i] = std::max(row_scale[i], std::abs(column[i]));
  }
  return compare(f, x, rows, row_scale, fill, options);
}

}  // namespace vedem
