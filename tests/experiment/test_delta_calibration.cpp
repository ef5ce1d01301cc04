// delta calibration: with the calibrated delta the DEM modulus equals the macroscopic one.
#include <catch2/catch.hpp>
#include <cmath>

#include "../../verification/experiment/cases.hpp"
#include "vedem/experiment/delta_calibration.hpp"
#include "vedem/experiment/plate_tests.hpp"

using namespace vedem;
using Catch::Matchers::Contains;

TEST_CASE("calibrated delta makes the DEM modulus equal the macroscopic one, for every alpha") {
  const GKModel law = verification::m0_30C();
  const Specimen s = verification::small_cubic(2.4e-3, 1.2e-3);
  double previous = 0.0;
  for (double alpha : {0.2, 0.5, 1.0}) {
    const DeltaCalibration d = calibrate_delta(s, law, alpha, SystemOptions{}, {1.0, 0.01, 100.0});
    INFO("alpha " << alpha << ": delta " << d.delta << ", spread " << d.spread);
    // Uniform law, rigid plates: the identity holds, so delta is one number (round-off of the
    // complex LU, ~1e-12) and the phase is the macroscopic one.
    CHECK(d.spread <= 1e-9);
    CHECK(d.max_phase_difference_deg <= 1e-6);
    // A stiffer tangential law makes the specimen stiffer: less delta is needed.
    if (previous > 0.0) CHECK(d.delta < previous);
    previous = d.delta;
    // Independent check: the system built with the calibrated delta gives the macroscopic |G*|.
    const DemSystem sys(s, verification::uniform(law, d.delta, alpha), SystemOptions{});
    for (double f : {0.1, 10.0}) {
      const FrequencyPoint p = frequency_point_exact(sys, f, false);
      CHECK(p.modulus_Pa == Approx(law.modulus_abs_Pa(omega_from_hz(f))).epsilon(1e-9));
    }
  }
}

TEST_CASE("elastic walls make delta depend on frequency, and bad input is refused") {
  const GKModel law = verification::m0_30C();
  const Specimen s = verification::small_cubic(2.4e-3, 1.2e-3);
  SystemOptions o;
  o.plates = PlateBonding::elastic;
  o.wall = {3.0 * law.glassy_modulus_Pa(), 1.0, 1.0};
  const DeltaCalibration d = calibrate_delta(s, law, 1.0, o, {0.01, 1.0, 100.0});
  CHECK(d.spread > 1e-4);  // the identity is broken by the elastic layer
  CHECK_THROWS_WITH(calibrate_delta(s, law, 0.0, SystemOptions{}, {1.0}), Contains("alpha"));
  CHECK_THROWS_WITH(calibrate_delta(s, law, 1.0, SystemOptions{}, {}),
                    Contains("freq_Hz is empty"));
  SystemOptions loaded;
  loaded.drive = PlateDrive::loaded;
  CHECK_THROWS_WITH(calibrate_delta(s, law, 1.0, loaded, {1.0}), Contains("prescribed plate"));
}
