// From a Scenario to the objects the DEM runs on: the specimen (built, or read from its file, with
// its phases assigned), the bond laws of each phase pair at the test temperature, and the
// assembled system's options.
#pragma once

#include <optional>
#include <vector>

#include "vedem/scenario/scenario.hpp"
#include "vedem/specimen/laguerre_packing.hpp"
#include "vedem/specimen/specimen.hpp"
#include "vedem/system/bond_material.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem {

struct BuiltSpecimen {
  Specimen specimen;
  std::optional<PackingReport> packing;  // random specimens that were built (not read)
  bool from_file = false;                // read from [specimen] file
  // Achieved volume fraction of every phase (index = Particle::phase), by particle volume
  // mass / density.
  std::vector<double> phase_volume_fraction;
  double wall_s = 0.0;  // building (or reading) and phase assignment
};

// Volume of each particle, mass / density [m^3].
double particle_volume_m3(const Particle& p, double density_kg_m3);

// Assigns phases 1..n (phases[k-1]) to particles, in the order listed: for each phase, the
// particles still in phase 0 are visited in a random order (std::mt19937_64 seeded with the
// phase's seed, Fisher-Yates) and taken while the phase's volume stays closest to
// volume_fraction * total volume. Sets specimen.phase_names = "mastic" + the phases' names.
// Returns the achieved volume fraction of every phase (phase 0 first). Deterministic.
std::vector<double> assign_phases(Specimen& specimen, const std::vector<PhaseSpec>& phases,
                                  double density_kg_m3);

// Builds the specimen the scenario describes (make_cubic_array or make_laguerre_packing) and
// assigns its phases.
BuiltSpecimen build_specimen(const Scenario& scenario);

// The density of the scenario's specimen (cubic or random options).
double specimen_density(const SpecimenSpec& spec);

// The bond law of every phase pair at the test temperature ([material] for every pair not listed
// in [[material.pairs]]). Needs the materials loaded (read_scenario default).
BondMaterials make_bond_materials(const Scenario& scenario, const Specimen& specimen);

// Plate mode from the test (dsr: torsion, uniaxial: axial, creep/relaxation: [test] mode),
// drive = prescribed for dsr/uniaxial/relaxation and loaded for creep, plate bonding and wall law
// from [plates], mass scale and density from the scenario.
SystemOptions make_system_options(const Scenario& scenario);

}  // namespace vedem
