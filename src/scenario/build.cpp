#include "vedem/scenario/build.hpp"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <random>

#include "vedem/core/error.hpp"
#include "vedem/scenario/material_at.hpp"
#include "vedem/specimen/cubic_array.hpp"

namespace vedem {

namespace {

// Uniform integer in [0, n) from the generator's raw bits (the same on every platform, unlike
// std::uniform_int_distribution).
std::uint64_t uniform_below(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
  std::uint64_t x;
  do x = rng();
  while (x >= limit);
  return x % n;
}

BondMaterial bond_material(const ContactLawSpec& law, std::optional<double> T_C, const std::string& what) {
  if (!law.normal.data)
    throw Error(what + ": material file \"" + law.normal.file + "\" was not loaded");
  BondMaterial b{material_at_temperature(*law.normal.data, T_C, "[test] temp_C").model, std::nullopt,
                 law.delta, law.alpha};
  if (law.tangential) {
    if (!law.tangential->data)
      throw Error(what + ": material file \"" + law.tangential->file + "\" was not loaded");
    b.tangential = material_at_temperature(*law.tangential->data, T_C, "[test] temp_C").model;
  }
  return b;
}

}  // namespace

double particle_volume_m3(const Particle& p, double density_kg_m3) { return p.mass_kg / density_kg_m3; }

double specimen_density(const SpecimenSpec& spec) {
  return spec.kind == SpecimenSpec::Kind::cubic ? spec.cubic.density_kg_m3 : spec.random.density_kg_m3;
}

std::vector<double> assign_phases(Specimen& s, const std::vector<PhaseSpec>& phases, double density) {
  s.phase_names = {"mastic"};
  for (const auto& ph : phases) s.phase_names.push_back(ph.name);
  double total = 0.0;
  for (auto& p : s.particles) {
    p.phase = 0;
    total += particle_volume_m3(p, density);
  }
  std::vector<double> volume(phases.size() + 1, 0.0);
  volume[0] = total;
  for (std::size_t k = 0; k < phases.size(); ++k) {
    const int phase = static_cast<int>(k + 1);
    std::vector<int> pool;
    for (int i = 0; i < static_cast<int>(s.particles.size()); ++i)
      if (s.particles[i].phase == 0) pool.push_back(i);
    std::mt19937_64 rng(phases[k].seed);
    for (std::size_t i = pool.size(); i > 1; --i) std::swap(pool[i - 1], pool[uniform_below(rng, i)]);
    const double target = phases[k].volume_fraction * total;
    for (int i : pool) {
      const double v = particle_volume_m3(s.particles[i], density);
      // Take the particle when that brings the phase's volume closer to the target.
      if (std::abs(volume[phase] + v - target) >= std::abs(volume[phase] - target)) break;
      s.particles[i].phase = phase;
      volume[phase] += v;
      volume[0] -= v;
    }
  }
  for (double& v : volume) v = total > 0.0 ? v / total : 0.0;
  return volume;
}

BuiltSpecimen build_specimen(const Scenario& scenario) {
  const auto t0 = std::chrono::steady_clock::now();
  const SpecimenSpec& spec = scenario.specimen;
  BuiltSpecimen out;
  if (spec.kind == SpecimenSpec::Kind::cubic) {
    out.specimen = make_cubic_array(spec.cubic);
  } else {
    PackingReport report;
    out.specimen = make_laguerre_packing(spec.random, &report);
    out.packing = report;
  }
  out.phase_volume_fraction = assign_phases(out.specimen, spec.phases, specimen_density(spec));
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

BondMaterials make_bond_materials(const Scenario& s, const Specimen& specimen) {
  BondMaterials m(bond_material(s.material.law, s.test.temp_C, s.source + ": [material]"));
  const auto& names = specimen.phase_names;
  auto index = [&](const std::string& name) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return static_cast<int>(i);
    throw Error(s.source + ": [[material.pairs]] phase \"" + name + "\" is not a phase of the specimen");
  };
  for (const auto& p : s.material.pairs)
    m.set(index(p.phase_a), index(p.phase_b),
          bond_material(p.law, s.test.temp_C, s.source + ": [[material.pairs]] " + p.phase_a + "-" + p.phase_b));
  return m;
}

SystemOptions make_system_options(const Scenario& s) {
  SystemOptions o;
  o.mode = s.test.mode;
  o.drive = s.test.kind == TestKind::creep ? PlateDrive::loaded : PlateDrive::prescribed;
  o.plates = s.plates.contact;
  if (o.plates == PlateBonding::elastic) o.wall = WallLaw{s.plates.wall_E_Pa, s.plates.wall_delta, s.plates.wall_alpha};
  o.mass_scale = s.integrator.mass_scale;
  o.density_kg_m3 = specimen_density(s.specimen);
  return o;
}

}  // namespace vedem
