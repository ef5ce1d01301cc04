// Tests of make_laguerre_packing on a small specimen (300 particles, cells of the seed 002 size in
// a 2.65 x 1.5 mm cylinder) and one run of the full seed 002 specimen.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <utility>

#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/specimen/laguerre_packing.hpp"

using namespace vedem;

namespace {

RandomPackingOptions small_options() {
  RandomPackingOptions o;
  o.diameter_m = 2.65e-3;
  o.height_m = 1.5e-3;
  o.particles = 300;
  return o;
}

// Sylvester's criterion on {Ixx, Iyy, Izz, Ixy, Ixz, Iyz}.
bool positive_definite(const std::array<double, 6>& t) {
  const double a = t[0], b = t[1], c = t[2], xy = t[3], xz = t[4], yz = t[5];
  const double m2 = a * b - xy * xy;
  const double m3 = a * (b * c - yz * yz) - xy * (xy * c - yz * xz) + xz * (xy * yz - b * xz);
  return a > 0 && m2 > 0 && m3 > 0;
}

bool same(const Specimen& x, const Specimen& y) {
  if (x.particles.size() != y.particles.size() || x.bonds.size() != y.bonds.size() ||
      x.plate_contacts.size() != y.plate_contacts.size())
    return false;
  for (std::size_t k = 0; k < x.particles.size(); ++k) {
    const Particle &p = x.particles[k], &q = y.particles[k];
    if (p.x_m != q.x_m || p.radius_m != q.radius_m || p.mass_kg != q.mass_kg ||
        p.inertia_kg_m2 != q.inertia_kg_m2 || p.phase != q.phase)
      return false;
  }
  for (std::size_t k = 0; k < x.bonds.size(); ++k) {
    const Bond &a = x.bonds[k], &b = y.bonds[k];
    if (a.i != b.i || a.j != b.j || a.point_m != b.point_m || a.normal != b.normal ||
        a.area_m2 != b.area_m2 || a.length_m != b.length_m)
      return false;
  }
  for (std::size_t k = 0; k < x.plate_contacts.size(); ++k) {
    const PlateContact &a = x.plate_contacts[k], &b = y.plate_contacts[k];
    if (a.particle != b.particle || a.plate != b.plate || a.point_m != b.point_m ||
        a.area_m2 != b.area_m2 || a.length_m != b.length_m)
      return false;
  }
  return true;
}

}  // namespace

TEST_CASE("Laguerre cells tile the cylinder: volumes, plates and mass", "[laguerre]") {
  const RandomPackingOptions o = small_options();
  PackingReport rep;
  const Specimen s = make_laguerre_packing(o, &rep);
  const double radius = o.diameter_m / 2;
  const double v_cyl = kPi * radius * radius * o.height_m;
  REQUIRE(s.particles.size() == 300);
  CHECK(s.kind == "random");
  CHECK(s.height_m == o.height_m);
  // The polygon clip has the circle's area, so the only error is round-off (1e-6 is generous; the
  // polygonal wall itself departs from the circle by ~0.1 um, see laguerre_packing.hpp).
  double volume = 0, mass = 0;
  for (const Particle& p : s.particles) mass += p.mass_kg;
  volume = rep.total_cell_volume_m3;
  CHECK(volume == Approx(v_cyl).epsilon(1e-6));
  CHECK(mass == Approx(v_cyl * o.density_kg_m3).epsilon(1e-6));
  CHECK(rep.cylinder_volume_m3 == Approx(v_cyl).epsilon(1e-15));
  // Every cell on a plate contributes its face: the faces tile the plate (polygon of area pi R^2).
  REQUIRE(rep.cells_on_bottom > 0);
  REQUIRE(rep.cells_on_top > 0);
  double area_bottom = 0, area_top = 0;
  int bottom = 0, top = 0;
  for (const PlateContact& c : s.plate_contacts) {
    const Particle& p = s.particles[c.particle];
    REQUIRE(c.area_m2 > 0);
    if (c.plate == Plate::bottom) {
      ++bottom;
      area_bottom += c.area_m2;
      REQUIRE(c.point_m[2] == 0.0);
      REQUIRE(c.length_m == Approx(p.x_m[2]).epsilon(1e-14));
    } else {
      ++top;
      area_top += c.area_m2;
      REQUIRE(c.point_m[2] == o.height_m);
      REQUIRE(c.length_m == Approx(o.height_m - p.x_m[2]).epsilon(1e-14));
    }
    REQUIRE(c.length_m > 0);
    REQUIRE(std::hypot(c.point_m[0], c.point_m[1]) < radius * 1.0001);
  }
  CHECK(bottom == rep.cells_on_bottom);
  CHECK(top == rep.cells_on_top);
  CHECK(area_bottom == Approx(kPi * radius * radius).epsilon(1e-9));
  CHECK(area_top == Approx(kPi * radius * radius).epsilon(1e-9));
  // Reference points inside the cylinder, generation spheres within the drawn size range scaled.
  for (const Particle& p : s.particles) {
    REQUIRE(std::hypot(p.x_m[0], p.x_m[1]) < radius);
    REQUIRE(p.x_m[2] > 0);
    REQUIRE(p.x_m[2] < o.height_m);
    REQUIRE(p.radius_m >= 0.5 * rep.generation_scale * o.diameter_min_m * (1 - 1e-12));
    REQUIRE(p.radius_m <= 0.5 * rep.generation_scale * o.diameter_max_m * (1 + 1e-12));
  }
  CHECK(rep.sphere_porosity == Approx(1 - o.packing_fraction).epsilon(1e-9));
  CHECK(rep.max_overlap_fraction_reached < o.max_overlap_fraction);
  CHECK(rep.relaxation_iterations > 0);
}

TEST_CASE("Laguerre bonds are well formed and both cells see the same facet", "[laguerre]") {
  const RandomPackingOptions o = small_options();
  PackingReport rep;
  const Specimen s = make_laguerre_packing(o, &rep);
  const int n = static_cast<int>(s.particles.size());
  const double d_cell = std::cbrt(6 * rep.cylinder_volume_m3 / (kPi * n));
  REQUIRE(!s.bonds.empty());
  CHECK(rep.bonds == static_cast<int>(s.bonds.size()));
  CHECK(rep.one_sided_facets == 0);
  CHECK(rep.max_facet_area_mismatch < 1e-9);
  std::vector<int> degree(n, 0);
  for (std::size_t k = 0; k < s.bonds.size(); ++k) {
    const Bond& b = s.bonds[k];
    REQUIRE(0 <= b.i);
    REQUIRE(b.i < b.j);
    REQUIRE(b.j < n);
    if (k > 0)
      REQUIRE(std::make_pair(s.bonds[k - 1].i, s.bonds[k - 1].j) < std::make_pair(b.i, b.j));
    const double nn =
        b.normal[0] * b.normal[0] + b.normal[1] * b.normal[1] + b.normal[2] * b.normal[2];
    REQUIRE(nn == Approx(1.0).epsilon(1e-14));
    REQUIRE(b.area_m2 >= o.min_facet_area_fraction * d_cell * d_cell);
    const Vec3& xi = s.particles[b.i].x_m;
    const Vec3& xj = s.particles[b.j].x_m;
    const double l =
        std::sqrt((xj[0] - xi[0]) * (xj[0] - xi[0]) + (xj[1] - xi[1]) * (xj[1] - xi[1]) +
                  (xj[2] - xi[2]) * (xj[2] - xi[2]));
    REQUIRE(b.length_m == Approx(l).epsilon(1e-14));
    REQUIRE(b.length_m > 0);
    // The normal points from i towards j: positive projection of the centroid gap.
    REQUIRE(b.normal[0] * (xj[0] - xi[0]) + b.normal[1] * (xj[1] - xi[1]) +
                b.normal[2] * (xj[2] - xi[2]) >
            0);
    ++degree[b.i];
    ++degree[b.j];
  }
  CHECK(*std::min_element(degree.begin(), degree.end()) >= 1);
  CHECK(rep.bonds_per_particle == Approx(double(s.bonds.size()) / n));
}

TEST_CASE("Laguerre cells have symmetric positive definite inertia", "[laguerre]") {
  const RandomPackingOptions o = small_options();
  const Specimen s = make_laguerre_packing(o);
  for (const Particle& p : s.particles) {
    REQUIRE(p.mass_kg > 0);
    REQUIRE(positive_definite(p.inertia_kg_m2));
    // Triangle inequality of principal moments holds for the diagonal too: Ixx <= Iyy + Izz.
    REQUIRE(p.inertia_kg_m2[0] <= p.inertia_kg_m2[1] + p.inertia_kg_m2[2]);
    // A cell of volume V has I_trace / 2 >= that of the sphere of the same volume (sphere
    // minimises).
    const double v = p.mass_kg / o.density_kg_m3;
    const double r_eq = std::cbrt(3 * v / (4 * kPi));
    const double trace = p.inertia_kg_m2[0] + p.inertia_kg_m2[1] + p.inertia_kg_m2[2];
    REQUIRE(trace >= 3 * 0.4 * p.mass_kg * r_eq * r_eq * (1 - 1e-12));
  }
}

TEST_CASE("Laguerre specimen is deterministic for a seed", "[laguerre]") {
  RandomPackingOptions o = small_options();
  const Specimen a = make_laguerre_packing(o);
  const Specimen b = make_laguerre_packing(o);
  CHECK(same(a, b));
  o.seed = 2;
  const Specimen c = make_laguerre_packing(o);
  CHECK_FALSE(same(a, c));
  CHECK(a.particles[0].x_m != c.particles[0].x_m);
}

TEST_CASE("voro++ wall_cylinder clip over-fills the cylinder", "[laguerre]") {
  // voro++ cuts each cell by the plane tangent to the cylinder at its generator's azimuth: the
  // cells poke out of the cylinder between tangent points, and two wall cells clip their shared
  // facet by different planes. This documents why the polygon clip is the default.
  RandomPackingOptions o = small_options();
  o.clip = RandomPackingOptions::CylinderClip::voro_wall_cylinder;
  PackingReport rep;
  make_laguerre_packing(o, &rep);
  const double excess = rep.total_cell_volume_m3 / rep.cylinder_volume_m3 - 1;
  CHECK(excess > 1e-5);
  CHECK(excess < 1e-2);
  CHECK(rep.max_facet_area_mismatch > 1e-6);
}

TEST_CASE("random packing options are validated with named messages", "[laguerre]") {
  RandomPackingOptions o;
  o.diameter_min_m = 4e-4;
  o.diameter_max_m = 3e-4;
  CHECK_THROWS_WITH(make_laguerre_packing(o),
                    "diameter_min_m = 0.0004 must be <= diameter_max_m = 0.0003");
  o = RandomPackingOptions{};
  o.particles = 0;
  CHECK_THROWS_WITH(make_laguerre_packing(o), "particles = 0 must be >= 1");
  o = RandomPackingOptions{};
  o.packing_fraction = 0.7;
  CHECK_THROWS_WITH(make_laguerre_packing(o), "packing_fraction = 0.7 must be in (0, 0.64]");
  o = RandomPackingOptions{};
  o.max_overlap_fraction = 0;
  CHECK_THROWS_WITH(make_laguerre_packing(o),
                    Catch::StartsWith("max_overlap_fraction = 0 must be in"));
  o = RandomPackingOptions{};
  o.height_m = -2e-3;
  CHECK_THROWS_WITH(make_laguerre_packing(o), "height_m = -0.002 must be positive and finite");
  o = small_options();
  o.particles = 2;  // two generation spheres of 1.63 mm diameter do not fit a 1.5 mm gap
  CHECK_THROWS_WITH(
      make_laguerre_packing(o),
      Catch::StartsWith("height_m = 0.0015 must be >= the largest generation sphere diameter"));
  o = small_options();
  // More particles than fit at the placement size: random placement gives up.
  o.placement_radius_factor = 1.0;
  o.packing_fraction = 0.64;
  o.max_placement_attempts = 20;
  CHECK_THROWS_WITH(make_laguerre_packing(o),
                    Catch::StartsWith("max_placement_attempts = 20 reached placing sphere"));
  o = small_options();
  o.max_relaxation_iterations = 1;
  CHECK_THROWS_WITH(make_laguerre_packing(o),
                    Catch::StartsWith("max_relaxation_iterations = 1 reached"));
}

TEST_CASE("seed 002 specimen: 3642 particles in 8 x 2 mm", "[laguerre][seed002]") {
  PackingReport rep;
  const Specimen s = make_laguerre_packing(RandomPackingOptions{}, &rep);
  std::printf("%s", rep.full_report().c_str());
  CHECK(s.particles.size() == 3642);
  CHECK(rep.total_cell_volume_m3 == Approx(rep.cylinder_volume_m3).epsilon(1e-6));
  // Seed 002: 22516 contacts, 6.2 per particle. Ours is within 5 % (see the report for why).
  CHECK(rep.bonds_per_particle > 0.95 * 6.18);
  CHECK(rep.bonds_per_particle < 1.05 * 6.18);
  CHECK(rep.one_sided_facets == 0);
  CHECK(rep.cells_on_bottom > 0);
  CHECK(rep.cells_on_top > 0);
}
