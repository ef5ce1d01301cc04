// CVODE with the amg particle solve (linear_solver = "amg") against CVODE with the direct one and
// the exact frequency-domain answer: a DSR point on a small irregular two-phase block.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>

#include "../system/small_specimen.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/integrate/cvode_integrator.hpp"

using namespace vedem;
using namespace vedem::testing;

namespace {

IntegratorFactory cvode_with(ParticleSolver ps, double rtol, double strain) {
  return [ps, rtol, strain](const DemSystem& s, PlateInput in) {
    CvodeOptions o;
    o.rtol = rtol;
    o.linear_solver = LinearSolver::condensed;
    o.condensed.particle_solver = ps;
    // Compared step by step: the direct solve keeps no factors for reuse, so that it follows
    // CVODE's gamma rule exactly as the amg one does (a stored factor changes the Newton
    // iterations, hence the steps: 435 against 358 at 100 Hz on this block).
    o.condensed.factor_cache_bytes = 0.0;
    return std::make_unique<CvodeIntegrator>(s, std::move(in), scales_for_plate_test(s, strain, o));
  };
}

}  // namespace

TEST_CASE("CVODE with the amg particle solve matches the direct one", "[amg]") {
  const DemSystem sys(small_specimen(6, 6, 8, true), two_phase_materials(), SystemOptions{});
  DynamicTestOptions dyn;
  dyn.strain = 5e-5;
  for (double f : {0.01, 1.0, 100.0}) {
    const FrequencyPoint exact = frequency_point_exact(sys, f, true);
    const FrequencyPoint d =
        frequency_point_time(sys, f, dyn, cvode_with(ParticleSolver::direct, 1e-6, dyn.strain));
    const FrequencyPoint a =
        frequency_point_time(sys, f, dyn, cvode_with(ParticleSolver::amg, 1e-6, dyn.strain));
    INFO("f = " << f << " Hz: phase error direct " << d.phase_deg - exact.phase_deg << ", amg "
                << a.phase_deg - exact.phase_deg << " deg; steps " << d.summary.steps << " / "
                << a.summary.steps << ", CG iterations " << a.summary.linear_iterations);
    // Both runs' Newton iterations are corrected to CVODE's own tolerance, so the inexact linear
    // solves change the run far less than its integration error (0.003 deg at 0.01 Hz here): the
    // same steps to a few percent, and phase and modulus equal to 1e-3 of the 0.05 deg / 1e-3
    // accuracy target.
    CHECK(a.summary.linear_solver == "amg");
    CHECK(std::abs(a.summary.steps - d.summary.steps) <= 0.05 * d.summary.steps);
    CHECK(std::abs(a.phase_deg - d.phase_deg) <= 5e-5);
    CHECK(std::abs(a.modulus_Pa / d.modulus_Pa - 1.0) <= 1e-6);
    // CG iterations per Newton iteration (measured 5-14 over these frequencies).
    CHECK(a.summary.linear_iterations > 0);
    CHECK(a.summary.linear_iterations <= 30 * a.summary.newton_iters);
  }
}
