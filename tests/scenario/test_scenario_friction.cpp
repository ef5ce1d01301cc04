// Scenario keys of bond friction: friction_mu and slip_time_s in [material] and [[material.pairs]]
// (each table its own), carried into the bond materials, and every bad value or combination that
// friction rules out named with file, line, key, value and rule.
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

struct Scratch {
  fs::path dir;
  Scratch() {
    dir =
        fs::temp_directory_path() / ("vedem_test_scenario_friction_" + std::to_string(::getpid()));
    fs::create_directories(dir / "mat");
    std::ofstream(dir / "mat/burgers.toml")
        << "[model]\nkind = \"burgers\"\nEm_Pa = 7.47e7\nCm_Pa_s = 2.53e6\n"
           "kelvin = [ { E_Pa = 1.87e6, C_Pa_s = 1.87e6 } ]\n"
           "[shift]\nkind = \"none\"\nTref_C = 30.0\n";
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

Scenario parse(const std::string& text) {
  static Scratch s;
  return parse_scenario(text, "case.toml", s.dir.string(), ScenarioReadOptions{true});
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

const std::string kSpecimen =
    "[specimen]\nkind = \"cubic\"\n[[specimen.phases]]\nname = \"aggregate\"\nvolume_fraction = "
    "0.3\n";
const std::string kTest = "[test]\nkind = \"uniaxial\"\nfreq_Hz = [10.0]\ntemp_C = 30.0\n";

std::string scenario(const std::string& material, const std::string& rest = "") {
  return kSpecimen + "[material]\nfile = \"mat/burgers.toml\"\n" + material + kTest + rest;
}

}  // namespace

TEST_CASE("friction keys: read per table, not inherited, carried into the bond materials",
          "[scenario]") {
  const Scenario s =
      parse(scenario("friction_mu = 0.4\nslip_time_s = 1e-7\n"
                     "[[material.pairs]]\nphase_a = \"aggregate\"\nphase_b = \"mastic\"\nfile = "
                     "\"mat/burgers.toml\"\nfriction_mu = 0.2\n"
                     "[[material.pairs]]\nphase_a = \"aggregate\"\nphase_b = \"aggregate\"\nfile = "
                     "\"mat/burgers.toml\"\n",
                     "[integrator]\nkind = \"explicit\"\n"));
  REQUIRE(s.material.law.friction_mu);
  CHECK(*s.material.law.friction_mu == 0.4);
  CHECK(*s.material.law.slip_time_s == 1e-7);
  CHECK(*s.material.pairs[0].law.friction_mu == 0.2);
  CHECK_FALSE(s.material.pairs[0].law.slip_time_s);
  CHECK_FALSE(s.material.pairs[1].law.friction_mu);  // a pair without the key has no friction
  Specimen sp;
  sp.phase_names = {"mastic", "aggregate"};
  const BondMaterials m = make_bond_materials(s, sp);
  CHECK(*m.get(0, 0).friction_mu == 0.4);
  CHECK(*m.get(0, 0).slip_time_s == 1e-7);
  CHECK(*m.get(0, 1).friction_mu == 0.2);
  CHECK_FALSE(m.get(0, 1).slip_time_s);
  CHECK_FALSE(m.get(1, 1).friction_mu);
  // Without the keys nothing changes: no friction anywhere.
  const Scenario plain = parse(scenario(""));
  CHECK_FALSE(plain.material.law.friction_mu);
  CHECK_FALSE(make_bond_materials(plain, sp).get(0, 0).friction_mu);
}

TEST_CASE("bad friction values name file, line, key, value and rule", "[scenario][errors]") {
  std::string e = error_of(scenario("friction_mu = -0.1\n"));
  CHECK_THAT(e, Contains("case.toml:8:") && Contains("[material] friction_mu = -0.1") &&
                    Contains("non-negative"));
  e = error_of(scenario("slip_time_s = 1e-6\n"));
  CHECK_THAT(e, Contains("case.toml:8:") && Contains("slip_time_s = 1e-06") &&
                    Contains("friction_mu is not"));
  e = error_of(
      scenario("friction_mu = 0.3\nslip_time_s = 0.0\n", "[integrator]\nkind = \"explicit\"\n"));
  CHECK_THAT(e, Contains("slip_time_s = 0") && Contains("positive"));
  e = error_of(scenario("friction = 0.3\n"));
  CHECK_THAT(e, Contains("unknown key 'friction'") && Contains("friction_mu"));
  e =
      error_of(scenario("[[material.pairs]]\nphase_a = \"aggregate\"\nphase_b = \"mastic\"\n"
                        "file = \"mat/burgers.toml\"\nfriction_mu = \"high\"\n"));
  CHECK_THAT(e, Contains("[[material.pairs]] #1 friction_mu = \"high\" must be a number"));
}

TEST_CASE("friction rules out the linear-only solvers and the frequency-domain VTK snapshot",
          "[scenario][errors]") {
  std::string e = error_of(scenario("friction_mu = 0.3\n", "[integrator]\nkind = \"frequency\"\n"));
  CHECK_THAT(e, Contains("case.toml:8:") && Contains("friction_mu = 0.3") &&
                    Contains("nonlinear") && Contains("kind = \"frequency\"") &&
                    Contains("\"explicit\""));
  e = error_of(scenario("friction_mu = 0.3\n",
                        "[integrator]\nkind = \"cvode\"\nlinear_solver = \"condensed\"\n"));
  CHECK_THAT(e, Contains("linear_solver = \"condensed\"") && Contains("linear_solver = \"klu\""));
  e = error_of(
      scenario("friction_mu = 0.3\n", "[integrator]\nkind = \"cvode\"\nlinear_solver = \"amg\"\n"));
  CHECK_THAT(e, Contains("linear_solver = \"amg\"") && Contains("linear_solver = \"klu\""));
  e = error_of(
      scenario("friction_mu = 0.3\n", "[integrator]\nkind = \"cvode\"\n[output]\nvtk = true\n"));
  CHECK_THAT(e, Contains("vtk = true") && Contains("set vtk = false"));
  // A pair's friction is found too, with its own position.
  e =
      error_of(scenario("[[material.pairs]]\nphase_a = \"aggregate\"\nphase_b = \"mastic\"\n"
                        "file = \"mat/burgers.toml\"\nfriction_mu = 0.5\n",
                        "[integrator]\nkind = \"frequency\"\n"));
  CHECK_THAT(e, Contains("case.toml:12:") && Contains("pairs[0].friction_mu = 0.5"));
  // Accepted: cvode with KLU (the default), explicit; and the VTK of a creep test (not a snapshot).
  CHECK(error_of(scenario("friction_mu = 0.3\n", "[integrator]\nkind = \"cvode\"\n")).empty());
  CHECK(error_of(scenario("friction_mu = 0.3\n", "[integrator]\nkind = \"explicit\"\n")).empty());
  CHECK(error_of(kSpecimen + "[material]\nfile = \"mat/burgers.toml\"\nfriction_mu = 0.3\n"
                             "[test]\nkind = \"creep\"\nstress_Pa = 100.0\nduration_s = "
                             "1.0\ntemp_C = 30.0\n[output]\nvtk = true\n")
            .empty());
}
