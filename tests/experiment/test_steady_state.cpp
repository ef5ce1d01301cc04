// The steady-state snapshot: the state built from the frequency-domain solution is the state of
// the time-domain ODE at the peak of the drive.
#include <catch2/catch.hpp>
#include <cmath>

#include "vedem/experiment/reference_cases.hpp"
#include "vedem/experiment/steady_state.hpp"

using namespace vedem;

TEST_CASE(
    "steady-state snapshot: reaction and internal rates agree with the frequency-domain solution") {
  const DemSystem sys(small_cubic(1.6e-3, 1.2e-3), uniform_bonds(m0_30C()), SystemOptions{});
  const double s0 = 1e-4;
  for (double f : {0.1, 10.0, 1e3}) {
    const double w = 2.0 * kPi * f;
    for (bool inertia : {false, true}) {
      const SteadyStateSnapshot s = steady_state_snapshot(sys, w, inertia, s0);
      REQUIRE(s.y.size() == static_cast<std::size_t>(sys.state_size()));
      // At the peak, the reaction is Re(R*) s0; both come from the same solve, so they agree to
      // the round-off of summing the contact forces (relative 1e-9 leaves a wide margin).
      const double reaction = sys.plate_reaction(s.y.data(), s0);
      INFO("f = " << f << " Hz, inertia " << inertia);
      CHECK(reaction == Approx(s.plate_stiffness.real() * s0).epsilon(1e-9));
      // Half a period later the drive is -s0 and every state has changed sign: the same snapshot
      // with -s0 must give the opposite reaction (linearity, and no offset in the state).
      const SteadyStateSnapshot m = steady_state_snapshot(sys, w, inertia, -s0);
      CHECK(sys.plate_reaction(m.y.data(), -s0) == Approx(-reaction).epsilon(1e-12));
      // Quasi-statically (inertia off) the particles are in equilibrium at every instant: the
      // accelerations of the ODE vanish (relative to the contact forces' scale).
      if (!inertia) {
        std::vector<double> ydot(s.y.size());
        sys.rhs(s.y.data(), s0, ydot.data());
        double amax = 0.0;
        for (std::int64_t k = 0; k < sys.dof(); ++k)
          amax = std::max(amax, std::abs(ydot[sys.dof() + k]));
        // Scale: one contact force over a particle mass, ~ k_m u / m.
        double vmax = 0.0;
        for (std::int64_t k = 0; k < sys.dof(); ++k) vmax = std::max(vmax, std::abs(s.y[k]));
        const double m = sys.mass_block(0)[0];
        const double scale = sys.laws()[0].normal.k_m() * vmax / m;
        CHECK(amax <= 1e-8 * scale);
      }
    }
  }
}
