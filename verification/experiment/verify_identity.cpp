// Verification: the identity of docs/DESIGN.md section 1. With every contact carrying the same GK
// time function and rigidly bonded plates, the quasi-static assembly response is the contact law
// times a real geometric constant:
//   expected: phase_DEM(f) = phase_macro(f) within 1e-5 deg and |G*|_DEM / |G*|_macro constant
//   within 1e-7 relative over 1e-4 .. 1e4 Hz (frequency domain, inertia off);
//   with inertia, the departure |R*_inertia / R*_qs - 1| grows like (f / f1)^2.
#include <catch2/catch.hpp>
#include <cmath>

#include "cases.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/integrate/frequency_solver.hpp"

using namespace vedem;
using namespace vedem::verification;

TEST_CASE(
    "identity: DEM phase equals macro phase and the modulus ratio is constant (frequency domain)") {
  const GKModel law = m0_30C();
  for (auto mode : {PlateMode::torsion, PlateMode::axial}) {
    SystemOptions o;
    o.mode = mode;
    const DemSystem sys(small_cubic(), uniform(law), o);
    double ratio0 = 0.0, worst_ratio = 0.0, worst_phase = 0.0;
    for (double lf = -4; lf <= 4.0001; lf += 0.5) {
      const double f = std::pow(10.0, lf);
      const auto p = frequency_point_exact(sys, f, /*inertia=*/false);
      const double w = omega_from_hz(f);
      const double ratio = p.modulus_Pa / law.modulus_abs_Pa(w);
      if (ratio0 == 0.0) ratio0 = ratio;
      worst_ratio = std::max(worst_ratio, std::abs(ratio / ratio0 - 1.0));
      worst_phase = std::max(worst_phase, std::abs(p.phase_deg - law.phase_deg(w)));
    }
    INFO("mode " << (mode == PlateMode::torsion ? "torsion" : "axial") << ": geometric constant "
                 << ratio0 << ", worst ratio change " << worst_ratio << ", worst phase difference "
                 << worst_phase << " deg");
    CHECK(worst_phase <= 1e-5);
    CHECK(worst_ratio <= 1e-7);
    CHECK(ratio0 > 0.1);
    CHECK(ratio0 < 10.0);
  }
}

TEST_CASE("identity with inertia: the departure grows like (f/f1)^2") {
  const GKModel law = m0_30C();
  const Specimen spec = small_cubic();
  const DemSystem sys(spec, uniform(law), SystemOptions{});
  FrequencySolver qs(sys, false), dyn(sys, true);
  // Departure d(f) = |R_dyn / R_qs - 1|. At f << f1 the first inertial correction is
  // d = c (w / w1)^2 with w1^2 proportional to the stiffness |G*(w)|, which itself rises with
  // frequency for a viscoelastic law; so d(f) |G*(f)| must grow exactly like f^2.
  std::vector<double> lf, ld, lg;
  for (double f : {1.0, 10.0, 100.0, 1000.0}) {
    const double w = omega_from_hz(f);
    const auto a = qs.solve(w).plate_stiffness, b = dyn.solve(w).plate_stiffness;
    lf.push_back(std::log10(f));
    ld.push_back(std::log10(std::abs(b / a - 1.0)));
    lg.push_back(std::log10(std::abs(a)));
  }
  for (std::size_t k = 1; k < lf.size(); ++k) {
    const double slope = (ld[k] + lg[k] - ld[k - 1] - lg[k - 1]) / (lf[k] - lf[k - 1]);
    INFO("decade ending at 10^" << lf[k] << " Hz: slope of log(d |G*|) " << slope);
    // The next term of the expansion is (w/w1)^4: at f / f1 <= 1e-2 it changes the slope by < 1e-3.
    CHECK(slope == Approx(2.0).margin(2e-3));
  }
  // f1 itself: the first resonance, the first peak of |R_dyn / R_qs| in a scan over 10-300 kHz.
  double f1 = 0.0, prev = 0.0, prev2 = 0.0;
  const double dl = 0.01;  // f1 to 2.3 %, c to 5 %
  for (double l = 4.0; l <= 5.5; l += dl) {
    const double w = omega_from_hz(std::pow(10.0, l));
    const double m = std::abs(dyn.solve(w).plate_stiffness / qs.solve(w).plate_stiffness);
    if (prev > prev2 && prev > m && prev2 > 0.0) {
      f1 = std::pow(10.0, l - dl);
      break;
    }
    prev2 = prev;
    prev = m;
  }
  REQUIRE(f1 > 0.0);
  // The law d = c (f / f1)^2 with the coefficient of the first mode; c from the 1 kHz point is
  // of order one (pi^2 / 3 = 3.3 for a continuous shaft clamped at one end and driven at the other,
  // between 1 and 4 for a few-layer lattice whose higher modes also take part).
  const double c = std::pow(10.0, ld[3]) * (f1 / 1000.0) * (f1 / 1000.0);
  INFO("first resonance f1 = " << f1 << " Hz, coefficient c = " << c);
  CHECK(c > 1.0);
  CHECK(c < 4.0);
}
