// `vedem simulate` work items beyond frequencies and seeds: [test] temperatures_C (the test at
// several temperatures, items per temperature, the macro law at each item's temperature, resume
// per item) and a batch of scenarios (run_simulation_batch: one queue, DIR/<stem>/ each, the batch
// summary, duplicate stems refused, a failing item listed). Library calls on a 148-particle cubic
// specimen in the frequency domain (exact steady state): well under a second per run.
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "scratch_files.hpp"
#include "vedem/commands/simulate.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/io/material_file.hpp"
#include "vedem/rheology/gk_model.hpp"
#include "vedem/scenario/scenario.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using json = nlohmann::json;
using namespace vedem;

namespace {

using testing::fresh_dir;
using testing::write;

json summary(const fs::path& out) {
  return json::parse(io::read_text_file((out / "summary.json").string()));
}

// A GK law with a WLF shift (Tref 30 C, C1 = 15, C2 = 130 C: defined above -100 C).
constexpr double kC1 = 15.0, kC2 = 130.0, kTref = 30.0;
std::string material_text() {
  return "[model]\nkind = \"gk\"\nEm_Pa = 3.4e8\nCm_Pa_s = 3.0e6\n"
         "kelvin = [ { E_Pa = 2.3e8, C_Pa_s = 2.3e5 }, { E_Pa = 1.2e8, C_Pa_s = 1.2e6 }, { E_Pa = "
         "5.9e6, C_Pa_s = 5.9e6 } ]\n"
         "[shift]\nkind = \"wlf\"\nTref_C = 30.0\nC1 = 15.0\nC2 = 130.0\n[dem]\ndelta = 1.91\n";
}

// The 148-particle cubic specimen, DSR in the frequency domain; `temps` is the [test] temperature
// line.
std::string scenario_text(const fs::path& material, const std::string& temps) {
  return "[specimen]\nkind = \"cubic\"\ndiameter_m = 1.6e-3\nheight_m = 0.8e-3\nradius_m = 1e-4\n"
         "density_kg_m3 = 2000.0\n[material]\nfile = \"" +
         material.string() + "\"\n[test]\nkind = \"dsr\"\nfreq_Hz = [1.0, 10.0, 100.0]\n" + temps +
         "\n[integrator]\nkind = \"frequency\"\n";
}

SimulateOptions options(const fs::path& out) {
  SimulateOptions o;
  o.out_dir = out.string();
  return o;
}

// Results computed the same way: equal to 1e-12 relative (deterministic items; the frequency
// solver iterates, so round-off of reordered sums only).
void same(double a, double b) { CHECK(std::abs(b / a - 1.0) <= 1e-12); }

}  // namespace

TEST_CASE("scenario: [test] temperatures_C is read, checked and exclusive with temp_C",
          "[scenario][temperatures]") {
  const fs::path dir = fresh_dir("temps_parse");
  write(dir / "m.toml", material_text());
  auto parse = [&](const std::string& temps) {
    return parse_scenario(scenario_text(dir / "m.toml", temps), "s.toml", dir.string());
  };
  const Scenario s = parse("temperatures_C = [50.0, 30.0, 0]");
  CHECK(s.test.temperatures_C == std::vector<double>{50.0, 30.0, 0.0});
  CHECK(s.test.temp_C ==
        50.0);  // the first (what a single-temperature reader of the scenario sees)
  CHECK(scenario_to_json(s)["test"]["temperatures_C"] == json::array({50.0, 30.0, 0.0}));
  CHECK_FALSE(scenario_to_json(parse("temp_C = 40.0"))["test"].contains("temperatures_C"));
  CHECK(parse("").test.temperatures_C.empty());
  CHECK_THROWS_WITH(parse("temp_C = 30.0\ntemperatures_C = [30.0, 50.0]"),
                    Contains("s.toml:13: [test] gives both temp_C and temperatures_C"));
  CHECK_THROWS_WITH(parse("temperatures_C = [30.0, 50.0, 30.0]"),
                    Contains("[test] temperatures_C[2] = 30 repeats temperatures_C[0]"));
  CHECK_THROWS_WITH(parse("temperatures_C = []"),
                    Contains("temperatures_C = [] must not be empty"));
  CHECK_THROWS_WITH(parse("temperatures_C = [30.0, -300.0]"),
                    Contains("temperatures_C[1] = -300 must be finite and above -273.15"));
  // Every temperature is checked against the material's shift function (WLF: above Tref - C2).
  CHECK_THROWS_WITH(parse("temperatures_C = [30.0, -120.0]"),
                    Contains("[test] temperatures_C[1]") && Contains("material file"));
  fs::remove_all(dir);
}

TEST_CASE("vedem simulate: temperatures as work items, the macro law at each, resume per item",
          "[scenario][temperatures]") {
  const fs::path dir = fresh_dir("temps_run");
  const fs::path mat = dir / "m.toml";
  write(mat, material_text());
  write(dir / "multi.toml", scenario_text(mat, "temperatures_C = [30.0, 50.0]"));
  write(dir / "t30.toml", scenario_text(mat, "temp_C = 30.0"));
  write(dir / "t50.toml", scenario_text(mat, "temp_C = 50.0"));
  const Scenario multi = read_scenario((dir / "multi.toml").string());
  (void)run_simulation(multi, options(dir / "multi"));
  (void)run_simulation(read_scenario((dir / "t30.toml").string()), options(dir / "t30"));
  (void)run_simulation(read_scenario((dir / "t50.toml").string()), options(dir / "t50"));
  const json m = summary(dir / "multi"), a = summary(dir / "t30"), b = summary(dir / "t50");
  CHECK(m["status"] == "complete");
  CHECK(m["test"]["temperatures_C"] == json::array({30.0, 50.0}));
  CHECK(m["macro_model"]["temperatures"].size() == 2);
  CHECK(m["work"]["items"] == 6);
  REQUIRE(m["results"].size() == 6);
  REQUIRE(a["results"].size() == 3);
  REQUIRE(b["results"].size() == 3);

  // The macroscopic law at the item's temperature, computed here from the WLF shift:
  // G*_T(w) = G*_ref(aT w), log10 aT = -C1 (T - Tref) / (C2 + T - Tref).
  const io::MaterialFile mf = io::read_material_file(mat.string());
  const double temps[2] = {30.0, 50.0};
  for (int tk = 0; tk < 2; ++tk)
    for (int q = 0; q < 3; ++q) {
      const json& e = m["results"][tk * 3 + q];
      const json& single = (tk == 0 ? a : b)["results"][q];
      INFO("temperature " << temps[tk] << " C, point " << q);
      CHECK(e["temp_C"] == temps[tk]);
      CHECK(e["freq_Hz"] == single["freq_Hz"]);
      // The same item as the single-temperature run at that temperature.
      same(single["Gstar_Pa"], e["Gstar_Pa"]);
      same(single["phase_deg"], e["phase_deg"]);
      const double dT = temps[tk] - kTref, aT = std::pow(10.0, -kC1 * dT / (kC2 + dT));
      const double w = 2.0 * 3.141592653589793 * e["freq_Hz"].get<double>();
      // Two evaluations of one closed form at arguments equal to round-off (aT w vs w'): 1e-12.
      CHECK(e["macro_Gstar_Pa"].get<double>() ==
            Approx(mf.model.modulus_abs_Pa(aT * w)).epsilon(1e-12));
      CHECK(e["macro_phase_deg"].get<double>() ==
            Approx(mf.model.phase_deg(aT * w)).epsilon(1e-12));
    }
  // Temperature matters (else the checks above could pass with one temperature everywhere).
  CHECK(m["results"][3]["Gstar_Pa"].get<double>() <
        0.5 * m["results"][0]["Gstar_Pa"].get<double>());
  const std::string csv = io::read_text_file((dir / "multi" / "results.csv").string());
  CHECK(csv.rfind("temp_C,freq_Hz,Gstar_Pa,", 0) == 0);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 7);
  CHECK(io::read_text_file((dir / "t30" / "results.csv").string()).rfind("freq_Hz,Gstar_Pa,", 0) ==
        0);
  for (const char* id : {"T30C_f000", "T30C_f002", "T50C_f001"})
    CHECK(fs::exists(dir / "multi" / "items" / (std::string(id) + ".json")));

  // Resume per item: one item lost, the others are read back (their files unchanged), the lost
  // one runs again and the results are as before.
  const fs::path items = dir / "multi" / "items";
  const std::string kept = io::read_text_file((items / "T30C_f001.json").string());
  fs::remove(items / "T50C_f001.json");
  SimulateOptions o = options(dir / "multi");
  o.resume = true;
  (void)run_simulation(multi, o);
  const json r = summary(dir / "multi");
  CHECK(r["work"]["resumed"] == true);
  CHECK(io::read_text_file((items / "T30C_f001.json").string()) == kept);
  REQUIRE(r["results"].size() == 6);
  for (std::size_t i = 0; i < 6; ++i)
    same(m["results"][i]["Gstar_Pa"], r["results"][i]["Gstar_Pa"]);
  fs::remove_all(dir);
}

TEST_CASE("vedem simulate: a batch of scenarios in one queue, DIR/<stem> each, the batch summary",
          "[scenario][batch]") {
  const fs::path dir = fresh_dir("batch");
  const fs::path mat = dir / "m.toml";
  write(mat, material_text());
  write(dir / "a" / "A.toml", scenario_text(mat, "temp_C = 40.0"));
  write(dir / "b" / "B.toml", scenario_text(mat, "temperatures_C = [30.0, 50.0]"));
  const Scenario A = read_scenario((dir / "a" / "A.toml").string());
  const Scenario B = read_scenario((dir / "b" / "B.toml").string());
  (void)run_simulation(A, options(dir / "singleA"));
  (void)run_simulation(B, options(dir / "singleB"));
  const SimulationRun run = run_simulation_batch({A, B}, options(dir / "batch"));
  SimulateOptions two = options(dir / "batch2");
  two.threads = 2;
  (void)run_simulation_batch({A, B}, two);

  // Each scenario's outputs as a single run writes them, in DIR/<stem>.
  for (const char* name : {"A", "B"}) {
    const fs::path single = dir / (std::string("single") + name), in_batch = dir / "batch" / name;
    std::set<std::string> f1, f2;
    for (const auto& e : fs::directory_iterator(single)) f1.insert(e.path().filename().string());
    for (const auto& e : fs::directory_iterator(in_batch)) f2.insert(e.path().filename().string());
    CHECK(f1 == f2);
    const json s = summary(single), t = summary(in_batch), u = summary(dir / "batch2" / name);
    CHECK(t["status"] == "complete");
    REQUIRE(s["results"].size() == t["results"].size());
    REQUIRE(s["results"].size() == u["results"].size());
    for (std::size_t i = 0; i < s["results"].size(); ++i) {
      same(s["results"][i]["Gstar_Pa"], t["results"][i]["Gstar_Pa"]);
      same(s["results"][i]["Gstar_Pa"], u["results"][i]["Gstar_Pa"]);
      CHECK(s["results"][i]["temp_C"] == t["results"][i]["temp_C"]);
    }
  }
  const json bs = summary(dir / "batch");
  CHECK(run.summary == bs);
  CHECK(bs["batch"] == true);
  CHECK(bs["status"] == "complete");
  CHECK(bs["work"]["scenarios"] == 2);
  CHECK(bs["work"]["items"] == 9);
  CHECK(bs["work"]["finished"] == 9);
  REQUIRE(bs["scenarios"].size() == 2);
  CHECK(bs["scenarios"][0]["name"] == "A");
  CHECK(bs["scenarios"][0]["items"] == 3);
  CHECK(bs["scenarios"][1]["name"] == "B");
  CHECK(bs["scenarios"][1]["items"] == 6);
  CHECK(bs["scenarios"][1]["item_inputs"][3]["temp_C"] == 50.0);
  CHECK(bs["scenarios"][1]["failed_items"].empty());
  CHECK(summary(dir / "batch2")["work"]["threads"] == 2);

  // A failing item (a foreign checkpoint where B's item T30C_f000 must run again) is listed in
  // the batch summary with its scenario; the other items and scenario A are kept.
  fs::remove(dir / "batch" / "B" / "items" / "T30C_f000.json");
  write(dir / "batch" / "B" / "checkpoints" / "T30C_f000.ckpt", "not a checkpoint\n");
  SimulateOptions again = options(dir / "batch");
  again.resume = true;
  CHECK_THROWS_WITH(run_simulation_batch({A, B}, again), Contains("1 of 9 items failed") &&
                                                             Contains("B.toml T30C_f000") &&
                                                             Contains("not a vedem checkpoint"));
  const json fs2 = summary(dir / "batch");
  CHECK(fs2["status"] == "complete: 1 of 9 items failed");
  CHECK(fs2["work"]["failed"] == 1);
  REQUIRE(fs2["scenarios"][1]["failed_items"].size() == 1);
  CHECK(fs2["scenarios"][1]["failed_items"][0]["id"] == "T30C_f000");
  CHECK(fs2["scenarios"][1]["failed_items"][0]["inputs"]["temp_C"] == 30.0);
  CHECK(fs2["scenarios"][0]["status"] == "complete");
  CHECK(summary(dir / "batch" / "B")["results"].size() == 5);

  // Two scenarios with one stem would share DIR/<stem>: refused, naming both, nothing written.
  write(dir / "c" / "A.toml", scenario_text(mat, "temp_C = 30.0"));
  const Scenario A2 = read_scenario((dir / "c" / "A.toml").string());
  CHECK_THROWS_WITH(run_simulation_batch({A, B, A2}, options(dir / "dup")),
                    Contains((dir / "a" / "A.toml").string()) &&
                        Contains((dir / "c" / "A.toml").string()) && Contains("same name \"A\""));
  CHECK_FALSE(fs::exists(dir / "dup"));
  fs::remove_all(dir);
}
