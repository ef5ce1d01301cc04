// [test] kind = "mscr" in scenario files: the keys with their defaults (rheology/mscr.hpp
// MscrProtocol), the system it builds (a loaded plate in torsion), the integrator defaults of a
// history, and the messages naming file, line, key, value and rule.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "vedem/core/error.hpp"
#include "vedem/scenario/build.hpp"
#include "vedem/scenario/scenario.hpp"

using namespace vedem;
using Catch::Matchers::Contains;

namespace {

namespace fs = std::filesystem;

// A scratch directory with a Burgers material file, removed at exit.
struct Scratch {
  fs::path dir;
  Scratch() {
    dir = fs::temp_directory_path() / ("vedem_test_scenario_mscr_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    std::ofstream(dir / "burgers.toml")
        << "[model]\nkind = \"burgers\"\nEm_Pa = 7.47e7\nCm_Pa_s = 2.53e6\n"
           "kelvin = [ { E_Pa = 1.87e6, C_Pa_s = 1.87e6 } ]\n"
           "[shift]\nkind = \"none\"\nTref_C = 30.0\n";
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

const Scratch& scratch() {
  static Scratch s;
  return s;
}

// Lines 1-5; [test] opens on line 5 and its keys follow from line 7.
const std::string kHead =
    "[specimen]\nkind = \"cubic\"\n[material]\nfile = \"burgers.toml\"\n[test]\nkind = \"mscr\"\n";

Scenario parse(const std::string& text) {
  return parse_scenario(text, "case.toml", scratch().dir.string());
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("mscr: defaults are T 350's, the system has a loaded plate in torsion",
          "[scenario][mscr]") {
  const Scenario s = parse(kHead);
  CHECK(s.test.kind == TestKind::mscr);
  const MscrProtocol defaults;
  CHECK(s.test.mscr.stresses_Pa == defaults.stresses_Pa);
  CHECK(s.test.mscr.stresses_Pa == std::vector<double>{100.0, 3200.0});
  CHECK(s.test.mscr.cycles == 10);
  CHECK(s.test.mscr.creep_s == 1.0);
  CHECK(s.test.mscr.recovery_s == 9.0);
  CHECK(s.test.mscr.conditioning_cycles == 0);
  CHECK(s.test.ramp_s == 1e-3);
  CHECK(s.test.samples_per_phase == 16);
  CHECK(s.test.mode == PlateMode::torsion);
  CHECK(*s.test.temp_C == 30.0);  // the material's reference temperature
  CHECK(is_history_test(s.test.kind));
  CHECK(s.integrator.kind == IntegratorKind::cvode);
  CHECK(s.integrator.max_order == 2);  // as creep: BDF order <= 2 after load ramps
  const SystemOptions o = make_system_options(s);
  CHECK(o.drive == PlateDrive::loaded);
  CHECK(o.mode == PlateMode::torsion);
  const auto j = scenario_to_json(s);
  CHECK(j["test"]["kind"] == "mscr");
  CHECK(j["test"]["stresses_Pa"] == std::vector<double>{100.0, 3200.0});
  CHECK(j["test"]["cycles"] == 10);
  CHECK(j["test"]["ramp_s"] == 1e-3);
  CHECK(j["test"]["mode"] == "torsion");
}

TEST_CASE("mscr: every key read, and rtol = auto as for a history", "[scenario][mscr]") {
  const Scenario s = parse(kHead +
                           "temp_C = 30\nstresses_Pa = [100, 1600, 3200.0]\ncycles = 2\n"
                           "creep_s = 0.5\nrecovery_s = 4\nconditioning_cycles = 3\nramp_s = 2e-3\n"
                           "samples_per_phase = 5\nmode = \"torsion\"\n"
                           "[integrator]\nkind = \"cvode\"\nrtol = \"auto\"\naccuracy_rel = 1e-3\n"
                           "[run]\ncheckpoint_every_s = 10.0\n");
  CHECK(s.test.mscr.stresses_Pa == std::vector<double>{100.0, 1600.0, 3200.0});
  CHECK(s.test.mscr.cycles == 2);
  CHECK(s.test.mscr.creep_s == 0.5);
  CHECK(s.test.mscr.recovery_s == 4.0);
  CHECK(s.test.mscr.conditioning_cycles == 3);
  CHECK(s.test.mscr.total_cycles() == 9);
  CHECK(s.test.ramp_s == 2e-3);
  CHECK(s.test.samples_per_phase == 5);
  CHECK(s.integrator.rtol_auto);
  // the creep rule (experiment/accuracy_target.hpp): the same target gives the same rtol
  const Scenario creep = parse(
      "[specimen]\nkind = \"cubic\"\n[material]\nfile = \"burgers.toml\"\n[test]\nkind = "
      "\"creep\"\nstress_Pa = 100.0\nduration_s = 10.0\n[integrator]\nrtol = \"auto\"\n");
  CHECK(s.integrator.rtol == creep.integrator.rtol);
  CHECK(s.run.checkpoint_every_s == 10.0);
  // explicit is the peer; its keys are read
  const Scenario e = parse(kHead + "[integrator]\nkind = \"explicit\"\nsafety = 0.9\n");
  CHECK(e.integrator.kind == IntegratorKind::explicit_verlet);
}

TEST_CASE("mscr: bad values name file, line, key, value and rule", "[scenario][mscr][errors]") {
  CHECK_THAT(
      error_of(kHead + "stresses_Pa = [100, -3200]\n"),
      Contains("case.toml:7: [test] stresses_Pa[1] = -3200 must be positive and finite (Pa)"));
  CHECK_THAT(error_of(kHead + "stresses_Pa = [100, 3200, 100]\n"),
             Contains("case.toml:7: [test] stresses_Pa[2] = 100 repeats stresses_Pa[0]"));
  CHECK_THAT(error_of(kHead + "stresses_Pa = []\n"),
             Contains("case.toml:7: [test] stresses_Pa = [] must not be empty"));
  CHECK_THAT(error_of(kHead + "cycles = 0\n"),
             Contains("case.toml:7: [test] cycles = 0 must be an integer in [1, 100000]"));
  CHECK_THAT(error_of(kHead + "conditioning_cycles = -1\n"),
             Contains("case.toml:7: [test] conditioning_cycles = -1 must be an integer in [0, "
                      "100000]"));
  CHECK_THAT(error_of(kHead + "creep_s = 0\n"),
             Contains("case.toml:7: [test] creep_s = 0 must be positive and finite"));
  CHECK_THAT(error_of(kHead + "recovery_s = -9.0\n"),
             Contains("case.toml:7: [test] recovery_s = -9 must be positive and finite"));
  CHECK_THAT(error_of(kHead + "recovery_s = 0.5\nramp_s = 0.5\n"),
             Contains("case.toml:8: [test] ramp_s = 0.5 must be positive and below creep_s = 1 "
                      "and recovery_s = 0.5"));
  CHECK_THAT(
      error_of(kHead + "samples_per_phase = 1\n"),
      Contains("case.toml:7: [test] samples_per_phase = 1 must be an integer in [2, 10000]"));
  CHECK_THAT(error_of(kHead + "cycles = 60000\n"),
             Contains("case.toml:7: [test] gives 120000 cycles in all"));
  CHECK_THAT(error_of(kHead + "mode = \"axial\"\n"),
             Contains("case.toml:7: [test] mode = \"axial\" is not supported with kind = \"mscr\": "
                      "the MSCR test (AASHTO T 350) is a shear test"));
  // keys of other kinds
  CHECK_THAT(error_of(kHead + "stress_Pa = 100.0\n"),
             Contains("case.toml:7: [test] stress_Pa = 100.0 is not used with kind = \"mscr\""));
  CHECK_THAT(error_of(kHead + "freq_Hz = [1.0]\n"),
             Contains("[test] freq_Hz = [ 1.0 ] is not used with kind = \"mscr\""));
  // and mscr keys elsewhere
  CHECK_THAT(
      error_of("[specimen]\nkind = \"cubic\"\n[material]\nfile = \"burgers.toml\"\n"
               "[test]\nkind = \"creep\"\nstress_Pa = 1.0\nduration_s = 1.0\ncreep_s = 1.0\n"),
      Contains("case.toml:9: [test] creep_s = 1.0 is not used with kind = \"creep\""));
  // a time-domain test
  CHECK_THAT(error_of(kHead + "[integrator]\nkind = \"frequency\"\n"),
             Contains("case.toml:8: [integrator] kind = \"frequency\" cannot run [test] kind = "
                      "\"mscr\": mscr is a time-domain test"));
  CHECK_THAT(error_of(kHead + "[integrator]\nkind = \"cvode\"\nrtol = \"auto\"\naccuracy_deg = "
                              "0.05\n"),
             Contains("accuracy_deg = 0.05 is not used with kind = \"cvode\" and [test] kind = "
                      "\"mscr\""));
  // no ensemble yet
  CHECK_THAT(
      error_of("[specimen]\nkind = \"random\"\nseeds = [1, 2]\n[material]\nfile = "
               "\"burgers.toml\"\n[test]\nkind = \"mscr\"\n"),
      Contains("case.toml:3: [specimen] seeds = [ 1, 2 ] (an ensemble) is not supported with "
               "[test] kind = \"mscr\" yet"));
  // checkpoints over the protocol's 200 s
  CHECK_THAT(error_of(kHead + "[run]\ncheckpoint_every_s = 1e-4\n"),
             Contains("checkpoint_every_s = 0.0001 gives 2e+06 checkpoints over the 200 s"));
}

TEST_CASE("memory_strain: flow-memory bonds from the scenario, and what they rule out",
          "[scenario][mscr]") {
  const std::string mat =
      "[specimen]\nkind = \"cubic\"\n[material]\nfile = \"burgers.toml\"\nmemory_strain = 3.5\n";
  const Scenario s = parse(mat + "[test]\nkind = \"mscr\"\n[integrator]\nkind = \"cvode\"\n");
  REQUIRE(s.material.law.memory_strain);
  CHECK(*s.material.law.memory_strain == 3.5);
  CHECK(scenario_to_json(s)["material"]["memory_strain"] == 3.5);
  const BuiltSpecimen b = build_specimen(s);
  const BondMaterials m = make_bond_materials(s, b.specimen);
  CHECK(m.has_memory());
  CHECK(*m.get(0, 0).memory_strain == 3.5);
  CHECK_FALSE(m.without_memory().has_memory());
  // Line 5 holds memory_strain: each refusal names it and the rule.
  CHECK_THAT(error_of(mat + "[test]\nkind = \"dsr\"\nfreq_Hz = [1.0]\n[integrator]\nkind = "
                            "\"frequency\"\n"),
             Contains("case.toml:5") && Contains("memory_strain = 3.5") &&
                 Contains("kind = \"frequency\""));
  CHECK_THAT(error_of(mat + "[test]\nkind = \"mscr\"\n[integrator]\nkind = \"cvode\"\n"
                            "linear_solver = \"condensed\"\n"),
             Contains("memory_strain = 3.5") && Contains("linear_solver = \"condensed\""));
  CHECK_THAT(error_of("[specimen]\nkind = \"cubic\"\n[material]\nfile = \"burgers.toml\"\n"
                      "memory_strain = -1.0\n" +
                      std::string("[test]\nkind = \"mscr\"\n")),
             Contains("case.toml:5") && Contains("memory_strain"));
}
