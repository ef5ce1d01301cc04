#include "vedem/specimen/laguerre_packing.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "specimen/laguerre_cells.hpp"
#include "specimen/packing_poll.hpp"
#include "specimen/polyhedron.hpp"
#include "specimen/random_uniform.hpp"
#include "specimen/sphere_packing.hpp"
#include "specimen/vec3_ops.hpp"
#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/specimen/size_guard.hpp"

namespace vedem {

namespace {

void require_int_at_least(const char* name, long long value, long long minimum) {
  if (value < minimum)
    throw Error(std::string(name) + " = " + std::to_string(value) +
                " must be >= " + std::to_string(minimum));
}

void require_open_range(const char* name, double value, double lo, double hi, bool hi_closed) {
  const bool ok = std::isfinite(value) && value > lo && (hi_closed ? value <= hi : value < hi);
  if (!ok)
    throw Error(std::string(name) + " = " + format_value(value) + " must be in (" +
                format_value(lo) + ", " + format_value(hi) + (hi_closed ? "]" : ")"));
}

// One view of a facet between cells a < b, from cell `a` (from_low) or from cell `b`.
struct FacetView {
  int a = 0, b = 0;
  bool from_low = true;
  double area = 0.0;
  Vec3 centroid{};
};

}  // namespace

void RandomPackingOptions::validate() const {
  require_positive_finite("diameter_m", diameter_m);
  require_positive_finite("height_m", height_m);
  require_int_at_least("particles", particles, 1);
  require_positive_finite("diameter_min_m", diameter_min_m);
  require_positive_finite("diameter_max_m", diameter_max_m);
  if (diameter_min_m > diameter_max_m)
    throw Error("diameter_min_m = " + format_value(diameter_min_m) +
                " must be <= diameter_max_m = " + format_value(diameter_max_m));
  require_positive_finite("density_kg_m3", density_kg_m3);
  require_open_range("max_overlap_fraction", max_overlap_fraction, 0.0, 0.5, false);
  require_open_range("packing_fraction", packing_fraction, 0.0, 0.64, true);
  require_open_range("placement_radius_factor", placement_radius_factor, 0.0, 1.0, true);
  require_int_at_least("expansion_stages", expansion_stages, 1);
  require_int_at_least("max_relaxation_iterations", max_relaxation_iterations, 1);
  require_int_at_least("max_placement_attempts", max_placement_attempts, 1);
  if (!(min_facet_area_fraction >= 0.0 && min_facet_area_fraction < 0.01))
    throw Error("min_facet_area_fraction = " + format_value(min_facet_area_fraction) +
                " must be in [0, 0.01)");
  if (clip != CylinderClip::polygon && clip != CylinderClip::voro_wall_cylinder)
    throw Error("clip = " + std::to_string(static_cast<int>(clip)) +
                " must be polygon or voro_wall_cylinder");
  require_int_at_least("polygon_sides", polygon_sides, 16);
  require_specimen_fits(static_cast<double>(particles), CubicArrayOptions::kMaxParticles,
                        "particles = " + std::to_string(particles));
}

std::string PackingReport::full_report() const {
  char buf[2048];
  std::snprintf(
      buf, sizeof buf,
      "Laguerre-Voronoi specimen\n"
      "  particles                     %d\n"
      "  bonds                         %d (%.4f per particle)\n"
      "  plate contacts                bottom %d, top %d\n"
      "  sphere porosity               %.4f (generation scale s = %.4f, cell/drawn diameter %.4f)\n"
      "  placement attempts            %d\n"
      "  relaxation                    %d FIRE steps, largest overlap %.3g of the radius\n"
      "  cell volume                   %.10g m^3 (cylinder %.10g m^3, relative %+.3g)\n"
      "  faces per cell                %.3f\n"
      "  facets                        %d dropped below the area threshold, %d one-sided, "
      "max area mismatch %.3g\n"
      "  wall time                     %.3f s (packing %.3f s, tessellation %.3f s)\n",
      particles, bonds, bonds_per_particle, cells_on_bottom, cells_on_top, sphere_porosity,
      generation_scale, cell_diameter_ratio, placement_attempts, relaxation_iterations,
      max_overlap_fraction_reached, total_cell_volume_m3, cylinder_volume_m3,
      cylinder_volume_m3 > 0.0 ? total_cell_volume_m3 / cylinder_volume_m3 - 1.0 : 0.0,
      mean_faces_per_cell, facets_dropped, one_sided_facets, max_facet_area_mismatch, wall_s,
      packing_s, tessellation_s);
  return buf;
}

Specimen make_laguerre_packing(const RandomPackingOptions& options, PackingReport* report,
                               const PackingMonitor& monitor) {
  using namespace specimen_detail;
  options.validate();
  PackingPoll poll(&monitor);
  const auto start = std::chrono::steady_clock::now();
  const int n = options.particles;
  const double radius = 0.5 * options.diameter_m, height = options.height_m;
  const double cylinder_volume = kPi * radius * radius * height;

  // 1. Drawn cell diameters, largest first, and the common scale to the generation spheres.
  poll("placement", 0, n);
  std::mt19937_64 engine(options.seed);
  std::vector<double> d(n);
  for (double& di : d)
    di = options.diameter_min_m +
         (options.diameter_max_m - options.diameter_min_m) * uniform01(engine);
  poll("placement", 0, n);
  std::sort(d.begin(), d.end(), [](double a, double b) { return a > b; });
  poll("placement", 0, n);
  double drawn_volume = 0.0;
  for (double di : d) drawn_volume += kPi * di * di * di / 6.0;
  const double gen_scale = std::cbrt(options.packing_fraction * cylinder_volume / drawn_volume);
  SpherePackingInput packing_input;
  packing_input.cylinder_radius = radius;
  packing_input.height = height;
  packing_input.radii.resize(n);
  double sphere_volume = 0.0;
  for (int k = 0; k < n; ++k) {
    packing_input.radii[k] = 0.5 * gen_scale * d[k];
    sphere_volume += 4.0 / 3.0 * kPi * std::pow(packing_input.radii[k], 3);
  }
  const double r_max = packing_input.radii.front();
  if (2.0 * r_max > height)
    throw Error("height_m = " + format_value(height) +
                " must be >= the largest generation sphere diameter " + format_value(2.0 * r_max) +
                " (diameter_max_m = " + format_value(options.diameter_max_m) +
                " scaled by s = " + format_value(gen_scale) + ")");
  if (2.0 * r_max > options.diameter_m)
    throw Error("diameter_m = " + format_value(options.diameter_m) +
                " must be >= the largest generation sphere diameter " + format_value(2.0 * r_max));
  poll("placement", 0, n);
  packing_input.placement_radius_factor = options.placement_radius_factor;
  packing_input.expansion_stages = options.expansion_stages;
  packing_input.max_overlap_fraction = options.max_overlap_fraction;
  packing_input.max_relaxation_iterations = options.max_relaxation_iterations;
  packing_input.max_placement_attempts = options.max_placement_attempts;

  // 2-3. Placement, expansion, relaxation.
  const SpherePackingResult packing = pack_spheres_in_cylinder(packing_input, engine, poll);
  const double packing_s = seconds_since(start);

  // 4. Tessellation, in units of the mean cell diameter.
  const double d_cell = std::cbrt(6.0 * cylinder_volume / (kPi * n));
  TessellationInput tess;
  tess.cylinder_radius = radius;
  tess.height = height;
  tess.generators = packing.centres;
  tess.radii = packing_input.radii;
  tess.length_unit = d_cell;
  tess.clip = options.clip == RandomPackingOptions::CylinderClip::polygon
                  ? ClipKind::polygon
                  : ClipKind::voro_wall_cylinder;
  tess.polygon_sides = options.polygon_sides;
  const std::vector<LaguerreCell> cells = laguerre_cells(tess, poll);

  // 5. Particles, bonds, plate contacts.
  Specimen spec;
  spec.kind = "random";
  spec.diameter_m = options.diameter_m;
  spec.height_m = height;
  spec.particles.resize(n);
  double total_volume = 0.0;
  std::size_t face_count = 0;
  for (int k = 0; k < n; ++k) {
    Particle& p = spec.particles[k];
    p.x_m = cells[k].centroid;
    p.radius_m = packing_input.radii[k];
    p.mass_kg = options.density_kg_m3 * cells[k].volume;
    p.inertia_kg_m2 = inertia_from_second_moment(cells[k].second_moment, options.density_kg_m3);
    p.phase = 0;
    total_volume += cells[k].volume;
    face_count += cells[k].faces.size();
  }

  const double area_threshold = options.min_facet_area_fraction * d_cell * d_cell;
  std::vector<FacetView> views;
  for (int k = 0; k < n; ++k) {
    poll("bonding", k, n);
    for (const CellFace& face : cells[k].faces) {
      if (face.neighbor < 0) continue;
      if (face.neighbor == k)
        throw Error("voro++ gave cell " + std::to_string(k) + " a face with itself");
      FacetView v;
      v.a = std::min(k, face.neighbor);
      v.b = std::max(k, face.neighbor);
      v.from_low = k == v.a;
      v.area = face.area;
      v.centroid = face.centroid;
      views.push_back(v);
    }
  }
  std::sort(views.begin(), views.end(), [](const FacetView& x, const FacetView& y) {
    return std::tie(x.a, x.b, x.from_low) < std::tie(y.a, y.b, y.from_low);
  });
  PackingReport rep;
  for (std::size_t first = 0; first < views.size();) {
    poll("bonding", static_cast<long long>(first), static_cast<long long>(views.size()));
    std::size_t last = first;
    while (last < views.size() && views[last].a == views[first].a &&
           views[last].b == views[first].b)
      ++last;
    // Sum the views from each side (a convex pair shares one facet; duplicates would be merged).
    double area[2] = {0.0, 0.0};
    Vec3 moment[2] = {{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}};
    for (std::size_t q = first; q < last; ++q) {
      const int side = views[q].from_low ? 0 : 1;
      area[side] += views[q].area;
      moment[side] = add(moment[side], scale(views[q].centroid, views[q].area));
    }
    const int a = views[first].a, b = views[first].b;
    first = last;
    const double larger = std::max(area[0], area[1]);
    if (larger < area_threshold) {
      ++rep.facets_dropped;
      continue;
    }
    if (area[0] <= 0.0 || area[1] <= 0.0) {
      ++rep.one_sided_facets;
      continue;
    }
    rep.max_facet_area_mismatch =
        std::max(rep.max_facet_area_mismatch, std::abs(area[0] - area[1]) / larger);
    Bond bond;
    bond.i = a;
    bond.j = b;
    bond.area_m2 = 0.5 * (area[0] + area[1]);
    bond.point_m =
        scale(add(scale(moment[0], 1.0 / area[0]), scale(moment[1], 1.0 / area[1])), 0.5);
    const Vec3 gap = sub(packing.centres[b], packing.centres[a]);
    bond.normal = scale(gap, 1.0 / norm(gap));
    bond.length_m = norm(sub(spec.particles[b].x_m, spec.particles[a].x_m));
    spec.bonds.push_back(bond);
  }

  for (int k = 0; k < n; ++k) {
    for (Plate plate : {Plate::bottom, Plate::top}) {
      const int code = plate == Plate::bottom ? kFaceBottom : kFaceTop;
      double area = 0.0;
      Vec3 moment{0.0, 0.0, 0.0};
      for (const CellFace& face : cells[k].faces)
        if (face.neighbor == code) {
          area += face.area;
          moment = add(moment, scale(face.centroid, face.area));
        }
      if (area < area_threshold || area <= 0.0) continue;
      PlateContact c;
      c.particle = k;
      c.plate = plate;
      c.point_m = scale(moment, 1.0 / area);
      c.point_m[2] = plate == Plate::bottom ? 0.0 : height;  // exactly on the plane
      c.area_m2 = area;
      const double z = spec.particles[k].x_m[2];
      c.length_m = plate == Plate::bottom ? z : height - z;
      spec.plate_contacts.push_back(c);
      if (plate == Plate::bottom)
        ++rep.cells_on_bottom;
      else
        ++rep.cells_on_top;
    }
  }

  rep.particles = n;
  rep.bonds = static_cast<int>(spec.bonds.size());
  rep.bonds_per_particle = static_cast<double>(rep.bonds) / n;
  rep.sphere_porosity = 1.0 - sphere_volume / cylinder_volume;
  rep.generation_scale = gen_scale;
  rep.cell_diameter_ratio = std::cbrt(cylinder_volume / drawn_volume);
  rep.placement_attempts =
      static_cast<int>(std::min<long long>(packing.placement_attempts, 2147483647LL));
  rep.max_overlap_fraction_reached = packing.max_overlap_fraction;
  rep.relaxation_iterations = packing.relaxation_iterations;
  rep.total_cell_volume_m3 = total_volume;
  rep.cylinder_volume_m3 = cylinder_volume;
  rep.mean_faces_per_cell = static_cast<double>(face_count) / n;
  rep.packing_s = packing_s;
  rep.wall_s = seconds_since(start);
  rep.tessellation_s = rep.wall_s - packing_s;
  if (report) *report = rep;
  return spec;
}

}  // namespace vedem
