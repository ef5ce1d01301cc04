// vedem::SystemReport: the size and cost of the assembled DEM system of a specimen, for
// `vedem specimen` (issue 3: state size, Jacobian nonzeros and assembly time of seed 002's
// 3642-particle specimen). Counts are exact; times are wall-clock seconds on this machine.
//   state = positions (6 per free particle, + the plate coordinate when loaded)
//         + velocities (same) + internal variables (per active contact: normal + 2 tangential
//         chains)
// "Assembly" is one DemSystem construction: contact frames and kinematic blocks, contact laws,
// masses, the layout and the constant sparse Jacobian (CSC) - the system module builds the
// Jacobian in its constructor, so one assembly is the whole construction.
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "vedem/specimen/specimen.hpp"
#include "vedem/system/bond_material.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem {

struct SystemReport {
  int particles = 0;
  int bonds = 0;                     // particle-particle bonds, each counted once
  double contacts_per_particle = 0;  // bonds / particles (the coordination number is twice this)
  int plate_contacts_bottom = 0, plate_contacts_top = 0;  // particle-plate contacts of the specimen
  double sphere_porosity = 0;  // 1 - (sum of sphere volumes 4/3 pi r^3) / (pi R^2 h)
  SystemLayout layout;         // free / fixed / plate particles, active / wall contacts, sizes
  std::int64_t positions = 0, velocities = 0, internal = 0, state = 0;
  int kelvin_per_chain = 0;  // Kelvin elements of the first contact law's normal chain
  std::int64_t jacobian_nnz = 0;
  double jacobian_density = 0;     // nnz / state^2
  std::vector<double> assembly_s;  // wall time of each assembly
  double assembly_best_s = 0, assembly_mean_s = 0;
  std::vector<double>
      jacobian_assembly_s;  // the Jacobian alone, re-assembled into existing storage
  double jacobian_assembly_best_s = 0, jacobian_assembly_mean_s = 0;
  int rhs_evaluations = 0;
  double rhs_best_s = 0, rhs_mean_s = 0;  // one right-hand-side evaluation
  nlohmann::json to_json() const;
};

// Assembles the system `repeats` (>= 1) times and evaluates the right-hand side `rhs_repeats`
// (>= 1) times at a small non-zero state. `keep`, when given, receives the last assembly.
SystemReport measure_system(const Specimen& specimen, const BondMaterials& materials,
                            const SystemOptions& options, int repeats = 3, int rhs_repeats = 5,
                            std::unique_ptr<DemSystem>* keep = nullptr);

}  // namespace vedem
