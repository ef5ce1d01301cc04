// The frequency domain with the multigrid preconditioner (FrequencyPreconditioner::amg) against
// the one preconditioned by CHOLMOD's factor of P: the same answer to the solver's tolerance, and
// GMRES iteration counts that do not grow with frequency.
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>

#include "../system/small_specimen.hpp"
#include "vedem/integrate/frequency_solver.hpp"

using namespace vedem;
using namespace vedem::testing;

TEST_CASE("frequency domain with amg equals the direct preconditioner, 1e-4 .. 1e4 Hz") {
  // One law on every bond (the mastic's GK9), as on the bench specimens. (With the two-phase
  // materials the aggregate's bonds are 1e5 times stiffer than the mastic's at 1e-4 Hz, and CG
  // with this multigrid needs 1313 iterations on P there against 25 at 1 Hz: high-contrast
  // phases are beyond it; said in the README.)
  const BondMaterials mastic(two_phase_materials().get(0, 0));
  const DemSystem sys(small_specimen(7, 7, 9, true), mastic, SystemOptions{});
  FrequencySolverOptions amg_opt;
  amg_opt.preconditioner = FrequencyPreconditioner::amg;
  amg_opt.lu_fallback = false;  // a GMRES that does not converge must fail the test
  FrequencySolverOptions direct_opt;
  direct_opt.lu_fallback = false;
  FrequencySolver amg(sys, true, amg_opt), direct(sys, true, direct_opt);
  int lo = 1 << 30, hi = 0;
  for (double f : {1e-4, 1e-2, 1.0, 1e2, 1e4}) {
    const double w = 2.0 * M_PI * f;
    const FrequencyResult a = amg.solve(w), d = direct.solve(w);
    INFO("f = " << f << " Hz: GMRES iterations amg " << a.iterations << ", direct " << d.iterations
                << "; residual " << a.relative_residual);
    // Both stop at the scaled residual 1e-12; the plate stiffness is a weighted sum of the
    // solution, whose relative error is at most cond(D A D) 1e-12 (below 1e4 on this block).
    CHECK(a.relative_residual <= 1e-12);
    CHECK(std::abs(a.plate_stiffness / d.plate_stiffness - 1.0) <= 1e-8);
    lo = std::min(lo, a.iterations);
    hi = std::max(hi, a.iterations);
  }
  INFO("GMRES iterations with amg from " << lo << " to " << hi);
  // Without inertia and with one law P^-1 A would be a scalar; with two phases and inertia the
  // spectrum of the preconditioned operator moves with frequency only through the phases' angles
  // and w^2 M: the count may move, not grow without bound.
  CHECK(hi <= 2 * lo);
  CHECK(hi <= 120);
}
