// Shift functions for time-temperature superposition and their inverses.
#include <catch2/catch.hpp>
#include <cmath>

#include "vedem/core/error.hpp"
#include "vedem/rheology/shift.hpp"

using namespace vedem;

TEST_CASE("WLF, Arrhenius and table shifts: values and exact inverses") {
  const auto w = ShiftFunction::wlf(30.0, 15.0, 130.0);
  CHECK(w.log10_aT(30.0) == 0.0);
  CHECK(w.log10_aT(50.0) == Approx(-15.0 * 20.0 / 150.0));
  CHECK(w.log10_aT(10.0) > 0.0);
  const auto a = ShiftFunction::arrhenius(30.0, 2e5);
  CHECK(a.log10_aT(50.0) ==
        Approx(2e5 / (kGasConstant_J_molK * std::log(10.0)) * (1.0 / 323.15 - 1.0 / 303.15)));
  const auto t = ShiftFunction::table({10, 30, 50, 70}, {3.0, 0.0, -2.0, -3.5});
  CHECK(t.Tref_C() == Approx(30.0));
  CHECK(t.log10_aT(40.0) == Approx(-1.0));
  CHECK(t.log10_aT(80.0) == Approx(-4.25));  // linear beyond the last point
  CHECK(t.log10_aT(0.0) == Approx(4.5));
  for (const auto* s : {&w, &a, &t}) {
    for (double T = -10; T <= 90; T += 7.5) {
      CHECK(s->temperature_C(s->log10_aT(T)) == Approx(T).margin(1e-9));
    }
  }
}

TEST_CASE("shift functions reject values outside their domain") {
  CHECK_THROWS_AS(ShiftFunction::wlf(30.0, -1.0, 100.0), Error);
  CHECK_THROWS_WITH(ShiftFunction::wlf(30.0, 15.0, 100.0).log10_aT(-80.0),
                    Catch::Contains("must be above Tref - C2 = -70 C"));
  CHECK_THROWS_AS(ShiftFunction::table({10, 10}, {1, 0}), Error);
  CHECK_THROWS_WITH(ShiftFunction::table({10, 20}, {0, 1}),
                    Catch::Contains("aT falls as temperature rises"));
  CHECK_THROWS_AS(ShiftFunction::none(30.0).log10_aT(40.0), Error);
  CHECK(ShiftFunction::none(30.0).log10_aT(30.0) == 0.0);
}
