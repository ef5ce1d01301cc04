// The golden-section search (core/golden_section.hpp): it finds a known minimum to the stated
// tolerance, stays inside the bracket, follows its stopping rule, and its options name the rule
// they break.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "vedem/core/error.hpp"
#include "vedem/core/golden_section.hpp"

using namespace vedem;

namespace {

const double kR = 0.5 * (std::sqrt(5.0) - 1.0);  // the bracket shrinks by this per iteration

}  // namespace

TEST_CASE("golden section finds the minimum of a parabola to the tolerance", "[golden]") {
  const double xmin = 0.3141;
  int calls = 0;
  auto f = [&](double x) {
    ++calls;
    // No additive constant: near the minimum f ~ (x - xmin)^2 keeps its digits, so the
    // comparisons resolve the bracket far below sqrt(machine epsilon), the limit for 2 + (x -
    // xmin)^2.
    return (x - xmin) * (x - xmin);
  };
  for (double tol : {1e-3, 1e-6, 1e-9}) {
    calls = 0;
    GoldenSectionOptions o;
    o.tolerance = tol;
    o.max_iterations = 200;
    const GoldenSectionResult r = golden_section_minimise(f, -1.0, 2.0, o);
    // A unimodal function keeps its minimum inside every bracket, so the final bracket holds xmin
    // and is no wider than the tolerance: the midpoint is within tol / 2 of it.
    CHECK(r.hi - r.lo <= tol);
    CHECK(r.lo <= xmin);
    CHECK(r.hi >= xmin);
    CHECK(std::abs(r.x - xmin) <= 0.5 * tol);
    CHECK(r.f == (r.x - xmin) * (r.x - xmin));
    // The stopping rule: the first iteration count n with 3 r^n <= tol (up to roundoff in the
    // bracket ends, far below the factor r between successive widths).
    const int n = static_cast<int>(std::ceil(std::log(tol / 3.0) / std::log(kR)));
    CHECK(r.iterations == n);
    CHECK(r.evaluations == n + 3);  // two to start, one per iteration, one at the midpoint
    CHECK(calls == r.evaluations);
  }
}

TEST_CASE("golden section with tolerance 0 does every iteration", "[golden]") {
  auto f = [](double x) { return std::cosh(x - 0.7); };
  GoldenSectionOptions o;
  o.tolerance = 0.0;
  o.max_iterations = 25;
  const GoldenSectionResult r = golden_section_minimise(f, 0.0, 1.0, o);
  CHECK(r.iterations == 25);
  // Width after 25 iterations: r^25 of the first, to the roundoff of the bracket ends (1e-15).
  CHECK(std::abs((r.hi - r.lo) - std::pow(kR, 25)) < 1e-14);
  CHECK(std::abs(r.x - 0.7) <= r.hi - r.lo);
}

TEST_CASE("golden section best_interior returns an evaluated interior point", "[golden]") {
  int calls = 0;
  auto f = [&](double x) {
    ++calls;
    return std::abs(x - 1.25);
  };
  GoldenSectionOptions o;
  o.tolerance = 1e-7;
  o.max_iterations = 40;
  o.choice = GoldenSectionChoice::best_interior;
  const GoldenSectionResult r = golden_section_minimise(f, 1.0, 2.0, o);
  CHECK(r.evaluations == r.iterations + 2);  // no evaluation after the last iteration
  CHECK(calls == r.evaluations);
  CHECK(r.f == std::abs(r.x - 1.25));
  CHECK(r.x >= r.lo);
  CHECK(r.x <= r.hi);
  CHECK(std::abs(r.x - 1.25) <= 1e-7);
}

TEST_CASE("golden section respects the bracket", "[golden]") {
  GoldenSectionOptions o;
  o.tolerance = 1e-10;
  o.max_iterations = 100;
  SECTION("a function falling beyond hi: the answer approaches hi from inside") {
    int outside = 0;
    auto f = [&](double x) {
      if (x < 2.0 || x > 5.0) ++outside;
      return -x;
    };
    const GoldenSectionResult r = golden_section_minimise(f, 2.0, 5.0, o);
    CHECK(outside == 0);
    CHECK(r.x <= 5.0);
    CHECK(5.0 - r.x <= 1e-10);
  }
  SECTION("a function rising from lo: the answer approaches lo from inside") {
    int outside = 0;
    auto f = [&](double x) {
      if (x < 2.0 || x > 5.0) ++outside;
      return std::exp(x);
    };
    const GoldenSectionResult r = golden_section_minimise(f, 2.0, 5.0, o);
    CHECK(outside == 0);
    CHECK(r.x >= 2.0);
    CHECK(r.x - 2.0 <= 1e-10);
  }
  SECTION("a bracket of zero width gives its one point") {
    const GoldenSectionResult r =
        golden_section_minimise([](double x) { return x * x; }, 1.5, 1.5, o);
    CHECK(r.x == 1.5);
    CHECK(r.iterations == 0);
  }
}

TEST_CASE("golden section options and bracket are validated", "[golden]") {
  auto f = [](double x) { return x * x; };
  GoldenSectionOptions o;
  CHECK_NOTHROW(o.validate());
  o.tolerance = -1e-3;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("GoldenSectionOptions: tolerance = -0.001") &&
                                      Catch::Contains(">= 0"));
  o.tolerance = std::nan("");
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("tolerance") && Catch::Contains("finite"));
  o = GoldenSectionOptions{};
  o.max_iterations = 0;
  CHECK_THROWS_WITH(
      golden_section_minimise(f, 0.0, 1.0, o),
      Catch::Contains("GoldenSectionOptions: max_iterations = 0") && Catch::Contains("at least 1"));
  o = GoldenSectionOptions{};
  CHECK_THROWS_WITH(golden_section_minimise(f, 1.0, 0.0, o),
                    Catch::Contains("bracket [1, 0]") && Catch::Contains("lo <= hi"));
  CHECK_THROWS_WITH(golden_section_minimise(f, 0.0, std::numeric_limits<double>::infinity(), o),
                    Catch::Contains("must be finite"));
}
