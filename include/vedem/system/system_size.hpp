// vedem system size guard: the size of the DEM system (system/dem_system.hpp) a specimen and its
// bond laws would give, estimated before anything is assembled, and the rule that refuses a
// system that would not fit in this machine's memory.
//   states   = 2 dof + sum over active contacts (m_n + 2 m_t [+ 2 slip states with friction]),
//              dof = 6 free particles (+ 1 for a loaded plate), m = a chain's internal_count();
//   Jacobian nonzeros <= 2 dof + sum over contacts (sum_d m_d (m_d + 1 + 6 e) + 6 e (6 e + m_z)),
//              e = 2 ends (1 for a wall contact), m_z = the contact's states: the bound the
//              assembly reserves (seed 002, 3642 particles: 648,792 states, 20.4M nonzeros);
//   bytes   >= 16 state vectors x 8 B x states (CVODE's Nordsieck array and work vectors)
//              + 2 x 16 B x nonzeros (the assembled matrix and the linear solver's copy, values
//              and 64-bit row indices; the factorisation's fill comes on top).
// Each part is checked where it is allocated, against what is held already: the model itself
// (model_bytes: every contact's DemSystem::Contact record, 3 of its chain blocks' worth, and the
// per-particle arrays) when the DemSystem is built; the state vectors when a time integrator is
// made; the Jacobian when it is assembled (only the klu solver and friction or memory bonds need
// it). A frequency-domain or condensed (direct or amg) run so never needs room for a Jacobian it
// does not build.
#pragma once

#include <cstdint>
#include <string>

#include "vedem/specimen/specimen.hpp"
#include "vedem/system/bond_material.hpp"

namespace vedem {

struct SystemOptions;

struct SystemSizeEstimate {
  double states = 0.0;
  double jacobian_nonzeros = 0.0;
  double bytes = 0.0;           // the whole: state vectors and Jacobian (CVODE with klu)
  double model_bytes = 0.0;     // the DemSystem's own records
  double state_bytes = 0.0;     // 16 state vectors
  double jacobian_bytes = 0.0;  // the Jacobian and a solver's copy
};

// The estimate above, from the specimen, the bond laws and the plate options (a pass over the
// bonds; nothing large is allocated).
SystemSizeEstimate estimate_system_size(const Specimen& specimen, const BondMaterials& materials,
                                        const SystemOptions& options);

// Throws vedem::Error "the DEM system of <particles> particles and <bonds> bonds would need
// <bytes> bytes (<states> states, <nonzeros> Jacobian nonzeros), more than the <memory> bytes of
// physical memory ..." when estimate.bytes > memory_bytes (memory_bytes = 0: unknown, no check).
void require_system_fits(const SystemSizeEstimate& estimate, std::uint64_t memory_bytes,
                         const Specimen& specimen);

// Throws vedem::Error "the DEM system of <particles> particles and <contacts> contacts would need
// at least <bytes> bytes for <what>, more than the <memory> bytes of physical memory ..." when
// bytes > memory_bytes (0: unknown, no check).
void require_part_fits(double bytes, std::uint64_t memory_bytes, const std::string& what,
                       std::size_t particles, std::size_t contacts);

}  // namespace vedem
