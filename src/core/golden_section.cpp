// The golden-section search (golden_section.hpp).
#include "vedem/core/golden_section.hpp"

#include <cmath>
#include <string>

#include "vedem/core/error.hpp"

namespace vedem {

void GoldenSectionOptions::validate() const {
  if (!(std::isfinite(tolerance) && tolerance >= 0.0))
    throw Error("GoldenSectionOptions: tolerance = " + format_value(tolerance) +
                " must be finite and >= 0 (0: no width test)");
  if (max_iterations < 1)
    throw Error("GoldenSectionOptions: max_iterations = " + std::to_string(max_iterations) +
                " must be at least 1");
  if (choice != GoldenSectionChoice::midpoint && choice != GoldenSectionChoice::best_interior)
    throw Error("GoldenSectionOptions: choice = " + std::to_string(static_cast<int>(choice)) +
                " must be midpoint or best_interior");
}

GoldenSectionResult golden_section_minimise(const std::function<double(double)>& f, double lo,
                                            double hi, const GoldenSectionOptions& options) {
  options.validate();
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo <= hi))
    throw Error("golden_section_minimise: bracket [" + format_value(lo) + ", " + format_value(hi) +
                "] must be finite with lo <= hi");
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  GoldenSectionResult res;
  double a = lo, b = hi;
  double x1 = b - r * (b - a), x2 = a + r * (b - a);
  double f1 = f(x1), f2 = f(x2);
  res.evaluations = 2;
  for (; res.iterations < options.max_iterations; ++res.iterations) {
    if (options.tolerance > 0.0 && !(b - a > options.tolerance)) break;
    if (f1 < f2) {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - r * (b - a);
      f1 = f(x1);
    } else {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + r * (b - a);
      f2 = f(x2);
    }
    ++res.evaluations;
  }
  res.lo = a;
  res.hi = b;
  if (options.choice == GoldenSectionChoice::midpoint) {
    res.x = 0.5 * (a + b);
    res.f = f(res.x);
    ++res.evaluations;
  } else {
    res.x = f1 < f2 ? x1 : x2;
    res.f = f1 < f2 ? f1 : f2;
  }
  return res;
}

}  // namespace vedem
