// CVODE failures become errors that name the flag, the time and the state kind with the largest
// weighted error; bad options name the option, its value and the rule.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "../system/small_specimen.hpp"
#include "vedem/core/error.hpp"
#include "vedem/integrate/cvode_integrator.hpp"

using namespace vedem;
using namespace vedem::testing;
using Catch::Matchers::Contains;

TEST_CASE("a CVODE failure names the flag, the time and the worst state kind") {
  const DemSystem sys(small_specimen(3, 3, 3, true), two_phase_materials(), SystemOptions{});
  CvodeOptions o;
  o.max_steps = 3;  // far too few steps to reach the output time
  CvodeIntegrator c(
      sys, [](double t) { return 1e-6 * std::sin(1e3 * t); }, o);
  std::vector<double> y(sys.state_size(), 0.0);
  c.reset(0.0, y);
  try {
    c.advance(1.0, y);
    FAIL("CVODE should have stopped");
  } catch (const Error& e) {
    const std::string m = e.what();
    CHECK_THAT(m, Contains("CV_TOO_MUCH_WORK"));
    CHECK_THAT(m, Contains("at t = "));
    CHECK_THAT(m, Contains("largest weighted error in"));
  }
}

TEST_CASE("an exception in the plate input stops the run with its message") {
  const DemSystem sys(small_specimen(3, 3, 3, true), two_phase_materials(), SystemOptions{});
  CvodeIntegrator c(
      sys,
      [](double t) -> double {
        if (t > 1e-6) throw Error("plate input undefined after 1 us");
        return 0.0;
      },
      CvodeOptions{});
  std::vector<double> y(sys.state_size(), 0.0);
  c.reset(0.0, y);
  CHECK_THROWS_WITH(c.advance(1e-3, y), Contains("plate input undefined after 1 us"));
}

TEST_CASE("a non-finite plate input is reported, not integrated") {
  const DemSystem sys(small_specimen(3, 3, 3, true), two_phase_materials(), SystemOptions{});
  CvodeIntegrator c(
      sys, [](double t) { return t > 0.0 ? std::numeric_limits<double>::quiet_NaN() : 0.0; },
      CvodeOptions{});
  std::vector<double> y(sys.state_size(), 0.0);
  c.reset(0.0, y);
  CHECK_THROWS_AS(c.advance(1e-3, y), Error);
}

TEST_CASE("CVODE options validate themselves and name the rule") {
  CvodeOptions o;
  o.rtol = 2.0;
  CHECK_THROWS_WITH(o.validate(), Contains("rtol = 2 must be below 1"));
  o = CvodeOptions{};
  o.max_order = 6;
  CHECK_THROWS_WITH(o.validate(), Contains("max_order = 6 must be in 1..5"));
  o = CvodeOptions{};
  o.rotation_scale_rad = -1.0;
  CHECK_THROWS_WITH(o.validate(), Contains("rotation_scale_rad"));
}
