#include "vedem/specimen/cubic_array.hpp"

#include <cmath>
#include <vector>

#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/specimen/size_guard.hpp"

namespace vedem {

namespace {
constexpr double kLatticeTolerance = 1e-10;
}  // namespace

void CubicArrayOptions::validate() const {
  require_positive_finite("diameter_m", diameter_m);
  require_positive_finite("height_m", height_m);
  require_positive_finite("radius_m", radius_m);
  require_positive_finite("density_kg_m3", density_kg_m3);
  if (height_m < 2.0 * radius_m * (1.0 - kLatticeTolerance))
    throw Error("height_m = " + format_value(height_m) + " must be >= 2 radius_m = " +
                format_value(2.0 * radius_m) + " (at least one layer of spheres)");
  if (diameter_m < 2.0 * radius_m * (1.0 - kLatticeTolerance))
    throw Error("diameter_m = " + format_value(diameter_m) + " must be >= 2 radius_m = " +
                format_value(2.0 * radius_m) + " (at least the sphere on the axis)");
  if (area != ContactArea::circle && area != ContactArea::square)
    throw Error("area = " + std::to_string(static_cast<int>(area)) + " must be circle or square");
  if (mass_basis != MassBasis::sphere && mass_basis != MassBasis::cell)
    throw Error("mass_basis = " + std::to_string(static_cast<int>(mass_basis)) +
                " must be sphere or cell");
  require_specimen_fits(estimated_cubic_particles(*this), kMaxParticles,
                        "diameter_m = " + format_value(diameter_m) + ", height_m = " +
                            format_value(height_m) + ", radius_m = " + format_value(radius_m));
}

Specimen make_cubic_array(const CubicArrayOptions& options) {
  options.validate();
  const double r = options.radius_m;
  const double spacing = 2.0 * r;
  const int nz =
      static_cast<int>(std::floor(options.height_m / spacing * (1.0 + kLatticeTolerance)));

  // Sites (i, j) of one layer with i^2 + j^2 <= rl^2, rl = (D/2 - r) / (2r).
  const double rl = (0.5 * options.diameter_m - r) / spacing;
  const double rl2 = rl * rl * (1.0 + kLatticeTolerance) + kLatticeTolerance;
  const int imax = static_cast<int>(std::floor(std::max(rl, 0.0) + kLatticeTolerance));
  std::vector<std::array<int, 2>> layer;
  for (int i = -imax; i <= imax; ++i)
    for (int j = -imax; j <= imax; ++j)
      if (static_cast<double>(i * i + j * j) <= rl2) layer.push_back({i, j});
  const int n_layer = static_cast<int>(layer.size());

  // Index of lattice site (i, j) within a layer, -1 outside.
  const int width = 2 * imax + 1;
  std::vector<int> site_index(static_cast<std::size_t>(width) * width, -1);
  for (int s = 0; s < n_layer; ++s)
    site_index[(layer[s][0] + imax) * width + (layer[s][1] + imax)] = s;
  auto index_of = [&](int i, int j) {
    if (i < -imax || i > imax || j < -imax || j > imax) return -1;
    return site_index[(i + imax) * width + (j + imax)];
  };

  const double area =
      options.area == CubicArrayOptions::ContactArea::circle ? kPi * r * r : spacing * spacing;
  double mass = 0.0, inertia = 0.0;
  if (options.mass_basis == CubicArrayOptions::MassBasis::sphere) {
    mass = options.density_kg_m3 * 4.0 / 3.0 * kPi * r * r * r;
    inertia = 0.4 * mass * r * r;
  } else {
    mass = options.density_kg_m3 * spacing * spacing * spacing;
    inertia = mass * spacing * spacing / 6.0;
  }

  Specimen spec;
  spec.kind = "cubic";
  spec.diameter_m = options.diameter_m;
  spec.height_m = spacing * nz;
  spec.particles.reserve(static_cast<std::size_t>(nz) * n_layer);
  for (int k = 0; k < nz; ++k) {
    for (int s = 0; s < n_layer; ++s) {
      Particle p;
      p.x_m = {spacing * layer[s][0], spacing * layer[s][1], r + spacing * k};
      p.radius_m = r;
      p.mass_kg = mass;
      p.inertia_kg_m2 = {inertia, inertia, inertia, 0.0, 0.0, 0.0};
      p.phase = 0;
      spec.particles.push_back(p);
    }
  }

  auto add_bond = [&](int a, int b) {
    Bond bond;
    bond.i = a;
    bond.j = b;
    const Vec3& xa = spec.particles[a].x_m;
    const Vec3& xb = spec.particles[b].x_m;
    for (int d = 0; d < 3; ++d) {
      bond.point_m[d] = 0.5 * (xa[d] + xb[d]);
      bond.normal[d] = (xb[d] - xa[d]) / spacing;
    }
    bond.area_m2 = area;
    bond.length_m = spacing;
    spec.bonds.push_back(bond);
  };
  // Bonds in ascending (i, j): for particle a, its +z neighbour has the largest index, then +x, +y;
  // emitting per a in the order +y, +x, +z keeps the list sorted by (i, j).
  for (int k = 0; k < nz; ++k) {
    for (int s = 0; s < n_layer; ++s) {
      const int a = k * n_layer + s;
      const int i = layer[s][0], j = layer[s][1];
      const int sy = index_of(i, j + 1);
      const int sx = index_of(i + 1, j);
      if (sy >= 0) add_bond(a, k * n_layer + sy);
      if (sx >= 0) add_bond(a, k * n_layer + sx);
      if (k + 1 < nz) add_bond(a, (k + 1) * n_layer + s);
    }
  }

  auto add_plate = [&](int a, Plate plate) {
    PlateContact c;
    c.particle = a;
    c.plate = plate;
    const Vec3& x = spec.particles[a].x_m;
    c.point_m = {x[0], x[1], plate == Plate::bottom ? 0.0 : spec.height_m};
    c.area_m2 = area;
    c.length_m = r;
    spec.plate_contacts.push_back(c);
  };
  for (int s = 0; s < n_layer; ++s) add_plate(s, Plate::bottom);
  for (int s = 0; s < n_layer; ++s) add_plate((nz - 1) * n_layer + s, Plate::top);
  return spec;
}

}  // namespace vedem
