// Tests of specimen_stats.
#include <catch2/catch.hpp>

#include "vedem/core/error.hpp"
#include "vedem/specimen/cubic_array.hpp"
#include "vedem/specimen/phases.hpp"
#include "vedem/specimen/specimen_stats.hpp"

using namespace vedem;

TEST_CASE("specimen statistics of a cubic array", "[stats]") {
  CubicArrayOptions o;
  Specimen s = make_cubic_array(o);
  assign_phase_inclusions(s, "aggregate", {{Vec3{0, 0, 1e-3}, 4.1e-4}});
  const SpecimenStats st = specimen_stats(s);
  const int n = static_cast<int>(s.particles.size());
  CHECK(st.particles == n);
  CHECK(st.bonds == static_cast<int>(s.bonds.size()));
  CHECK(st.bonds_per_particle == Approx(double(s.bonds.size()) / n));
  CHECK(st.plate_contacts_bottom == st.plate_contacts_top);
  CHECK(st.plate_contacts_bottom + st.plate_contacts_top ==
        static_cast<int>(s.plate_contacts.size()));
  CHECK(st.total_mass_kg == Approx(n * s.particles[0].mass_kg).epsilon(1e-12));
  // Sphere at the centre of radius 4.1e-4 holds the centre site and its 6 neighbours.
  CHECK(st.phase_particles == std::vector<int>{n - 7, 7});
  CHECK(st.phase_mass_kg[1] == Approx(7 * s.particles[0].mass_kg));
  CHECK(st.one_line().find("phases mastic") != std::string::npos);
  s.particles[0].phase = 5;
  CHECK_THROWS_WITH(specimen_stats(s),
                    Catch::StartsWith("particles[0].phase = 5 must index phase_names"));
  CHECK(specimen_stats(Specimen{}).bonds_per_particle == 0.0);
}
