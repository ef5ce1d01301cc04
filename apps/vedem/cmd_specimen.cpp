// vedem specimen: builds the specimen a scenario describes and writes it with its summary.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/scenario/build.hpp"
#include "vedem/scenario/scenario.hpp"
#include "vedem/scenario/version.hpp"
#include "vedem/specimen/specimen_io.hpp"
#include "vedem/specimen/specimen_stats.hpp"

namespace vedem::cli {

namespace {

struct SpecimenArgs {
  std::string scenario;
  std::string out;
};

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

void run_specimen(const SpecimenArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const Scenario scenario = read_scenario(a.scenario);
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (ec) throw Error("--out = \"" + a.out + "\": cannot create the directory: " + ec.message());
  const std::filesystem::path dir(a.out);

  const BuiltSpecimen built = build_specimen(scenario);
  const Specimen& s = built.specimen;
  const SpecimenStats st = specimen_stats(s);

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
  say("  wrote " + txt + ", " + vtk + ", " + summary);
}

}  // namespace

void register_specimen(CLI::App& app) {
  auto args = std::make_shared<SpecimenArgs>();
  CLI::App* sub = app.add_subcommand("specimen", "Builds the specimen a scenario file describes");
  sub->footer(
      "Reads [specimen] (cubic array or random Laguerre packing, phases) and [material] of the\n"
      "scenario, builds the specimen and writes DIR/specimen.txt, DIR/specimen.vtk and\n"
      "DIR/summary.json (inputs, counts, porosity and wall time of random packings, version).\n"
      "Example: vedem specimen examples/cubic_small_dsr.toml --out out/cubic\n");
  sub->add_option("scenario", args->scenario, "Scenario file (TOML)")->required();
  sub->add_option("--out", args->out, "Output directory (created if missing)")->required();
  sub->callback([args] { run_specimen(*args); });
}

}  // namespace vedem::cli
