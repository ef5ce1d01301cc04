// Verification: time-domain integration against the exact frequency-domain steady state.
//   expected: CVODE (BDF up to order 5 + KLU, rtol 1e-6) DSR points at 0.01, 1 and 100 Hz, from
//   rest with a 2-cycle smooth ramp and read on the last 2 of 3 steady cycles, agree with the
//   frequency-domain answer (inertia on) within 0.05 deg of phase and 0.1 % of |G*| (the issue's
//   bounds); the start-up transient is detected as gone (successive cycles agree).
//   The same with the condensed linear solver (condensed_solver.hpp) in place of KLU.
//   Measured (21,564 states): KLU <= 0.009 deg, <= 7.8e-5 relative, 300-380 steps, 2.3-4.9 s per
//   point; condensed <= 0.0094 deg, <= 7.4e-5, 296-380 steps, 1.2-1.5 s per point.
#include <catch2/catch.hpp>
#include <cmath>

#include "cases.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/integrate/cvode_integrator.hpp"

using namespace vedem;
using namespace vedem::verification;

TEST_CASE(
    "CVODE DSR points match the frequency-domain steady state, with KLU and with the condensed "
    "solver") {
  const DemSystem sys(small_cubic(), uniform(m0_30C()), SystemOptions{});
  DynamicTestOptions opt;
  opt.strain = 5e-5;
  for (LinearSolver ls : {LinearSolver::klu, LinearSolver::condensed}) {
    CvodeOptions base;
    base.rtol = 1e-6;
    base.linear_solver = ls;
    const CvodeOptions o = scales_for_plate_test(sys, opt.strain, base);
    for (double f : {0.01, 1.0, 100.0}) {
      const auto exact = frequency_point_exact(sys, f, true);
      const auto p = frequency_point_time(sys, f, opt, cvode_factory(o));
      INFO(f << " Hz: exact |G*| " << exact.modulus_Pa << " phase " << exact.phase_deg << "; cvode "
             << p.modulus_Pa << " " << p.phase_deg << "; " << p.summary.one_line()
             << "; cycle change " << p.cycle_amplitude_change << " / " << p.cycle_phase_change_deg
             << " deg");
      CHECK(std::abs(p.phase_deg - exact.phase_deg) <= 0.05);
      CHECK(std::abs(p.modulus_Pa / exact.modulus_Pa - 1.0) <= 1e-3);
      CHECK(p.steady);
      CHECK(p.cycles_used == 2);
      CHECK(p.summary.linear_solver == (ls == LinearSolver::klu ? "klu" : "condensed"));
      WARN(f << " Hz: dphase " << p.phase_deg - exact.phase_deg << " deg, d|G*| "
             << p.modulus_Pa / exact.modulus_Pa - 1.0 << "; " << p.summary.one_line());
    }
  }
}
