#include "vedem/integrate/particle_near_null_space.hpp"

#include <cmath>
#include <cstddef>

namespace vedem {

ParticleNearNullSpace particle_near_null_space(const DemSystem& sys) {
  const std::size_t n = static_cast<std::size_t>(sys.dof());
  ParticleNearNullSpace s;
  s.scale.assign(n, 1.0);
  s.modes.assign(ParticleNearNullSpace::kModes * n, 0.0);
  auto mode = [&](int k, std::int64_t i) -> double& {
    return s.modes[static_cast<std::size_t>(k) * n + static_cast<std::size_t>(i)];
  };
  const bool torsion = sys.options().mode == PlateMode::torsion;
  const int nodes = sys.free_particles() + (sys.plate_node() >= 0 ? 1 : 0);
  for (int node = 0; node < nodes; ++node) {
    const std::int64_t o = sys.node_offset(node);
    if (node == sys.plate_node()) {
      s.scale[static_cast<std::size_t>(o)] = torsion ? 1.0 / sys.radius_m() : 1.0;
      if (torsion)
        mode(5, o) = 1.0;  // rotation about z
      else
        mode(2, o) = 1.0;  // translation along z
      continue;
    }
    const std::vector<double> M = sys.mass_block(node);  // 6 x 6 row-major
    const double rho = std::sqrt((M[21] + M[28] + M[35]) / (3.0 * M[0]));
    const Vec3 x = sys.node_point(node);
    for (int k = 0; k < 3; ++k) {
      s.scale[static_cast<std::size_t>(o + 3 + k)] = 1.0 / rho;
      mode(k, o + k) = 1.0;          // translation e_k
      mode(3 + k, o + 3 + k) = 1.0;  // rotation about e_k
    }
    // u = w x X for w = e_x, e_y, e_z.
    mode(3, o + 1) = -x[2];
    mode(3, o + 2) = x[1];
    mode(4, o + 0) = x[2];
    mode(4, o + 2) = -x[0];
    mode(5, o + 0) = -x[1];
    mode(5, o + 1) = x[0];
  }
  return s;
}

}  // namespace vedem
