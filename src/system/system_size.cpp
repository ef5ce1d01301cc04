// The DEM system size guard (system/system_size.hpp).
#include "vedem/system/system_size.hpp"

#include <map>
#include <utility>
#include <vector>

#include "vedem/contact/gk_chain.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem {

namespace {

// Internal states of the normal and of one tangential chain, and the slip states, of a bond law.
struct ChainSizes {
  int normal = 0, tangential = 0, slip = 0;
  bool whole_contact = false;  // one dense block per contact (friction or memory: ContactLaw)
};

ChainSizes chain_sizes(const BondMaterial& m) {
  ChainSizes c;
  const GKChain n = GKChain::from_macro(m.normal, 1.0, 1.0, m.delta, m.memory_strain);
  const GKChain t =
      m.tangential ? GKChain::from_macro(*m.tangential, 1.0, 1.0, m.delta, m.memory_strain) : n;
  c.normal = n.internal_count();
  c.tangential = t.internal_count();
  c.slip = m.friction_mu ? 2 : 0;
  c.whole_contact = c.slip > 0 || n.has_memory() || t.has_memory();
  return c;
}

// One contact's states and its Jacobian nonzeros bound (dem_system.hpp's assembly), e ends.
void add_contact(const ChainSizes& c, int ends, double& states, double& nnz) {
  const double mz = c.normal + 2.0 * c.tangential + c.slip;
  states += mz;
  if (c.whole_contact) {
    nnz += mz * (mz + 1 + 6.0 * ends);
  } else {
    for (int m : {c.normal, c.tangential, c.tangential})
      nnz += static_cast<double>(m) * (m + 1 + 6.0 * ends);
  }
  nnz += 6.0 * ends * (6.0 * ends + mz);
}

}  // namespace

SystemSizeEstimate estimate_system_size(const Specimen& s, const BondMaterials& materials,
                                        const SystemOptions& options) {
  const std::size_t np = s.particles.size();
  const bool rigid = options.plates == PlateBonding::rigid;
  // Rigid plates hold the particles they touch (bottom before top, as DemSystem does).
  std::vector<signed char> plate_of(np, -1);
  if (rigid)
    for (const auto& pc : s.plate_contacts) {
      if (pc.particle < 0 || static_cast<std::size_t>(pc.particle) >= np) continue;
      signed char& p = plate_of[pc.particle];
      if (pc.plate == Plate::bottom)
        p = 0;
      else if (p != 0)
        p = 1;
    }
  double free_particles = 0.0;
  for (signed char p : plate_of) free_particles += p < 0 ? 1.0 : 0.0;
  const double dof = 6.0 * free_particles + (options.drive == PlateDrive::loaded ? 1.0 : 0.0);
  SystemSizeEstimate e;
  e.states = 2.0 * dof;
  e.jacobian_nonzeros = 2.0 * dof;
  std::map<const BondMaterial*, ChainSizes> sizes;  // one entry per distinct law
  const int nphase = static_cast<int>(s.phase_names.size());
  for (const Bond& b : s.bonds) {
    if (b.i < 0 || b.j < 0 || static_cast<std::size_t>(b.i) >= np ||
        static_cast<std::size_t>(b.j) >= np)
      continue;  // DemSystem names the bad bond
    if (plate_of[b.i] >= 0 && plate_of[b.i] == plate_of[b.j]) continue;  // moves rigidly
    const int pa = s.particles[b.i].phase, pb = s.particles[b.j].phase;
    const auto name = [&](int ph) {
      return ph >= 0 && ph < nphase ? s.phase_names[ph] : std::string();
    };
    const BondMaterial& m = materials.get(pa, pb, name(pa), name(pb));
    auto it = sizes.find(&m);
    if (it == sizes.end()) it = sizes.emplace(&m, chain_sizes(m)).first;
    add_contact(it->second, 2, e.states, e.jacobian_nonzeros);
  }
  if (!rigid) {
    const ChainSizes wall{0, 0, 0, false};  // the elastic wall law: a spring, no internal state
    for (std::size_t k = 0; k < s.plate_contacts.size(); ++k)
      add_contact(wall, 1, e.states, e.jacobian_nonzeros);
  }
  e.state_bytes = 16.0 * 8.0 * e.states;
  e.jacobian_bytes = 2.0 * 16.0 * e.jacobian_nonzeros;
  e.bytes = e.state_bytes + e.jacobian_bytes;
  // Contacts at most one per bond and plate contact; particles with their mass, inertia and
  // reference point (dem_system.hpp's arrays: 2 x 10 + 3 + 1 doubles and 3 ints).
  const double contacts = static_cast<double>(s.bonds.size() + s.plate_contacts.size());
  e.model_bytes = contacts * static_cast<double>(sizeof(DemSystem::Contact)) +
                  static_cast<double>(np) * (24.0 * 8.0 + 3.0 * 4.0);
  return e;
}

void require_system_fits(const SystemSizeEstimate& e, std::uint64_t memory_bytes,
                         const Specimen& s) {
  if (memory_bytes == 0 || e.bytes <= static_cast<double>(memory_bytes)) return;
  throw Error("the DEM system of " + std::to_string(s.particles.size()) + " particles and " +
              std::to_string(s.bonds.size()) + " bonds would need at least " +
              format_significant(e.bytes, 3) + " bytes (" + format_significant(e.states, 4) +
              " states, " + format_significant(e.jacobian_nonzeros, 4) +
              " Jacobian nonzeros), more than the " + std::to_string(memory_bytes) +
              " bytes of physical memory: use fewer particles (or bonds with fewer Kelvin "
              "elements)");
}

void require_part_fits(double bytes, std::uint64_t memory_bytes, const std::string& what,
                       std::size_t particles, std::size_t contacts) {
  if (memory_bytes == 0 || bytes <= static_cast<double>(memory_bytes)) return;
  throw Error("the DEM system of " + std::to_string(particles) + " particles and " +
              std::to_string(contacts) + " contacts would need at least " +
              format_significant(bytes, 3) + " bytes for " + what + ", more than the " +
              std::to_string(memory_bytes) +
              " bytes of physical memory: use fewer particles (or bonds with fewer Kelvin "
              "elements)");
}

}  // namespace vedem
