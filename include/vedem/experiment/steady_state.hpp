// vedem steady-state snapshot: the full DEM state y = [q, v, z] of the harmonic steady state
// s(t) = s0 cos(w t) at the instant the plate is at its peak (t = 0), built from the
// frequency-domain solution Q (per unit s0):
//   q = Re(Q) s0,   v = Re(i w Q) s0,
//   every chain's internal displacements from its complex force f = k*(w) u (GKChain order):
//   u_i = f / (k_i + i w c_i),   u_vp = f / (i w c_m).
// With y, DemSystem gives contact forces, particle stresses and the plate reaction at that instant.
#pragma once

#include <complex>
#include <vector>

#include "vedem/system/dem_system.hpp"

namespace vedem {

struct SteadyStateSnapshot {
  std::vector<double> y;                 // state_size() entries
  std::complex<double> plate_stiffness;  // R*(w), reaction per unit s0
};

// Needs a prescribed plate; omega > 0 [rad/s], s0 the plate amplitude [rad or m].
SteadyStateSnapshot steady_state_snapshot(const DemSystem& system, double omega_rad_s, bool inertia,
                                          double s0);

}  // namespace vedem
