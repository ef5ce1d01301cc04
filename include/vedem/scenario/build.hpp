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
  // Achieved volume fraction of every phase (index = Particle::phase).
  std::vector<double> phase_volume_fraction;
  double wall_s = 0.0;  // building (or reading) and phase assignment
};

// The phases of the scenario given to the specimen (specimen/phases.hpp, assign_phases_random:
// one shuffled particle list, seeded with the phases' common seed, filled phase by phase; the
// matrix "mastic" keeps the rest). No phases: every particle is "mastic".
void assign_scenario_phases(Specimen& specimen, const std::vector<PhaseSpec>& phases);

// Volume fraction of every phase (index = Particle::phase): its particles' mass over the total
// (one density per specimen).
std::vector<double> phase_volume_fractions(const Specimen& specimen);

// Builds the specimen the scenario describes (make_cubic_array or make_laguerre_packing) and
// assigns its phases; with [specimen] file, reads it instead (read_specimen) and checks that its
// kind and phase names agree with the scenario's.
// A random packing calls `monitor` (progress and stop: specimen/laguerre_packing.hpp).
BuiltSpecimen build_specimen(const Scenario& scenario,
                             const PackingMonitor& monitor = PackingMonitor());

// The density of the scenario's specimen (cubic or random options).
double specimen_density(const SpecimenSpec& spec);

// The bond law of every phase pair at the test temperature ([material] for every pair not listed
// in [[material.pairs]]). Needs the materials loaded (read_scenario default).
BondMaterials make_bond_materials(const Scenario& scenario, const Specimen& specimen);

// Plate mode from the test (dsr, mscr: torsion, uniaxial: axial, creep/relaxation: [test] mode),
// drive = prescribed for dsr/uniaxial/relaxation and loaded for creep and mscr, plate bonding and
// wall law from [plates], mass scale and density from the scenario.
SystemOptions make_system_options(const Scenario& scenario);

}  // namespace vedem
