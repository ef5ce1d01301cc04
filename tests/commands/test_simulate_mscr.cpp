// `vedem simulate` of [test] kind = "mscr" (run_simulation, commands/simulate.hpp): the outputs
// (summary.json entries named like the MSCR data file, results.csv per stress, mscr_cycles.csv,
// mscr_curve.csv, the items), the macroscopic law's ramped prediction beside the DEM, a stop with
// a checkpoint and --resume equal to the uninterrupted run, and a bad scenario leaving nothing.
// The case: the small cubic array (148 particles) with the Burgers law of M-0 at 30 C in every
// bond and rigid plates, so the DEM strains are the law's times one constant (the identity).
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vedem/commands/simulate.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/scenario/scenario.hpp"

using namespace vedem;
using Catch::Matchers::Contains;
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

fs::path fresh(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("vedem_test_mscr_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// 1 cycle at each of 0.1 and 1.6 kPa, 0.5 s creep and 1.5 s recovery, 4 samples per phase.
std::string scenario_text(const std::string& extra_test = "", const std::string& tables = "") {
  const std::string mat =
      std::string(VEDEM_SOURCE_DIR) + "/examples/materials/seed002_M-0_30C_burgers.toml";
  return "[specimen]\nkind = \"cubic\"\ndiameter_m = 1.6e-3\nheight_m = 0.8e-3\nradius_m = 1e-4\n"
         "density_kg_m3 = 2000.0\n[material]\nfile = \"" +
         mat +
         "\"\ndelta = 2.0\nalpha = 1.0\n[test]\nkind = \"mscr\"\nstresses_Pa = [100.0, 1600.0]\n"
         "cycles = 1\ncreep_s = 0.5\nrecovery_s = 1.5\nsamples_per_phase = 4\n" +
         extra_test + "[integrator]\nkind = \"cvode\"\nrtol = 1e-6\n" + tables;
}

Scenario scenario(const fs::path& dir, const std::string& text) {
  const std::string path = (dir / "mscr.toml").string();
  std::ofstream(path) << text;
  return read_scenario(path);
}

json read_json(const std::string& path) { return json::parse(io::read_text_file(path)); }

std::size_t lines_of(const std::string& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

}  // namespace

TEST_CASE("simulate mscr: R and Jnr per stress named as the data file, tables, the ramped law",
          "[commands][simulate][mscr]") {
  const fs::path d = fresh("outputs");
  SimulateOptions o;
  o.out_dir = (d / "out").string();
  std::vector<std::string> lines;
  o.progress = [&](const std::string& l) { lines.push_back(l); };
  const SimulationRun run = run_simulation(scenario(d, scenario_text()), o);
  const json j = read_json(o.out_dir + "/summary.json");
  CHECK(j["status"] == "complete");
  CHECK(j["test"]["kind"] == "mscr");
  REQUIRE(j["results"].size() == 1);
  const json& e = j["results"][0];
  for (const char* k : {"R_0.1kPa_fraction", "R_1.6kPa_fraction", "Jnr_0.1kPa_1_kPa",
                        "Jnr_1.6kPa_1_kPa", "R_diff_fraction", "Jnr_diff_fraction", "steps",
                        "wall_s", "counters", "macro_ramped", "macro_ideal", "cycles"})
    CHECK(e.contains(k));
  CHECK(e["macro_ramped"].contains("R_1.6kPa_fraction"));
  CHECK(e["macro_ideal"].contains("Jnr_0.1kPa_1_kPa"));
  REQUIRE(e["cycles"].size() == 2);
  CHECK(e["cycles"][1]["cycle"] == 2);
  CHECK(e["cycles"][1]["stress_Pa"] == 1600.0);
  CHECK(e["cycles"][0]["e0"] == 0.0);
  CHECK(e["cycles"][1]["e0"] == e["cycles"][0]["er"]);
  CHECK(e["steps"].get<long>() > 0);
  CHECK(j["integrator_totals"]["steps"] == e["steps"]);
  // The identity: one constant between DEM and law strains (rtol 1e-6: to 1e-4, the
  // verification's bound), R equal to it, Jnr's ratio that constant.
  const double lo = e["strain_ratio_to_macro_ramped"]["min"],
               hi = e["strain_ratio_to_macro_ramped"]["max"];
  CHECK(hi / lo - 1.0 <= 1e-4);
  for (const json& p : e["per_stress"]) {
    CHECK(std::abs(p["R_fraction"].get<double>() - p["macro_ramped_R_fraction"].get<double>()) <=
          1e-4);
    CHECK(p["Jnr_ratio_to_macro_ramped"].get<double>() == Approx(lo).epsilon(1e-4));
  }
  CHECK(j["identity"]["strain_ratio_to_macro_ramped_min"] == lo);
  // R_0.1kPa_fraction is per_stress[0]'s R
  CHECK(e["R_0.1kPa_fraction"] == e["per_stress"][0]["R_fraction"]);
  CHECK(e["Jnr_1.6kPa_1_kPa"] == e["per_stress"][1]["Jnr_1_kPa"]);

  // The tables: results.csv per stress, mscr_cycles.csv per cycle, mscr_curve.csv t = 0 and 4
  // samples per phase; the item keeps the curve, summary.json does not.
  CHECK(io::read_text_file(o.out_dir + "/results.csv")
            .rfind("stress_Pa,R_fraction,Jnr_1_kPa,macro_R_fraction,macro_Jnr_1_kPa,"
                   "Jnr_ratio_to_macro\n100,",
                   0) == 0);
  CHECK(lines_of(o.out_dir + "/results.csv") == 3);
  CHECK(lines_of(o.out_dir + "/mscr_cycles.csv") == 3);
  CHECK(lines_of(o.out_dir + "/mscr_curve.csv") == 2 + 2 * 2 * 4);
  const json item = read_json(o.out_dir + "/items/mscr.json");
  CHECK(item["mscr_curve"]["t_s"].size() == 1 + 2 * 2 * 4);
  CHECK(item["mscr_curve"]["t_s"].back() == 4.0);
  CHECK_FALSE(e.contains("mscr_curve"));
  for (const char* f :
       {"/summary.json", "/results.csv", "/mscr_cycles.csv", "/mscr_curve.csv", "/items/mscr.json"})
    CHECK(std::find(j["files"].begin(), j["files"].end(), o.out_dir + f) != j["files"].end());
  bool said = false;
  for (const auto& l : lines) said = said || l.find("mscr, 100 Pa: R ") != std::string::npos;
  CHECK(said);
  (void)run;
}

TEST_CASE("simulate mscr: stopped with a checkpoint, --resume equals the uninterrupted run",
          "[commands][simulate][mscr]") {
  const fs::path d = fresh("resume");
  // checkpoints every 0.7 s: in creep and recovery phases, on no ramp
  const Scenario s = scenario(d, scenario_text("", "[run]\ncheckpoint_every_s = 0.7\n"));
  SimulateOptions ref;
  ref.out_dir = (d / "ref").string();
  run_simulation(s, ref);
  const json a = read_json(ref.out_dir + "/summary.json")["results"][0];

  SimulateOptions o;
  o.out_dir = (d / "stopped").string();
  int polls = 0;
  o.stop_requested = [&] { return ++polls > 8; };
  CHECK_THROWS_AS(run_simulation(s, o), SimulationStopped);
  CHECK(fs::exists(o.out_dir + "/checkpoints/mscr.ckpt"));
  CHECK(read_json(o.out_dir + "/summary.json")["status"].get<std::string>().rfind("stopped", 0) ==
        0);
  o.stop_requested = nullptr;
  o.resume = true;
  run_simulation(s, o);
  const json j = read_json(o.out_dir + "/summary.json");
  CHECK(j["status"] == "complete");
  CHECK(read_json(o.out_dir + "/items/mscr.json")["resumed_from_t_s"].get<double>() > 0.0);
  const json& b = j["results"][0];
  CHECK(b["cycles"].size() == a["cycles"].size());
  for (std::size_t k = 0; k < a["cycles"].size(); ++k)
    for (const char* r : {"e0", "ec", "er"})
      CHECK(b["cycles"][k][r].get<double>() ==
            Approx(a["cycles"][k][r].get<double>()).epsilon(1e-12));
  CHECK(b["R_1.6kPa_fraction"].get<double>() ==
        Approx(a["R_1.6kPa_fraction"].get<double>()).epsilon(1e-12));
  CHECK_FALSE(fs::exists(o.out_dir + "/checkpoints/mscr.ckpt"));
}

TEST_CASE("simulate mscr: the explicit peer at mass_scale = auto meets the strain target",
          "[commands][simulate][mscr]") {
  // 20 ms creep, 50 ms recovery: short enough for explicit steps of ~2e-6 s. The scale is chosen
  // as for creep read from t1 = ramp_s; the DEM / law strain ratio is one constant at physical
  // masses (to 1e-4, the first test), so its spread over the readings is the inertia error, whose
  // target is accuracy_rel = 1e-3 (2e-3 end to end). Chosen from t1 = min(creep_s, recovery_s)
  // the scale was 1e5 and the spread 15 %.
  const fs::path d = fresh("explicit");
  std::string text = scenario_text();
  const auto swap = [&](const std::string& a, const std::string& b) {
    text.replace(text.find(a), a.size(), b);
  };
  swap("creep_s = 0.5\nrecovery_s = 1.5\n", "creep_s = 0.02\nrecovery_s = 0.05\n");
  swap("kind = \"cvode\"\nrtol = 1e-6\n", "kind = \"explicit\"\nmass_scale = \"auto\"\n");
  SimulateOptions o;
  o.out_dir = (d / "out").string();
  run_simulation(scenario(d, text), o);
  const json e = read_json(o.out_dir + "/summary.json")["results"][0];
  CHECK(e["integrator"] == "explicit");
  const double scale = e["mass_scale_choice"]["mass_scale"];
  const double lo = e["strain_ratio_to_macro_ramped"]["min"],
               hi = e["strain_ratio_to_macro_ramped"]["max"];
  INFO("mass scale " << scale << ", strain ratio " << lo << " .. " << hi);
  CHECK(scale > 10.0);
  CHECK(hi / lo - 1.0 <= 2e-3);
}

TEST_CASE("simulate mscr: a bad scenario names key, value and rule, and leaves nothing",
          "[commands][simulate][mscr][errors]") {
  const fs::path d = fresh("bad");
  const std::string path = (d / "bad.toml").string();
  std::ofstream(path) << scenario_text("ramp_s = 0.6\n");
  try {
    read_scenario(path);
    FAIL("no error");
  } catch (const Error& e) {
    CHECK_THAT(std::string(e.what()),
               Contains("bad.toml:18: [test] ramp_s = 0.6 must be positive and below creep_s = "
                        "0.5 and recovery_s = 1.5"));
  }
  CHECK_FALSE(fs::exists(d / "out"));
}
