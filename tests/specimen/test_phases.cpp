// Tests of assign_phases_random and assign_phase_inclusions.
#include <catch2/catch.hpp>
#include <cmath>

#include "vedem/core/error.hpp"
#include "vedem/specimen/cubic_array.hpp"
#include "vedem/specimen/laguerre_packing.hpp"
#include "vedem/specimen/phases.hpp"
#include "vedem/specimen/specimen_stats.hpp"

using namespace vedem;

TEST_CASE("random phases reach their volume fractions", "[phases]") {
  RandomPackingOptions o;
  o.diameter_m = 2.65e-3;
  o.height_m = 1.5e-3;
  o.particles = 300;
  Specimen s = make_laguerre_packing(o);
  const std::vector<double> f = {0.6, 0.3, 0.1};
  assign_phases_random(s, {"mastic", "aggregate", "void"}, f, 7);
  REQUIRE(s.phase_names == std::vector<std::string>{"mastic", "aggregate", "void"});
  const SpecimenStats st = specimen_stats(s);
  double vmax = 0;
  for (const Particle& p : s.particles) vmax = std::max(vmax, p.mass_kg);
  for (int p = 1; p < 3; ++p) {
    CAPTURE(p);
    CHECK(std::abs(st.phase_mass_kg[p] - f[p] * st.total_mass_kg) <= 0.5 * vmax);
    CHECK(st.phase_particles[p] > 0);
  }
  CHECK(st.phase_particles[0] + st.phase_particles[1] + st.phase_particles[2] == 300);

  // Same seed, same assignment; another seed, another one.
  Specimen s2 = make_laguerre_packing(o);
  assign_phases_random(s2, {"mastic", "aggregate", "void"}, f, 7);
  Specimen s3 = make_laguerre_packing(o);
  assign_phases_random(s3, {"mastic", "aggregate", "void"}, f, 8);
  int differ2 = 0, differ3 = 0;
  for (std::size_t k = 0; k < s.particles.size(); ++k) {
    differ2 += s.particles[k].phase != s2.particles[k].phase;
    differ3 += s.particles[k].phase != s3.particles[k].phase;
  }
  CHECK(differ2 == 0);
  CHECK(differ3 > 0);
}

TEST_CASE("random phases on equal particles give exact counts", "[phases]") {
  Specimen s = make_cubic_array(CubicArrayOptions{});  // equal masses
  const int n = static_cast<int>(s.particles.size());
  assign_phases_random(s, {"mastic", "filler"}, {0.75, 0.25}, 1);
  const SpecimenStats st = specimen_stats(s);
  CHECK(std::abs(st.phase_particles[1] - 0.25 * n) <= 0.5);
  // Re-assignment starts from scratch.
  assign_phases_random(s, {"mastic"}, {1.0}, 3);
  CHECK(specimen_stats(s).phase_particles == std::vector<int>{n});
}

TEST_CASE("random phase input is validated", "[phases]") {
  Specimen s = make_cubic_array(CubicArrayOptions{});
  CHECK_THROWS_WITH(assign_phases_random(s, {"a", "b"}, {0.5}, 1),
                    Catch::StartsWith("volume_fractions has 1 entries"));
  CHECK_THROWS_WITH(assign_phases_random(s, {"a", "b"}, {0.5, 0.6}, 1),
                    "sum of volume_fractions = 1.1 must be 1 (within 1e-9)");
  CHECK_THROWS_WITH(assign_phases_random(s, {"a", "b"}, {1.5, -0.5}, 1),
                    "volume_fractions[0] = 1.5 must be in [0, 1]");
  CHECK_THROWS_WITH(assign_phases_random(s, {"a", "a"}, {0.5, 0.5}, 1), Catch::Contains("repeats"));
  CHECK_THROWS_WITH(assign_phases_random(s, {"a", "b c"}, {0.5, 0.5}, 1),
                    Catch::Contains("whitespace"));
}

TEST_CASE("inclusions give their phase to the particles inside", "[phases]") {
  Specimen s = make_cubic_array(CubicArrayOptions{});
  const Vec3 c1{0, 0, 1e-3}, c2{2.4e-3, 0, 1e-3};
  const double r1 = 6.1e-4, r2 = 4e-4;
  assign_phase_inclusions(s, "aggregate", {{c1, r1}, {c2, r2}});
  REQUIRE(s.phase_names == std::vector<std::string>{"mastic", "aggregate"});
  int expected = 0, got = 0;
  for (const Particle& p : s.particles) {
    auto inside = [&](const Vec3& c, double r) {
      return std::hypot(p.x_m[0] - c[0], p.x_m[1] - c[1], p.x_m[2] - c[2]) <= r;
    };
    const bool in = inside(c1, r1) || inside(c2, r2);
    expected += in;
    got += p.phase == 1;
    REQUIRE(p.phase == (in ? 1 : 0));
  }
  CHECK(expected == got);
  CHECK(got > 10);
  // The same name again reuses the phase index.
  assign_phase_inclusions(s, "aggregate", {{Vec3{0, 0, 2e-4}, 1e-4}});
  CHECK(s.phase_names.size() == 2);
  CHECK_THROWS_WITH(assign_phase_inclusions(s, "x", {{Vec3{0, 0, 0}, -1.0}}),
                    "spheres[0].radius_m = -1 must be non-negative and finite");
  CHECK_THROWS_AS(assign_phase_inclusions(s, "", {}), vedem::Error);
}
