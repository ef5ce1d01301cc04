// vedem specimen: builds the specimen a scenario describes and writes it with its summary.
#include <chrono>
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

namespace vedem::cli {

namespace {

struct SpecimenArgs {
  std::string scenario;
  std::string out;
};

void run_specimen(const SpecimenArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const Scenario scenario = read_scenario(a.scenario);
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (ec) throw Error("--out = \"" + a.out + "\": cannot create the directory: " + ec.message());

  const BuiltSpecimen built = build_specimen(scenario);
  const Specimen& s = built.specimen;
  int bottom = 0, top = 0;
  for (const auto& pc : s.plate_contacts) (pc.plate == Plate::bottom ? bottom : top) += 1;
  const double n = static_cast<double>(s.particles.size());

  nlohmann::json j;
  j["vedem_version"] = kVersion;
  j["command"] = "specimen";
  j["inputs"] = scenario_to_json(scenario);
  nlohmann::json c{{"kind", s.kind},
                   {"diameter_m", s.diameter_m},
                   {"height_m", s.height_m},
                   {"particles", s.particles.size()},
                   {"bonds", s.bonds.size()},
                   {"bonds_per_particle", n > 0 ? s.bonds.size() / n : 0.0},
                   {"plate_contacts", {{"bottom", bottom}, {"top", top}}},
                   {"phases", nlohmann::json::array()}};
  for (std::size_t k = 0; k < s.phase_names.size(); ++k)
    c["phases"].push_back({{"name", s.phase_names[k]}, {"volume_fraction", built.phase_volume_fraction[k]}});
  if (built.packing) {
    c["porosity"] = built.packing->sphere_porosity;
    c["packing_wall_s"] = built.packing->wall_s;
  }
  j["specimen"] = c;
  j["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string summary = (std::filesystem::path(a.out) / "summary.json").string();
  io::write_file_atomic(summary, j.dump(2) + "\n");

  say("vedem specimen: " + s.kind + ", " + std::to_string(s.particles.size()) + " particles, " +
      std::to_string(s.bonds.size()) + " bonds (" + format_value(n > 0 ? s.bonds.size() / n : 0.0) +
      " per particle)");
  say("  plate contacts: " + std::to_string(bottom) + " bottom, " + std::to_string(top) + " top");
  if (built.packing)
    say("  porosity " + format_value(built.packing->sphere_porosity) + ", packing " +
        format_value(built.packing->wall_s) + " s");
  say("  wrote " + summary);
}

}  // namespace

void register_specimen(CLI::App& app) {
  auto args = std::make_shared<SpecimenArgs>();
  CLI::App* sub = app.add_subcommand("specimen", "Builds the specimen a scenario file describes");
  sub->footer(
      "Reads [specimen] (cubic array or random Laguerre packing, phases) and [material] of the\n"
      "scenario, builds the specimen and writes DIR/specimen.txt, DIR/specimen.vtk and\n"
      "DIR/summary.json (inputs, counts, porosity and wall time of random packings, version).\n"
      "Example: vedem specimen examples/cubic_small_dsr.toml --out out/cubic");
  sub->add_option("scenario", args->scenario, "Scenario file (TOML)")->required();
  sub->add_option("--out", args->out, "Output directory (created if missing)")->required();
  sub->callback([args] { run_specimen(*args); });
}

}  // namespace vedem::cli
