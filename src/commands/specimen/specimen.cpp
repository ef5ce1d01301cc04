// vedem::run_specimen: what `vedem specimen` does (specimen_run.hpp).
#include "vedem/commands/specimen.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/scenario/build.hpp"
#include "vedem/scenario/scenario.hpp"
#include "vedem/run/system_report.hpp"
#include "vedem/core/version.hpp"
#include "vedem/specimen/specimen_io.hpp"
#include "vedem/specimen/specimen_stats.hpp"

namespace vedem {

namespace {

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

}  // namespace

SpecimenRun run_specimen(const std::string& scenario_path, const std::string& out_dir) {
  SpecimenRun run;
  auto say = [&run](const std::string& line) { run.lines.push_back(line); };
  const auto t0 = std::chrono::steady_clock::now();
  const Scenario scenario = read_scenario(scenario_path);
  // Everything is built and measured before the output directory is touched: bad input leaves
  // nothing behind.
  const BuiltSpecimen built = build_specimen(scenario);
  const Specimen& s = built.specimen;
  const SpecimenStats st = specimen_stats(s);
  // The assembled DEM system of the scenario's material (contacts at the test temperature).
  const BondMaterials materials = make_bond_materials(scenario, s);
  const SystemReport sr = measure_system(s, materials, make_system_options(scenario), 3, 5);

  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw Error("--out = \"" + out_dir + "\": cannot create the directory: " + ec.message());
  const std::filesystem::path dir(out_dir);
  const std::string txt = (dir / "specimen.txt").string();
  const std::string vtk = (dir / "specimen.vtk").string();
  const std::string summary = (dir / "summary.json").string();
  write_specimen(s, txt);
  write_specimen_vtk(s, vtk);

  nlohmann::json j;
  j["vedem_version"] = kVersion;
  j["command"] = "specimen";
  j["inputs"] = scenario_to_json(scenario);
  nlohmann::json c{{"kind", s.kind},
                   {"from_file", built.from_file},
                   {"diameter_m", s.diameter_m},
                   {"height_m", s.height_m},
                   {"particles", st.particles},
                   {"bonds", st.bonds},
                   {"bonds_per_particle", st.bonds_per_particle},
                   {"plate_contacts", {{"bottom", st.plate_contacts_bottom}, {"top", st.plate_contacts_top}}},
                   {"total_mass_kg", st.total_mass_kg},
                   {"total_bond_area_m2", st.total_bond_area_m2},
                   {"phases", nlohmann::json::array()}};
  for (std::size_t k = 0; k < st.phase_names.size(); ++k)
    c["phases"].push_back({{"name", st.phase_names[k]},
                           {"particles", st.phase_particles[k]},
                           {"volume_fraction", built.phase_volume_fraction[k]}});
  if (built.packing) {
    const PackingReport& p = *built.packing;
    c["porosity"] = p.sphere_porosity;
    c["packing"] = {{"generation_scale", p.generation_scale},
                    {"cell_diameter_ratio", p.cell_diameter_ratio},
                    {"placement_attempts", p.placement_attempts},
                    {"relaxation_iterations", p.relaxation_iterations},
                    {"max_overlap_fraction_reached", p.max_overlap_fraction_reached},
                    {"total_cell_volume_m3", p.total_cell_volume_m3},
                    {"cylinder_volume_m3", p.cylinder_volume_m3},
                    {"mean_faces_per_cell", p.mean_faces_per_cell},
                    {"facets_dropped", p.facets_dropped},
                    {"one_sided_facets", p.one_sided_facets},
                    {"max_facet_area_mismatch", p.max_facet_area_mismatch},
                    {"packing_s", p.packing_s},
                    {"tessellation_s", p.tessellation_s},
                    {"wall_s", p.wall_s}};
  }
  j["specimen"] = c;

  if (!built.packing) j["specimen"]["porosity"] = sr.sphere_porosity;
  j["system"] = sr.to_json();
  j["files"] = {{"specimen", txt}, {"vtk", vtk}};
  j["build_wall_s"] = built.wall_s;
  j["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  io::write_file_atomic(summary, j.dump(2) + "\n");

  say("vedem specimen: " + std::string(built.from_file ? "read " : "built ") + s.kind + " specimen in " +
      fixed(built.wall_s, 3) + " s: " + std::to_string(st.particles) + " particles, " +
      std::to_string(st.bonds) + " bonds (" + fixed(st.bonds_per_particle, 4) + " per particle)");
  say("  plate contacts: " + std::to_string(st.plate_contacts_bottom) + " bottom, " +
      std::to_string(st.plate_contacts_top) + " top");
  if (built.packing)
    say("  sphere porosity " + fixed(built.packing->sphere_porosity, 4) + ", packing wall time " +
        fixed(built.packing->wall_s, 3) + " s");
  if (st.phase_names.size() > 1) {
    std::string line = "  phases:";
    for (std::size_t k = 0; k < st.phase_names.size(); ++k)
      line += " " + st.phase_names[k] + " " + std::to_string(st.phase_particles[k]) + " (" +
              fixed(100.0 * built.phase_volume_fraction[k], 3) + " %)";
    say(line);
  }
  say("  system: " + std::to_string(sr.layout.free_particles) + " free particles, plate cells " +
      std::to_string(sr.layout.fixed_particles) + " bottom (fixed) / " + std::to_string(sr.layout.plate_particles) +
      " top (moving), " + std::to_string(sr.layout.active_contacts) + " active contacts (" +
      std::to_string(sr.kelvin_per_chain) + " Kelvin elements per chain), sphere porosity " +
      fixed(sr.sphere_porosity, 4));
  say("  state size " + std::to_string(sr.state) + " = " + std::to_string(sr.positions) + " positions + " +
      std::to_string(sr.velocities) + " velocities + " + std::to_string(sr.internal) +
      " internal variables; Jacobian nonzeros " + std::to_string(sr.jacobian_nnz));
  say("  system construction (contacts, laws, first Jacobian) best " + fixed(sr.assembly_best_s, 3) + " s, mean " +
      fixed(sr.assembly_mean_s, 3) + " s of " + std::to_string(sr.assembly_s.size()) + "; Jacobian assembly best " +
      fixed(sr.jacobian_assembly_best_s, 3) + " s, mean " + fixed(sr.jacobian_assembly_mean_s, 3) +
      " s; one RHS evaluation best " +
      fixed(sr.rhs_best_s, 3) + " s, mean " + fixed(sr.rhs_mean_s, 3) + " s of " +
      std::to_string(sr.rhs_evaluations));
  say("  wrote " + txt + ", " + vtk + ", " + summary);
  run.summary = j;
  return run;
}

}  // namespace vedem
