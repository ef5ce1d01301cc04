// Private: random sphere packing in a cylinder (placement at reduced radius, staged radius
// expansion, frictionless FIRE relaxation with hard plates and wall). See laguerre_packing.hpp for
// the method; this header only carries data in and out. Lengths in any consistent unit.
#pragma once

#include <random>
#include <vector>

#include "packing_poll.hpp"  // (relative: the tests include this header by path)
#include "vedem/specimen/specimen.hpp"

namespace vedem::specimen_detail {

struct SpherePackingInput {
  double cylinder_radius = 0.0;  // R: centres kept at sqrt(x^2 + y^2) <= R - r
  double height = 0.0;           // H: centres kept at r <= z <= H - r
  std::vector<double> radii;     // final radii, in placement order (largest first)
  double placement_radius_factor = 0.5;
  int expansion_stages = 4;
  double max_overlap_fraction = 0.005;
  int max_relaxation_iterations = 200000;
  int max_placement_attempts = 1000000;
};

struct SpherePackingResult {
  std::vector<Vec3> centres;
  long long placement_attempts = 0;
  int relaxation_iterations = 0;
  double max_overlap_fraction = 0.0;  // max (r_i + r_j - d_ij) / min(r_i, r_j) at the end
};

// Throws vedem::Error when a sphere cannot be placed or the relaxation does not converge.
// `poll` is called during placement and relaxation (it throws PackingStopped on a stop).
SpherePackingResult pack_spheres_in_cylinder(const SpherePackingInput& input,
                                             std::mt19937_64& engine, PackingPoll& poll);

}  // namespace vedem::specimen_detail
