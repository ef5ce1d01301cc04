// Verification: accuracy of the time-domain integrators against the frequency-domain answer as
// their resolution grows (DSR point, 10 Hz, small cubic specimen 2.4 x 1.2 mm, seed 002 M-0 law).
//   expected: explicit Verlet with the exact-exponential contact update converges with order
//   2 +/- 0.3 as dt shrinks (safety 0.8, 0.4, 0.2 of the critical step; masses scaled by 1e6 so
//   that the step, and so the error, is large enough to be measured above the reading floor);
//   CVODE's error is proportional to rtol within a factor 5 over rtol = 1e-4..1e-6 (masses scaled
//   by 1e4: the inertial modes stay 500x above the drive, the stiff regime of the real specimen).
//   Measured: explicit phase errors 5.2e-4, 1.7e-4, 4.6e-5 deg (orders 2.03, 2.08; |G*| 1.94);
//   CVODE |phase error| / rtol = 41, 71, 68 deg (spread 1.7) at rtol 1e-4, 1e-5, 1e-6.
// The reading floor (start-up transient left in the last cycles, the same for every integrator) is
// ~5e-6 deg and 8e-7 in |G*|; the errors used for orders are at least 8x above it.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "cases.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/integrate/cvode_integrator.hpp"
#include "vedem/integrate/explicit_integrator.hpp"

using namespace vedem;
using namespace vedem::verification;

namespace {
constexpr double kFreq_Hz = 10.0;

DemSystem scaled_system(double mass_scale) {
  SystemOptions so;
  so.mass_scale = mass_scale;
  return DemSystem(small_cubic(2.4e-3, 1.2e-3), uniform(m0_30C()), so);
}

struct Run {
  double dphase_deg, dmodulus, wall_s;
  long steps;
};

Run error_of(const DemSystem& sys, const IntegratorFactory& make) {
  DynamicTestOptions opt;
  opt.strain = 5e-5;
  const FrequencyPoint exact = frequency_point_exact(sys, kFreq_Hz, true);
  const FrequencyPoint p = frequency_point_time(sys, kFreq_Hz, opt, make);
  return {p.phase_deg - exact.phase_deg, p.modulus_Pa / exact.modulus_Pa - 1.0, p.wall_s,
          p.summary.steps};
}
}  // namespace

TEST_CASE("explicit Verlet converges with order 2 against the frequency-domain answer") {
  const DemSystem sys = scaled_system(1e6);
  std::vector<Run> runs;
  for (double safety : {0.8, 0.4, 0.2}) {
    ExplicitOptions eo;
    eo.safety = safety;
    runs.push_back(error_of(sys, [eo](const DemSystem& s, PlateInput in) {
      return std::make_unique<ExplicitIntegrator>(s, std::move(in), eo);
    }));
    WARN("explicit safety " << safety << ": dphase " << runs.back().dphase_deg << " deg, d|G*| "
                            << runs.back().dmodulus << ", " << runs.back().steps << " steps, "
                            << runs.back().wall_s << " s");
  }
  for (std::size_t i = 0; i + 1 < runs.size(); ++i) {
    // The step lands on every output time, so h = interval / ceil(interval / dt): the step ratio
    // is read from the step counts (h is proportional to 1 / steps), not assumed to be 2.
    const double order =
        std::log(std::abs(runs[i].dphase_deg / runs[i + 1].dphase_deg)) /
        std::log(static_cast<double>(runs[i + 1].steps) / static_cast<double>(runs[i].steps));
    INFO("phase order between runs " << i << " and " << i + 1 << ": " << order);
    CHECK(std::abs(order - 2.0) <= 0.3);
    CHECK(std::abs(runs[i + 1].dphase_deg) >= 8 * 5e-6);  // above the reading floor
  }
  const double modulus_order =
      std::log(std::abs(runs[0].dmodulus / runs[1].dmodulus)) /
      std::log(static_cast<double>(runs[1].steps) / static_cast<double>(runs[0].steps));
  INFO("|G*| order of the first pair: " << modulus_order);
  CHECK(std::abs(modulus_order - 2.0) <= 0.3);
}

TEST_CASE("CVODE error is proportional to rtol against the frequency-domain answer") {
  const DemSystem sys = scaled_system(1e4);
  std::vector<double> per_rtol;
  for (double rtol : {1e-4, 1e-5, 1e-6}) {
    CvodeOptions base;
    base.rtol = rtol;
    const CvodeOptions o = scales_for_plate_test(sys, 5e-5, base);
    const Run r = error_of(sys, [o](const DemSystem& s, PlateInput in) {
      return std::make_unique<CvodeIntegrator>(s, std::move(in), o);
    });
    WARN("cvode rtol " << rtol << ": dphase " << r.dphase_deg << " deg, d|G*| " << r.dmodulus
                       << ", " << r.steps << " steps, " << r.wall_s << " s");
    CHECK(std::abs(r.dphase_deg) >= 8 * 5e-6);  // above the reading floor
    per_rtol.push_back(std::abs(r.dphase_deg) / rtol);
  }
  const double spread = *std::max_element(per_rtol.begin(), per_rtol.end()) /
                        *std::min_element(per_rtol.begin(), per_rtol.end());
  INFO("|phase error| / rtol spread (max / min): " << spread);
  CHECK(spread <= 5.0);
}
