#include "vedem/scenario/build.hpp"

#include <chrono>

#include "vedem/core/error.hpp"
#include "vedem/scenario/material_at.hpp"
#include "vedem/specimen/cubic_array.hpp"
#include "vedem/specimen/phases.hpp"
#include "vedem/specimen/specimen_io.hpp"

namespace vedem {

namespace {

BondMaterial bond_material(const ContactLawSpec& law, std::optional<double> T_C,
                           const std::string& what) {
  if (!law.normal.data)
    throw Error(what + ": material file \"" + law.normal.file + "\" was not loaded");
  BondMaterial b{material_at_temperature(*law.normal.data, T_C, "[test] temp_C").model,
                 std::nullopt, law.delta, law.alpha};
  b.friction_mu = law.friction_mu;
  b.slip_time_s = law.slip_time_s;
  b.memory_strain = law.memory_strain;
  if (law.tangential) {
    if (!law.tangential->data)
      throw Error(what + ": material file \"" + law.tangential->file + "\" was not loaded");
    b.tangential = material_at_temperature(*law.tangential->data, T_C, "[test] temp_C").model;
  }
  return b;
}

std::string joined(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

}  // namespace

double specimen_density(const SpecimenSpec& spec) {
  return spec.kind == SpecimenSpec::Kind::cubic ? spec.cubic.density_kg_m3
                                                : spec.random.density_kg_m3;
}

void assign_scenario_phases(Specimen& specimen, const std::vector<PhaseSpec>& phases) {
  if (phases.empty()) {
    specimen.phase_names = {"mastic"};
    for (auto& p : specimen.particles) p.phase = 0;
    return;
  }
  std::vector<std::string> names{"mastic"};
  std::vector<double> fractions{1.0};
  for (const auto& ph : phases) {
    names.push_back(ph.name);
    fractions.push_back(ph.volume_fraction);
    fractions[0] -= ph.volume_fraction;
  }
  assign_phases_random(specimen, names, fractions, phases.front().seed);
}

std::vector<double> phase_volume_fractions(const Specimen& specimen) {
  std::vector<double> mass(specimen.phase_names.size(), 0.0);
  double total = 0.0;
  for (const auto& p : specimen.particles) {
    if (p.phase < 0 || p.phase >= static_cast<int>(mass.size()))
      throw Error("particle phase " + std::to_string(p.phase) + " is outside the specimen's " +
                  std::to_string(mass.size()) + " phases");
    mass[p.phase] += p.mass_kg;
    total += p.mass_kg;
  }
  for (double& m : mass) m = total > 0.0 ? m / total : 0.0;
  return mass;
}

BuiltSpecimen build_specimen(const Scenario& scenario, const PackingMonitor& monitor) {
  const auto t0 = std::chrono::steady_clock::now();
  const SpecimenSpec& spec = scenario.specimen;
  BuiltSpecimen out;
  if (!spec.file.empty()) {
    out.specimen = read_specimen(spec.file_path);
    out.from_file = true;
    const std::string head = scenario.source + ": [specimen] file = \"" + spec.file + "\": ";
    if (!out.specimen.kind.empty() && out.specimen.kind != specimen_kind_name(spec.kind))
      throw Error(head + "holds a \"" + out.specimen.kind + "\" specimen but kind = \"" +
                  specimen_kind_name(spec.kind) + "\"; they must agree");
    if (!spec.phases.empty() && out.specimen.phase_names != spec.phase_names())
      throw Error(head + "has phases (" + joined(out.specimen.phase_names) +
                  ") but [[specimen.phases]] asks for (" + joined(spec.phase_names()) +
                  "); phases are assigned when the specimen is built, so they must agree");
  } else if (spec.kind == SpecimenSpec::Kind::cubic) {
    out.specimen = make_cubic_array(spec.cubic);
    assign_scenario_phases(out.specimen, spec.phases);
  } else {
    PackingReport report;
    out.specimen = make_laguerre_packing(spec.random, &report, monitor);
    out.packing = report;
    assign_scenario_phases(out.specimen, spec.phases);
  }
  out.phase_volume_fraction = phase_volume_fractions(out.specimen);
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

BondMaterials make_bond_materials(const Scenario& s, const Specimen& specimen) {
  BondMaterials m(bond_material(s.material.law, s.test.temp_C, s.source + ": [material]"));
  const auto& names = specimen.phase_names;
  auto index = [&](const std::string& name) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return static_cast<int>(i);
    throw Error(s.source + ": [[material.pairs]] phase \"" + name +
                "\" is not a phase of the specimen (" + joined(names) + ")");
  };
  for (const auto& p : s.material.pairs)
    m.set(index(p.phase_a), index(p.phase_b),
          bond_material(p.law, s.test.temp_C,
                        s.source + ": [[material.pairs]] " + p.phase_a + "-" + p.phase_b));
  return m;
}

SystemOptions make_system_options(const Scenario& s) {
  SystemOptions o;
  o.mode = s.test.mode;
  o.drive = s.test.kind == TestKind::creep || s.test.kind == TestKind::mscr
                ? PlateDrive::loaded
                : PlateDrive::prescribed;
  o.plates = s.plates.contact;
  if (o.plates == PlateBonding::elastic)
    o.wall = WallLaw{s.plates.wall_E_Pa, s.plates.wall_delta, s.plates.wall_alpha};
  o.mass_scale = s.integrator.mass_scale;
  o.density_kg_m3 = specimen_density(s.specimen);
  return o;
}

}  // namespace vedem
