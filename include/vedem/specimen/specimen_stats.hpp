// Summary figures of a specimen for reporting: counts, coordination (bonds per particle
// = bonds / particles, each bond counted once), plate contacts per plate, total mass (kg) and the
// particle count and mass of each phase.
#pragma once

#include <string>
#include <vector>

#include "vedem/specimen/specimen.hpp"

namespace vedem {

struct SpecimenStats {
  int particles = 0;
  int bonds = 0;
  double bonds_per_particle = 0.0;  // 0 for an empty specimen
  int plate_contacts_bottom = 0;
  int plate_contacts_top = 0;
  double total_mass_kg = 0.0;
  double total_bond_area_m2 = 0.0;
  std::vector<std::string> phase_names;  // = Specimen::phase_names
  std::vector<int> phase_particles;      // per phase index
  std::vector<double> phase_mass_kg;     // per phase index

  // One line, e.g. "3642 particles, 23529 bonds (6.461 per particle), plate contacts 499 bottom /
  // 497 top, mass 0.000201062 kg, phases mastic 3642".
  std::string one_line() const;
};

// Computes the figures. Throws vedem::Error if a particle's phase is outside phase_names.
SpecimenStats specimen_stats(const Specimen& spec);

}  // namespace vedem
