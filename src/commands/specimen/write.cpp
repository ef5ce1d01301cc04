// The outputs of `vedem specimen` (write.hpp).
#include "commands/specimen/write.hpp"

#include <filesystem>

#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/core/version.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/run/finite_results.hpp"
#include "vedem/specimen/specimen_io.hpp"

namespace vedem::specimen_command {

namespace {

using json = nlohmann::json;

// summary.json "specimen": the specimen's figures, its phases and the packing report.
json specimen_json(const SpecimenResult& r) {
  const Specimen& s = r.built.specimen;
  const SpecimenStats& st = r.stats;
  json c{{"kind", s.kind},
         {"from_file", r.built.from_file},
         {"diameter_m", s.diameter_m},
         {"height_m", s.height_m},
         {"particles", st.particles},
         {"bonds", st.bonds},
         {"bonds_per_particle", st.bonds_per_particle},
         {"plate_contacts", {{"bottom", st.plate_contacts_bottom}, {"top", st.plate_contacts_top}}},
         {"total_mass_kg", st.total_mass_kg},
         {"total_bond_area_m2", st.total_bond_area_m2},
         {"phases", json::array()}};
  for (std::size_t k = 0; k < st.phase_names.size(); ++k)
    c["phases"].push_back({{"name", st.phase_names[k]},
                           {"particles", st.phase_particles[k]},
                           {"volume_fraction", r.built.phase_volume_fraction[k]}});
  if (r.built.packing) {
    const PackingReport& p = *r.built.packing;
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
  } else {
    c["porosity"] = r.system.sphere_porosity;
  }
  return c;
}

struct Paths {
  std::string txt, vtk, summary;
};

Paths paths_in(const std::string& out_dir) {
  const std::filesystem::path dir(out_dir);
  return {(dir / "specimen.txt").string(), (dir / "specimen.vtk").string(),
          (dir / "summary.json").string()};
}

}  // namespace

json write_specimen_outputs(const SpecimenResult& r, const std::string& out_dir) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw Error("--out = \"" + out_dir + "\": cannot create the directory: " + ec.message());
  const Paths p = paths_in(out_dir);
  require_finite_json(specimen_json(r), p.summary);  // before anything is written
  write_specimen(r.built.specimen, p.txt);
  write_specimen_vtk(r.built.specimen, p.vtk);
  json j;
  j["vedem_version"] = kVersion;
  j["command"] = "specimen";
  j["inputs"] = scenario_to_json(r.scenario);
  j["specimen"] = specimen_json(r);
  j["system"] = r.system.to_json();
  j["files"] = {{"specimen", p.txt}, {"vtk", p.vtk}};
  j["build_wall_s"] = r.built.wall_s;
  j["wall_s"] = seconds_since(r.started);
  require_finite_json(j, p.summary);
  io::write_file_atomic(p.summary, j.dump(2) + "\n");
  return j;
}

std::vector<std::string> specimen_report(const SpecimenResult& r, const std::string& out_dir) {
  const SpecimenStats& st = r.stats;
  const SystemReport& sr = r.system;
  const BuiltSpecimen& built = r.built;
  const Paths p = paths_in(out_dir);
  std::vector<std::string> lines;
  lines.push_back("vedem specimen: " + std::string(built.from_file ? "read " : "built ") +
                  built.specimen.kind + " specimen in " + format_significant(built.wall_s, 3) +
                  " s: " + std::to_string(st.particles) + " particles, " +
                  std::to_string(st.bonds) + " bonds (" +
                  format_significant(st.bonds_per_particle, 4) + " per particle)");
  lines.push_back("  plate contacts: " + std::to_string(st.plate_contacts_bottom) + " bottom, " +
                  std::to_string(st.plate_contacts_top) + " top");
  if (built.packing)
    lines.push_back("  sphere porosity " + format_significant(built.packing->sphere_porosity, 4) +
                    ", packing wall time " + format_significant(built.packing->wall_s, 3) + " s");
  if (st.phase_names.size() > 1) {
    std::string line = "  phases:";
    for (std::size_t k = 0; k < st.phase_names.size(); ++k)
      line += " " + st.phase_names[k] + " " + std::to_string(st.phase_particles[k]) + " (" +
              format_significant(100.0 * built.phase_volume_fraction[k], 3) + " %)";
    lines.push_back(line);
  }
  lines.push_back("  system: " + std::to_string(sr.layout.free_particles) +
                  " free particles, plate cells " + std::to_string(sr.layout.fixed_particles) +
                  " bottom (fixed) / " + std::to_string(sr.layout.plate_particles) +
                  " top (moving), " + std::to_string(sr.layout.active_contacts) +
                  " active contacts (" + std::to_string(sr.kelvin_per_chain) +
                  " Kelvin elements per chain), sphere porosity " +
                  format_significant(sr.sphere_porosity, 4));
  lines.push_back("  state size " + std::to_string(sr.state) + " = " +
                  std::to_string(sr.positions) + " positions + " + std::to_string(sr.velocities) +
                  " velocities + " + std::to_string(sr.internal) +
                  " internal variables; Jacobian nonzeros " + std::to_string(sr.jacobian_nnz));
  lines.push_back(
      "  system construction (contacts, laws, first Jacobian) best " +
      format_significant(sr.assembly_best_s, 3) + " s, mean " +
      format_significant(sr.assembly_mean_s, 3) + " s of " + std::to_string(sr.assembly_s.size()) +
      "; Jacobian assembly best " + format_significant(sr.jacobian_assembly_best_s, 3) +
      " s, mean " + format_significant(sr.jacobian_assembly_mean_s, 3) +
      " s; one RHS evaluation best " + format_significant(sr.rhs_best_s, 3) + " s, mean " +
      format_significant(sr.rhs_mean_s, 3) + " s of " + std::to_string(sr.rhs_evaluations));
  lines.push_back("  wrote " + p.txt + ", " + p.vtk + ", " + p.summary);
  return lines;
}

}  // namespace vedem::specimen_command
