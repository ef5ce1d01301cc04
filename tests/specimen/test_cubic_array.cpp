// Tests of make_cubic_array: counts against lattice arithmetic done here independently, geometry,
// masses and option validation.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "vedem/core/error.hpp"
#include "vedem/specimen/cubic_array.hpp"
#include "vedem/specimen/size_guard.hpp"

using namespace vedem;

namespace {

struct LatticeCounts {
  long long particles, bonds, plate_contacts, nz;
};

// Disk of lattice radius R = (D/2 - r) / (2r): row i holds 2 m_i + 1 sites, m_i = floor(sqrt(R^2 -
// i^2)); a row of 2m+1 sites has 2m bonds along y, and by the disk's symmetry as many along x.
LatticeCounts lattice_counts(double d, double h, double r) {
  const double R = (d / 2 - r) / (2 * r);
  const long long imax = static_cast<long long>(std::floor(R + 1e-9));
  long long n_layer = 0, sum_m = 0;
  for (long long i = -imax; i <= imax; ++i) {
    const long long m =
        static_cast<long long>(std::floor(std::sqrt(std::max(0.0, R * R - double(i * i))) + 1e-9));
    n_layer += 2 * m + 1;
    sum_m += m;
  }
  const long long nz = static_cast<long long>(std::floor(h / (2 * r) + 1e-9));
  return {nz * n_layer, nz * 4 * sum_m + (nz - 1) * n_layer, 2 * n_layer, nz};
}

}  // namespace

TEST_CASE("cubic array counts equal the lattice arithmetic", "[cubic]") {
  struct Case {
    double d, h, r;
  };
  const Case cases[] = {
      {8e-3, 2e-3, 2e-4},      // seed 001-like: R = 9.5, nz = 5
      {8e-3, 2e-3, 1.5e-4},    // R = 12.83, nz = 6 (H not a multiple of 2r)
      {2.2e-3, 1e-3, 1e-4},    // R = 5 exactly: sites on the circle i^2 + j^2 = 25 are kept
      {5e-3, 3.1e-3, 3e-4},    // R = 3.67, nz = 5
      {25e-3, 1e-3, 2.5e-4},   // wide and thin: nz = 2
      {6e-4, 6e-4, 3e-4},      // one particle: D = H = 2r
      {1.2e-3, 5e-4, 2.5e-4},  // R = 0.7: one site per layer, one layer with both plates
  };
  for (const Case& c : cases) {
    CAPTURE(c.d, c.h, c.r);
    CubicArrayOptions o;
    o.diameter_m = c.d;
    o.height_m = c.h;
    o.radius_m = c.r;
    const Specimen s = make_cubic_array(o);
    const LatticeCounts expect = lattice_counts(c.d, c.h, c.r);
    CHECK(static_cast<long long>(s.particles.size()) == expect.particles);
    CHECK(static_cast<long long>(s.bonds.size()) == expect.bonds);
    CHECK(static_cast<long long>(s.plate_contacts.size()) == expect.plate_contacts);
    CHECK(s.height_m == Approx(2 * c.r * expect.nz).epsilon(1e-15));
    CHECK(s.kind == "cubic");
  }
}

TEST_CASE("cubic array geometry, areas and masses", "[cubic]") {
  CubicArrayOptions o;
  o.diameter_m = 8e-3;
  o.height_m = 2e-3;
  o.radius_m = 2e-4;
  const double r = o.radius_m, pi = 3.14159265358979323846;
  for (auto area :
       {CubicArrayOptions::ContactArea::circle, CubicArrayOptions::ContactArea::square}) {
    for (auto basis : {CubicArrayOptions::MassBasis::sphere, CubicArrayOptions::MassBasis::cell}) {
      o.area = area;
      o.mass_basis = basis;
      const Specimen s = make_cubic_array(o);
      const double a = area == CubicArrayOptions::ContactArea::circle ? pi * r * r : 4 * r * r;
      const double m = basis == CubicArrayOptions::MassBasis::sphere
                           ? o.density_kg_m3 * 4.0 / 3.0 * pi * r * r * r
                           : o.density_kg_m3 * 8 * r * r * r;
      const double inertia =
          basis == CubicArrayOptions::MassBasis::sphere ? 0.4 * m * r * r : m * 4 * r * r / 6;
      for (const Particle& p : s.particles) {
        REQUIRE(std::hypot(p.x_m[0], p.x_m[1]) + r <= o.diameter_m / 2 * (1 + 1e-12));
        REQUIRE(p.x_m[2] - r >= -1e-18);
        REQUIRE(p.x_m[2] + r <= s.height_m * (1 + 1e-12));
        REQUIRE(p.mass_kg == Approx(m).epsilon(1e-14));
        REQUIRE(p.inertia_kg_m2[0] == Approx(inertia).epsilon(1e-14));
        REQUIRE(p.inertia_kg_m2[2] == Approx(inertia).epsilon(1e-14));
        REQUIRE(p.inertia_kg_m2[3] == 0.0);
      }
      for (std::size_t k = 0; k < s.bonds.size(); ++k) {
        const Bond& b = s.bonds[k];
        REQUIRE(b.i < b.j);
        if (k > 0)
          REQUIRE((s.bonds[k - 1].i < b.i || (s.bonds[k - 1].i == b.i && s.bonds[k - 1].j < b.j)));
        const Vec3& xi = s.particles[b.i].x_m;
        const Vec3& xj = s.particles[b.j].x_m;
        double dist2 = 0, nn = 0, axes = 0;
        for (int d = 0; d < 3; ++d) {
          dist2 += (xj[d] - xi[d]) * (xj[d] - xi[d]);
          REQUIRE(b.point_m[d] == Approx(0.5 * (xi[d] + xj[d])).margin(1e-15));
          REQUIRE(b.normal[d] * 2 * r == Approx(xj[d] - xi[d]).margin(1e-15));
          nn += b.normal[d] * b.normal[d];
          axes += std::abs(b.normal[d]);
        }
        REQUIRE(std::sqrt(dist2) == Approx(2 * r).epsilon(1e-12));
        REQUIRE(nn == Approx(1.0).epsilon(1e-14));
        REQUIRE(axes == Approx(1.0).epsilon(1e-14));  // along one lattice axis
        REQUIRE(b.length_m == 2 * r);
        REQUIRE(b.area_m2 == Approx(a).epsilon(1e-15));
      }
      int bottom = 0, top = 0;
      for (const PlateContact& c : s.plate_contacts) {
        const Particle& p = s.particles[c.particle];
        REQUIRE(c.length_m == r);
        REQUIRE(c.area_m2 == Approx(a).epsilon(1e-15));
        REQUIRE(c.point_m[0] == p.x_m[0]);
        REQUIRE(c.point_m[1] == p.x_m[1]);
        if (c.plate == Plate::bottom) {
          ++bottom;
          REQUIRE(c.point_m[2] == 0.0);
          REQUIRE(p.x_m[2] == Approx(r).epsilon(1e-15));
        } else {
          ++top;
          REQUIRE(c.point_m[2] == s.height_m);
          REQUIRE(p.x_m[2] == Approx(s.height_m - r).epsilon(1e-14));
        }
      }
      CHECK(bottom == top);
    }
  }
}

TEST_CASE("cubic array options are validated with named messages", "[cubic]") {
  CubicArrayOptions o;
  o.radius_m = -1e-4;
  CHECK_THROWS_WITH(make_cubic_array(o), "radius_m = -0.0001 must be positive and finite");
  o = CubicArrayOptions{};
  o.height_m = 3e-4;
  CHECK_THROWS_WITH(make_cubic_array(o),
                    Catch::Contains("height_m = 0.0003 must be >= 2 radius_m = 0.0004"));
  o = CubicArrayOptions{};
  o.diameter_m = 3e-4;
  CHECK_THROWS_WITH(make_cubic_array(o),
                    Catch::Contains("diameter_m = 0.0003 must be >= 2 radius_m"));
  o = CubicArrayOptions{};
  o.density_kg_m3 = std::nan("");
  CHECK_THROWS_AS(make_cubic_array(o), vedem::Error);
}

TEST_CASE(
    "cubic array: sizes that overflow or exceed the limit are refused before allocation, naming "
    "the keys and the estimate",
    "[cubic][size_guard]") {
  // The estimate bounds the true count from above and stays within a few per cent of it.
  for (double r : {2e-4, 1.5e-4, 1e-4}) {
    CubicArrayOptions o;
    o.radius_m = r;
    const double n = static_cast<double>(make_cubic_array(o).particles.size());
    CHECK(estimated_cubic_particles(o) >= n);
    CHECK(estimated_cubic_particles(o) <= 1.25 * n);  // (rl + 1/2)^2 / rl^2 at rl >= 9.5
  }
  // diameter_m = 1e10 made the lattice index overflow int (4 particles at x = -429496.7 m).
  CubicArrayOptions o;
  o.diameter_m = 1e10;
  CHECK_THROWS_WITH(make_cubic_array(o), Catch::Contains("diameter_m = 1e+10") &&
                                             Catch::Contains("particles") &&
                                             Catch::Contains("refused before building"));
  // diameter_m = 2 with radius_m = 1e-7: about 8e17 particles, beyond the index.
  o = CubicArrayOptions{};
  o.diameter_m = 2.0;
  o.radius_m = 1e-7;
  CHECK_THROWS_WITH(make_cubic_array(o),
                    Catch::Contains("radius_m = 1e-07") && Catch::Contains("particle index"));
  // height_m = 1e308: nz alone overflows.
  o = CubicArrayOptions{};
  o.height_m = 1e308;
  CHECK_THROWS_WITH(make_cubic_array(o), Catch::Contains("height_m = 1e+308"));
  // Just above the limit of 1e7 particles (and far below the index): the limit is named.
  o = CubicArrayOptions{};
  o.radius_m = 1e-5;  // D = 8 mm, H = 2 mm: 100 layers of ~1.26e5 sites
  REQUIRE(estimated_cubic_particles(o) > CubicArrayOptions::kMaxParticles);
  CHECK_THROWS_WITH(make_cubic_array(o), Catch::Contains("limit of 1e+07 particles"));
}
