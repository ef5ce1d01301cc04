// Cubic array specimen (seed 001): equal spheres of radius r on a simple cubic lattice of spacing
// 2r filling a cylinder of diameter D between the plates z = 0 and z = h.
//   sites (2r i, 2r j, r + 2r k), k = 0..nz-1, nz = floor(H / 2r), h = 2r nz (the plate
//   separation); a site is kept when its sphere lies inside the cylinder: sqrt(x^2 + y^2) + r <=
//   D/2; bonds join the 6 lattice neighbours: L = 2r, contact point at the midpoint, normal along
//   the lattice axis from i to j, area A = pi r^2 (circle) or (2r)^2 (square); the bottom layer
//   touches the bottom plate and the top layer the top plate: contact point on the plate plane
//   below/above the centre, length r, area A; mass m = rho (4/3) pi r^3 with I = (2/5) m r^2
//   (sphere basis) or m = rho (2r)^3 with I = m (2r)^2 / 6 (cell basis: the lattice cube each
//   sphere stands for).
// Units SI: m, kg/m^3, kg, kg m^2.
#pragma once

#include "vedem/specimen/specimen.hpp"

namespace vedem {

struct CubicArrayOptions {
  double diameter_m = 8e-3;  // D, cylinder diameter
  double height_m = 2e-3;    // H, available height; the specimen uses 2r floor(H / 2r) of it
  double radius_m = 2e-4;    // r, sphere radius
  enum class ContactArea { circle /* pi r^2 */, square /* (2r)^2 */ } area = ContactArea::circle;
  double density_kg_m3 = 2000.0;
  enum class MassBasis { sphere, cell } mass_basis = MassBasis::sphere;

  // At most this many particles (the limit of a random packing's `particles` too).
  static constexpr double kMaxParticles = 1e7;

  // Throws vedem::Error unless D, H, r and the density are positive and finite, H >= 2r
  // (at least one layer), D >= 2r (at least the site on the axis), and the particle count these
  // give (specimen/size_guard.hpp) is within kMaxParticles and the machine's memory.
  void validate() const;
};

// Builds the cubic array. Particle order: layer k (bottom first), then x index i, then y index j,
// all ascending, so every bond has i < j with the normal along +x, +y or +z. Bonds are listed by
// (i, j); plate contacts bottom layer first, then the top layer (with one layer, every particle
// has both). kind = "cubic", height_m = 2r nz. Lattice membership uses a relative tolerance of
// 1e-10 on (D/2 - r)^2 and on H/(2r), so sites exactly on the limits survive round-off.
Specimen make_cubic_array(const CubicArrayOptions& options);

}  // namespace vedem
