// Verification: time-domain integration against the exact frequency-domain steady state.
//   expected: CVODE (BDF up to order 5 + KLU, rtol 1e-6) DSR points at 0.01, 1 and 100 Hz, from
//   rest with a 2-cycle smooth ramp and read on the last 2 of 3 steady cycles, agree with the
//   frequency-domain answer (inertia on) within 0.05 deg of phase and 0.1 % of |G*| (the issue's
//   bounds); the start-up transient is detected as gone (successive cycles agree).
//   Measured: <= 0.025 deg and <= 4e-5 relative, ~330 steps per point.
#include <catch2/catch.hpp>

#include <cmath>

#include "cases.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/integrate/cvode_integrator.hpp"

using namespace vedem;
using namespace vedem::verification;

namespace {
IntegratorFactory cvode_factory(const CvodeOptions& o) {
  return [o](const DemSystem& s, PlateInput in) { return std::make_unique<CvodeIntegrator>(s, std::move(in), o); };
}
}  // namespace

TEST_CASE("CVODE DSR points match the frequency-domain steady state") {
  const DemSystem sys(small_cubic(), uniform(m0_30C()), SystemOptions{});
  DynamicTestOptions opt;
  opt.strain = 5e-5;
  CvodeOptions base;
  base.rtol = 1e-6;
  const CvodeOptions o = scales_for_plate_test(sys, opt.strain, base);
  for (double f : {0.01, 1.0, 100.0}) {
    const auto exact = frequency_point_exact(sys, f, true);
    const auto p = frequency_point_time(sys, f, opt, cvode_factory(o));
    INFO(f << " Hz: exact |G*| " << exact.modulus_Pa << " phase " << exact.phase_deg << "; cvode " << p.modulus_Pa
           << " " << p.phase_deg << "; " << p.summary.one_line() << "; cycle change " << p.cycle_amplitude_change
           << " / " << p.cycle_phase_change_deg << " deg");
    CHECK(std::abs(p.phase_deg - exact.phase_deg) <= 0.05);
    CHECK(std::abs(p.modulus_Pa / exact.modulus_Pa - 1.0) <= 1e-3);
    CHECK(p.steady);
    CHECK(p.cycles_used == 2);
    WARN(f << " Hz: dphase " << p.phase_deg - exact.phase_deg << " deg, d|G*| " << p.modulus_Pa / exact.modulus_Pa - 1.0
           << "; " << p.summary.one_line());
  }
}
