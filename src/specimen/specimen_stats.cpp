#include "vedem/specimen/specimen_stats.hpp"

#include <cstdio>

#include "vedem/core/error.hpp"

namespace vedem {

SpecimenStats specimen_stats(const Specimen& spec) {
  SpecimenStats s;
  s.particles = static_cast<int>(spec.particles.size());
  s.bonds = static_cast<int>(spec.bonds.size());
  s.bonds_per_particle = s.particles > 0 ? static_cast<double>(s.bonds) / s.particles : 0.0;
  for (const PlateContact& c : spec.plate_contacts) {
    if (c.plate == Plate::bottom)
      ++s.plate_contacts_bottom;
    else if (c.plate == Plate::top)
      ++s.plate_contacts_top;
  }
  s.phase_names = spec.phase_names;
  s.phase_particles.assign(spec.phase_names.size(), 0);
  s.phase_mass_kg.assign(spec.phase_names.size(), 0.0);
  for (std::size_t k = 0; k < spec.particles.size(); ++k) {
    const Particle& p = spec.particles[k];
    if (p.phase < 0 || p.phase >= static_cast<int>(spec.phase_names.size()))
      throw Error("particles[" + std::to_string(k) + "].phase = " + std::to_string(p.phase) +
                  " must index phase_names (size " + std::to_string(spec.phase_names.size()) + ")");
    s.total_mass_kg += p.mass_kg;
    ++s.phase_particles[p.phase];
    s.phase_mass_kg[p.phase] += p.mass_kg;
  }
  for (const Bond& b : spec.bonds) s.total_bond_area_m2 += b.area_m2;
  return s;
}

std::string SpecimenStats::one_line() const {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "%d particles, %d bonds (%.3f per particle), plate contacts %d bottom / %d top, "
                "mass %.6g kg, phases",
                particles, bonds, bonds_per_particle, plate_contacts_bottom, plate_contacts_top,
                total_mass_kg);
  std::string out = buf;
  for (std::size_t p = 0; p < phase_names.size(); ++p)
    out += " " + phase_names[p] + " " + std::to_string(phase_particles[p]);
  return out;
}

}  // namespace vedem
