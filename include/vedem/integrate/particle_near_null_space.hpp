// vedem::ParticleNearNullSpace: what algebraic multigrid (amg_solver.hpp) needs to know of a
// particle system's degrees of freedom q (DemSystem layout: 6 per free particle, then a loaded
// plate's coordinate), for matrices of the form M/gamma + gamma K or K + w^2 M on q:
//  - scale D (x = D x~): 1 for translations [m], 1 / rho for rotations [rad] with rho =
//    sqrt(trace(I) / 3m) the particle's radius of gyration [m], so that rho theta and u weigh
//    alike; a torsion plate's angle 1 / R (R the specimen radius), an axial plate's 1;
//  - the six rigid-body modes (in the unscaled q): translation e_k (u = e_k, theta = 0) and
//    rotation about e_k through the origin (theta = e_k, u = e_k x X, X the particle's point);
//    the plate's coordinate follows the mode it belongs to (rotation about z in torsion,
//    translation along z in axial tests), on the axis through the origin.
#pragma once

#include <vector>

#include "vedem/system/dem_system.hpp"

namespace vedem {

struct ParticleNearNullSpace {
  std::vector<double> scale;  // D, dof() entries
  std::vector<double> modes;  // 6 vectors of dof() entries, one after the other
  static constexpr int kModes = 6;
};

ParticleNearNullSpace particle_near_null_space(const DemSystem& system);

}  // namespace vedem
