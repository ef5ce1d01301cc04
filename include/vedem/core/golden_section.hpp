// vedem::golden_section_minimise: the one golden-section search of the library. Minimises a
// function of one variable f(x) on a bracket [lo, hi] that holds one minimum (f unimodal there).
// Each iteration keeps two interior points
//   x1 = hi - r (hi - lo),  x2 = lo + r (hi - lo),  r = (sqrt(5) - 1) / 2
// and drops the end beyond the worse one (hi = x2 when f(x1) < f(x2), else lo = x1), so the bracket
// shrinks by r per iteration and f is evaluated once per iteration (twice to start). It stops after
// max_iterations iterations, or earlier once the bracket width hi - lo is no longer above
// tolerance (when tolerance > 0). The answer is, by `choice`, the middle of the final bracket or
// the better of its two interior points; it is never outside [lo, hi]. Units: those of x and f.
// Callers that scan for the bracket first (master curve shifts, WLF C2, held-out shifts) compare
// the answer with their best scan point themselves.
#pragma once

#include <functional>

namespace vedem {

enum class GoldenSectionChoice {
  midpoint,      // x = (lo + hi) / 2 of the final bracket, f evaluated there once more
  best_interior  // x = x1 when f(x1) < f(x2), else x2 (no further evaluation)
};

struct GoldenSectionOptions {
  // Stop once hi - lo <= tolerance; 0 = no width test, all max_iterations iterations are done.
  double tolerance = 1e-9;
  int max_iterations = 60;
  GoldenSectionChoice choice = GoldenSectionChoice::midpoint;
  // Throws vedem::Error naming GoldenSectionOptions, the field, its value and the rule.
  void validate() const;
};

struct GoldenSectionResult {
  double x = 0.0;             // the answer (see choice)
  double f = 0.0;             // f(x)
  double lo = 0.0, hi = 0.0;  // the final bracket
  int iterations = 0;         // iterations done
  int evaluations = 0;        // calls of f
};

// Throws vedem::Error for invalid options or a bracket that is not finite with lo <= hi.
GoldenSectionResult golden_section_minimise(const std::function<double(double)>& f, double lo,
                                            double hi, const GoldenSectionOptions& options);

}  // namespace vedem
