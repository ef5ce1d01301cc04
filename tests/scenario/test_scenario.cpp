// Scenario file reading: a full file, the defaults, and every kind of error with its message
// (file, line, table, key and value named).
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "vedem/core/error.hpp"
#include "vedem/scenario/build.hpp"
#include "vedem/scenario/material_at.hpp"
#include "vedem/scenario/scenario.hpp"

using namespace vedem;
using Catch::Matchers::Contains;

namespace {

namespace fs = std::filesystem;

// A scratch directory with two material files, removed at exit.
struct Scratch {
  fs::path dir;
  Scratch() {
    dir = fs::temp_directory_path() / ("vedem_test_scenario_" + std::to_string(::getpid()));
    fs::create_directories(dir / "mat");
    write("mat/gk.toml",
          "[model]\nkind = \"gk\"\nEm_Pa = 3.4e8\nCm_Pa_s = 3.0e6\n"
          "kelvin = [ { E_Pa = 2.3e8, C_Pa_s = 2.3e5 }, { E_Pa = 1.2e8, C_Pa_s = 1.2e6 } ]\n"
          "[shift]\nkind = \"wlf\"\nTref_C = 30.0\nC1 = 15.0\nC2 = 130.0\n"
          "[dem]\ndelta = 1.91\nalpha = 0.8\n");
    write("mat/burgers.toml",
          "[model]\nkind = \"burgers\"\nEm_Pa = 7.47e7\nCm_Pa_s = 2.53e6\n"
          "kelvin = [ { E_Pa = 1.87e6, C_Pa_s = 1.87e6 } ]\n"
          "[shift]\nkind = \"none\"\nTref_C = 30.0\n");
    write("mat/noshift.toml", "[model]\nkind = \"maxwell\"\nEm_Pa = 1e8\nCm_Pa_s = 1e6\n");
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  void write(const std::string& name, const std::string& text) const {
    std::ofstream(dir / name) << text;
  }
  std::string path(const std::string& name) const { return (dir / name).string(); }
};

const Scratch& scratch() {
  static Scratch s;
  return s;
}

Scenario parse(const std::string& text, bool load = true) {
  return parse_scenario(text, "case.toml", scratch().dir.string(), ScenarioReadOptions{load});
}

// The message of the vedem::Error that parsing `text` throws ("" when none is thrown).
std::string error_of(const std::string& text, bool load = true) {
  try {
    parse(text, load);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

const std::string kMinimal =
    "[specimen]\nkind = \"cubic\"\n"
    "[material]\nfile = \"mat/gk.toml\"\n"
    "[test]\nkind = \"dsr\"\nfreq_Hz = [1.0]\n";

const std::string kFull = R"(description = "every key"
[specimen]
kind = "random"
diameter_m = 4e-3
height_m = 1e-3
particles = 300
diameter_min_m = 0.3e-3
diameter_max_m = 0.4e-3
seed = 7
density_kg_m3 = 2100.0
packing_fraction = 0.5
max_overlap_fraction = 0.01
expansion_stages = 3
file = "built/specimen.txt"
[[specimen.phases]]
name = "aggregate"
volume_fraction = 0.3
seed = 11
[[specimen.phases]]
name = "filler"
volume_fraction = 0.1

[material]
file = "mat/gk.toml"
delta = 2.0
tangential_file = "mat/burgers.toml"
[[material.pairs]]
phase_a = "aggregate"
phase_b = "mastic"
file = "mat/burgers.toml"
delta = 1.5
alpha = 0.5
[[material.pairs]]
phase_a = "filler"
phase_b = "filler"
file = "mat/gk.toml"

[test]
kind = "dsr"
freq_Hz = [0.5, 5, 50.0]
strain = 1e-4
temp_C = 30
cycles = 4
ramp_cycles = 1
samples_per_cycle = 128

[plates]
contact = "elastic"
wall_E_Pa = 1e9
wall_delta = 1.2
wall_alpha = 0.4

[integrator]
kind = "cvode"
rtol = 1e-7
inertia = true
mass_scale = 10.0
linear_solver = "condensed"
max_order = 2

[output]
vtk = true
plots = true
)";

}  // namespace

TEST_CASE("a full scenario file: every key read", "[scenario]") {
  const Scenario s = parse(kFull);
  CHECK(s.source == "case.toml");
  const SpecimenSpec& sp = s.specimen;
  CHECK(sp.kind == SpecimenSpec::Kind::random);
  CHECK(sp.random.diameter_m == 4e-3);
  CHECK(sp.random.height_m == 1e-3);
  CHECK(sp.random.particles == 300);
  CHECK(sp.random.diameter_min_m == 0.3e-3);
  CHECK(sp.random.diameter_max_m == 0.4e-3);
  CHECK(sp.random.seed == 7u);
  CHECK(sp.random.density_kg_m3 == 2100.0);
  CHECK(sp.random.packing_fraction == 0.5);
  CHECK(sp.random.max_overlap_fraction == 0.01);
  CHECK(sp.random.expansion_stages == 3);
  CHECK(sp.file == "built/specimen.txt");
  CHECK(sp.file_path == (scratch().dir / "built/specimen.txt").lexically_normal().string());
  REQUIRE(sp.phases.size() == 2);
  CHECK(sp.phases[0].name == "aggregate");
  CHECK(sp.phases[0].volume_fraction == 0.3);
  CHECK(sp.phases[0].seed == 11u);
  CHECK(sp.phases[1].seed == 11u);  // the first phase's seed
  CHECK(sp.phase_names() == std::vector<std::string>{"mastic", "aggregate", "filler"});

  const MaterialSpec& m = s.material;
  CHECK(m.law.normal.path == scratch().path("mat/gk.toml"));
  REQUIRE(m.law.normal.data);
  CHECK(m.law.normal.data->model.kelvin_count() == 2);
  CHECK(m.law.delta == 2.0);
  CHECK(m.law.delta_source == "scenario");
  REQUIRE(m.law.tangential);
  REQUIRE(m.law.tangential->data);
  CHECK(m.law.tangential->data->model.kind() == "burgers");
  REQUIRE(m.pairs.size() == 2);
  CHECK(m.pairs[0].phase_a == "aggregate");
  CHECK(m.pairs[0].phase_b == "mastic");
  CHECK(m.pairs[0].law.delta == 1.5);
  CHECK(m.pairs[0].law.alpha == 0.5);
  // Not given for the pair: its material's [dem] (delta 1.91, alpha 0.8).
  CHECK(m.pairs[1].law.delta == 1.91);
  CHECK(m.pairs[1].law.delta_source == "material");
  CHECK(m.pairs[1].law.alpha == 0.8);

  const TestSpec& t = s.test;
  CHECK(t.kind == TestKind::dsr);
  CHECK(t.freq_Hz == std::vector<double>{0.5, 5.0, 50.0});
  CHECK(t.strain == 1e-4);
  REQUIRE(t.temp_C);
  CHECK(*t.temp_C == 30.0);
  CHECK(t.cycles == 4);
  CHECK(t.ramp_cycles == 1);
  CHECK(t.samples_per_cycle == 128);
  CHECK(t.mode == PlateMode::torsion);

  CHECK(s.plates.contact == PlateBonding::elastic);
  CHECK(s.plates.wall_E_Pa == 1e9);
  CHECK(s.plates.wall_delta == 1.2);
  CHECK(s.plates.wall_alpha == 0.4);

  CHECK(s.integrator.kind == IntegratorKind::cvode);
  CHECK(s.integrator.rtol == 1e-7);
  CHECK(s.integrator.inertia);
  CHECK(s.integrator.mass_scale == 10.0);
  CHECK(s.integrator.linear_solver == LinearSolverKind::condensed);
  CHECK(s.integrator.max_order == 2);
  CHECK(s.output.vtk);
  CHECK(s.output.plots);

  const nlohmann::json j = scenario_to_json(s);
  CHECK(j["specimen"]["particles"] == 300);
  CHECK(j["material"]["model"] == "I");
  CHECK(j["material"]["pairs"].size() == 2);
  CHECK(j["test"]["freq_Hz"][2] == 50.0);
  CHECK(j["integrator"]["linear_solver"] == "condensed");
  CHECK(j["plates"]["wall_E_Pa"] == 1e9);
}

TEST_CASE("defaults fill everything not required", "[scenario]") {
  const Scenario s = parse(kMinimal);
  const CubicArrayOptions defaults;
  CHECK(s.specimen.kind == SpecimenSpec::Kind::cubic);
  CHECK(s.specimen.cubic.diameter_m == defaults.diameter_m);
  CHECK(s.specimen.cubic.radius_m == defaults.radius_m);
  CHECK(s.specimen.cubic.area == CubicArrayOptions::ContactArea::circle);
  CHECK(s.specimen.file.empty());
  CHECK(s.specimen.phases.empty());
  // delta and alpha from the material's [dem] table.
  CHECK(s.material.law.delta == 1.91);
  CHECK(s.material.law.delta_source == "material");
  CHECK(s.material.law.alpha == 0.8);
  CHECK(s.test.strain == 5e-5);
  REQUIRE(s.test.temp_C);
  CHECK(*s.test.temp_C == 30.0);  // the material's Tref
  CHECK(s.test.cycles == 3);
  CHECK(s.test.ramp_cycles == 2);
  CHECK(s.test.samples_per_cycle == 64);
  CHECK(s.plates.contact == PlateBonding::rigid);
  CHECK(s.integrator.kind == IntegratorKind::cvode);
  CHECK(s.integrator.rtol == 1e-6);
  CHECK(s.integrator.inertia);
  CHECK(s.integrator.mass_scale == 1.0);
  CHECK(s.integrator.linear_solver == LinearSolverKind::klu);
  CHECK(s.integrator.max_order == 5);
  // "direct" names the condensed solver with CHOLMOD; "amg" its multigrid alternative.
  CHECK(parse(kMinimal + "[integrator]\nlinear_solver = \"direct\"\n").integrator.linear_solver ==
        LinearSolverKind::condensed);
  CHECK(parse(kMinimal + "[integrator]\nlinear_solver = \"amg\"\n").integrator.linear_solver ==
        LinearSolverKind::amg);
  CHECK(parse(kMinimal + "[integrator]\nkind = \"frequency\"\nlinear_solver = \"amg\"\n")
            .integrator.linear_solver == LinearSolverKind::amg);
  // The frequency domain has no KLU or condensed system: its choices are named.
  CHECK_THAT(error_of(kMinimal + "[integrator]\nkind = \"frequency\"\nlinear_solver = \"klu\"\n"),
             Contains("linear_solver = \"klu\" must be one of direct, amg"));
  CHECK(s.integrator.safety == 0.5);
  CHECK_FALSE(s.output.vtk);
  CHECK_FALSE(s.output.plots);

  // Without loading the materials: paths only, delta and alpha 1.
  const Scenario p = parse(kMinimal, false);
  CHECK_FALSE(p.material.law.normal.data);
  CHECK(p.material.law.delta == 1.0);
  CHECK(p.material.law.delta_source == "default");
  CHECK_FALSE(p.test.temp_C);
}

TEST_CASE("creep and relaxation: required keys and default output times", "[scenario]") {
  const Scenario c = parse(
      "[specimen]\nkind = \"cubic\"\n[material]\nfile = \"mat/gk.toml\"\n"
      "[test]\nkind = \"creep\"\nstress_Pa = 100.0\nduration_s = 10.0\n");
  CHECK(c.test.kind == TestKind::creep);
  CHECK(*c.test.stress_Pa == 100.0);
  CHECK(*c.test.duration_s == 10.0);
  REQUIRE(c.test.output_times_s.size() == 21);
  CHECK(c.test.output_times_s.front() == Approx(1e-3));
  CHECK(c.test.output_times_s.back() == 10.0);
  CHECK(c.test.output_times_default);
  CHECK(make_system_options(c).drive == PlateDrive::loaded);
  CHECK(c.integrator.max_order == 2);  // the creep default (inertial ringing after the load step)

  const Scenario r = parse(
      "[specimen]\nkind = \"cubic\"\n[material]\nfile = \"mat/gk.toml\"\n"
      "[test]\nkind = \"relaxation\"\nstrain = 1e-3\nduration_s = 5.0\nmode = \"axial\"\n"
      "output_times_s = [0.1, 1, 5]\n");
  CHECK(r.test.mode == PlateMode::axial);
  CHECK(r.test.output_times_s == std::vector<double>{0.1, 1.0, 5.0});
  CHECK_FALSE(r.test.output_times_default);
  CHECK(make_system_options(r).mode == PlateMode::axial);
  CHECK(make_system_options(r).drive == PlateDrive::prescribed);
  CHECK(r.integrator.max_order == 2);

  CHECK_THAT(error_of("[specimen]\nkind = \"cubic\"\n[material]\nfile = \"mat/gk.toml\"\n"
                      "[test]\nkind = \"creep\"\nduration_s = 10.0\n"),
             Contains("case.toml:5: [test] stress_Pa is required"));
  CHECK_THAT(
      error_of("[specimen]\nkind = \"cubic\"\n[material]\nfile = \"mat/gk.toml\"\n"
               "[test]\nkind = \"relaxation\"\nduration_s = 1.0\noutput_times_s = [0.5, 0.2]\n"),
      Contains("case.toml:8: [test] output_times_s[1] = 0.2 must be greater than output_times_s[0] "
               "= 0.5"));
}

TEST_CASE("random specimens: radii instead of diameters (docs/DESIGN.md), not both", "[scenario]") {
  const Scenario s = parse(
      "[specimen]\nkind = \"random\"\nradius_min_m = 1.5e-4\nradius_max_m = 2e-4\n"
      "[material]\nfile = \"mat/gk.toml\"\n[test]\nkind = \"dsr\"\nfreq_Hz = [1.0]\n");
  CHECK(s.specimen.random.diameter_min_m == 3e-4);
  CHECK(s.specimen.random.diameter_max_m == 4e-4);
  CHECK(s.specimen.random.particles == 3642);  // default
  CHECK_THAT(
      error_of("[specimen]\nkind = \"random\"\ndiameter_min_m = 3e-4\nradius_max_m = 2e-4\n"),
      Contains("case.toml:4: [specimen] gives both diameters"));
  CHECK_THAT(
      error_of("[specimen]\nkind = \"random\"\nradius_min_m = 3e-4\nradius_max_m = 2e-4\n"),
      Contains(
          "case.toml:3: [specimen] radius_min_m = 0.0003 must not exceed radius_max_m = 0.0002"));
}

TEST_CASE("read_scenario resolves paths against the scenario's directory", "[scenario]") {
  scratch().write("s.toml", kMinimal);
  const Scenario s = read_scenario(scratch().path("s.toml"));
  CHECK(s.source == scratch().path("s.toml"));
  CHECK(s.material.law.normal.file == "mat/gk.toml");
  CHECK(s.material.law.normal.path == scratch().path("mat/gk.toml"));
  CHECK_THAT(
      [] {
        try {
          read_scenario(scratch().path("absent.toml"));
        } catch (const Error& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      Contains("absent.toml"));
}

TEST_CASE("unknown keys and tables are errors naming them", "[scenario][errors]") {
  CHECK_THAT(error_of(kMinimal + "freqs = [2.0]\n"),
             Contains("case.toml:8: [test] unknown key 'freqs' (allowed: kind, temp_C, freq_Hz"));
  CHECK_THAT(error_of(kMinimal + "[solver]\nkind = \"x\"\n"),
             Contains("case.toml:8: unknown table [solver] (allowed: [specimen], [material]"));
  CHECK_THAT(error_of("colour = 3\n" + kMinimal),
             Contains("case.toml:1: unknown top-level key 'colour'"));
  CHECK_THAT(error_of(kMinimal + "[output]\nvtk = true\nhtml = true\n"),
             Contains("case.toml:10: [output] unknown key 'html'"));
  CHECK_THAT(
      error_of(kMinimal + "[[specimen.phases]]\nname = \"agg\"\nvolume_fraction = 0.2\nsize = 1\n"),
      Contains("case.toml:11: [[specimen.phases]] #1 unknown key 'size'"));
  // A known key that the chosen kind does not use.
  CHECK_THAT(error_of(kMinimal + "stress_Pa = 10.0\n"),
             Contains("case.toml:8: [test] stress_Pa = 10.0 is not used with kind = \"dsr\""));
  CHECK_THAT(
      error_of("[specimen]\nkind = \"cubic\"\nparticles = 10\n[material]\nfile = \"mat/gk.toml\"\n"
               "[test]\nkind = \"dsr\"\nfreq_Hz = [1.0]\n"),
      Contains("case.toml:3: [specimen] particles = 10 is not used with kind = \"cubic\""));
  CHECK_THAT(
      error_of(kMinimal + "[plates]\ncontact = \"rigid\"\nwall_E_Pa = 1e9\n"),
      Contains("case.toml:10: [plates] wall_E_Pa = 1e+09 is not used with contact = \"rigid\""));
  CHECK_THAT(
      error_of(kMinimal + "[integrator]\nkind = \"explicit\"\nrtol = 1e-6\n"),
      Contains("case.toml:10: [integrator] rtol = 1e-06 is not used with kind = \"explicit\""));
}

TEST_CASE("wrong types are errors naming key and value", "[scenario][errors]") {
  CHECK_THAT(error_of(kMinimal + "strain = \"big\"\n"),
             Contains("case.toml:8: [test] strain = \"big\" must be a number"));
  CHECK_THAT(error_of(kMinimal + "cycles = 2.5\n"),
             Contains("case.toml:8: [test] cycles = 2.5 must be an integer"));
  CHECK_THAT(error_of(kMinimal + "[output]\nvtk = \"yes\"\n"),
             Contains("case.toml:9: [output] vtk = \"yes\" must be true or false"));
  CHECK_THAT(error_of("[specimen]\nkind = \"cubic\"\n[material]\nfile = 3\n[test]\nkind = "
                      "\"dsr\"\nfreq_Hz = [1.0]\n"),
             Contains("case.toml:4: [material] file = 3 must be a string"));
  CHECK_THAT(error_of("[specimen]\nkind = \"cubic\"\n[material]\nfile = \"mat/gk.toml\"\n"
                      "[test]\nkind = \"dsr\"\nfreq_Hz = 10.0\n"),
             Contains("case.toml:7: [test] freq_Hz = 10.0 must be an array of numbers"));
  CHECK_THAT(error_of("[specimen]\nkind = \"cubic\"\n[material]\nfile = \"mat/gk.toml\"\n"
                      "[test]\nkind = \"dsr\"\nfreq_Hz = [1.0, \"ten\"]\n"),
             Contains("case.toml:7: [test] freq_Hz[1] = \"ten\" must be a number"));
  CHECK_THAT(error_of("material = \"gk.toml\"\n[specimen]\nkind = \"cubic\"\n"),
             Contains("case.toml:1: [material] must be a table, not material = \"gk.toml\""));
  CHECK_THAT(error_of("specimen = 3\n[material]\nfile = \"mat/gk.toml\"\n"),
             Contains("case.toml:1: [specimen] must be a table, not specimen = 3"));
  CHECK_THAT(
      error_of("[specimen]\nkind = \"cubic\"\nphases = 1\n[material]\nfile = \"mat/gk.toml\"\n"),
      Contains(
          "case.toml:3: [specimen] phases = 1 must be an array of tables ([[specimen.phases]])"));
}

TEST_CASE("values out of range are errors naming key, value and rule", "[scenario][errors]") {
  CHECK_THAT(error_of("[specimen]\nkind = \"cubic\"\n[material]\nfile = \"mat/gk.toml\"\n"
                      "[test]\nkind = \"dsr\"\nfreq_Hz = [1.0,\n  10.0,\n  -5.0]\n"),
             Contains("case.toml:9: [test] freq_Hz[2] = -5 must be positive and finite (Hz)"));
  CHECK_THAT(error_of(kMinimal + "strain = 0.5\n"),
             Contains("case.toml:8: [test] strain = 0.5 must be in (0, 0.1]"));
  CHECK_THAT(error_of(kMinimal + "cycles = 0\n"),
             Contains("case.toml:8: [test] cycles = 0 must be an integer in [1, 100000]"));
  CHECK_THAT(error_of(kMinimal + "[integrator]\nrtol = 0.5\n"),
             Contains("case.toml:9: [integrator] rtol = 0.5 must be in (0, 1e-2]"));
  CHECK_THAT(error_of(kMinimal + "[integrator]\nmax_order = 6\n"),
             Contains("case.toml:9: [integrator] max_order = 6 must be an integer in [1, 5]"));
  CHECK_THAT(
      error_of(
          "[specimen]\nkind = \"cubic\"\nradius_m = -1e-4\n[material]\nfile = \"mat/gk.toml\"\n"),
      Contains("case.toml:3: [specimen] radius_m = -0.0001 must be positive and finite"));
  CHECK_THAT(
      error_of("[specimen]\nkind = \"cubic\"\nradius_m = 2e-3\nheight_m = 1e-3\n"),
      Contains("case.toml:4: [specimen] height_m = 0.001 must be at least 2 radius_m = 0.004"));
  CHECK_THAT(
      error_of("[specimen]\nkind = \"random\"\ndiameter_min_m = 5e-4\ndiameter_max_m = 4e-4\n"),
      Contains("case.toml:3: [specimen] diameter_min_m = 0.0005 must not exceed diameter_max_m = "
               "0.0004"));
  CHECK_THAT(error_of("[specimen]\nkind = \"random\"\nparticles = 0\n"),
             Contains("case.toml:3: [specimen] particles = 0 must be an integer in [1, 10000000]"));
  CHECK_THAT(error_of("[specimen]\nkind = \"random\"\nseed = -1\n"),
             Contains("case.toml:3: [specimen] seed = -1 must be an integer in [0, 4294967295]"));
  CHECK_THAT(error_of(kMinimal + "[material]\n"),
             Contains("case.toml"));  // duplicate table: TOML syntax
  CHECK_THAT(
      error_of(
          "[specimen]\nkind = \"cubic\"\n[[specimen.phases]]\nname = \"a\"\nvolume_fraction = 0.6\n"
          "[[specimen.phases]]\nname = \"b\"\nvolume_fraction = 0.5\n"),
      Contains("case.toml:8: [[specimen.phases]] #2 volume_fraction = 0.5 brings the phases' total "
               "to 1.1"));
  CHECK_THAT(
      error_of("[specimen]\nkind = \"cubic\"\n[[specimen.phases]]\nname = \"a\"\nvolume_fraction = "
               "0.1\nseed = 3\n"
               "[[specimen.phases]]\nname = \"b\"\nvolume_fraction = 0.1\nseed = 4\n"),
      Contains(
          "case.toml:10: [[specimen.phases]] #2 seed = 4 must equal the first phase's seed = 3"));
  CHECK_THAT(
      error_of("[specimen]\nkind = \"cubic\"\n[[specimen.phases]]\nname = \"coarse "
               "agg\"\nvolume_fraction = 0.2\n"),
      Contains(
          "case.toml:4: [[specimen.phases]] #1 name = \"coarse agg\" must not contain whitespace"));
  CHECK_THAT(error_of("[specimen]\nkind = \"cubic\"\n[[specimen.phases]]\nname = "
                      "\"mastic\"\nvolume_fraction = 0.2\n"),
             Contains("case.toml:4: [[specimen.phases]] #1 name = \"mastic\" is the matrix phase"));
  CHECK_THAT(error_of(kMinimal + "[integrator]\nkind = \"cvode\"\ninertia = false\n"),
             Contains("case.toml:10: [integrator] inertia = false needs kind = \"frequency\""));
  CHECK_THAT(
      error_of("[specimen]\nkind = \"cubic\"\n[material]\nfile = \"mat/gk.toml\"\n"
               "[test]\nkind = \"creep\"\nstress_Pa = 1.0\nduration_s = 1.0\n[integrator]\nkind = "
               "\"frequency\"\n"),
      Contains("case.toml:10: [integrator] kind = \"frequency\" gives steady oscillation only"));
}

TEST_CASE("missing required keys and tables are errors naming them", "[scenario][errors]") {
  CHECK_THAT(error_of("[specimen]\nkind = \"cubic\"\n[material]\nfile = "
                      "\"mat/gk.toml\"\n[test]\nkind = \"dsr\"\n"),
             Contains("case.toml:5: [test] freq_Hz is required (an array of frequencies in Hz"));
  CHECK_THAT(
      error_of("[specimen]\ndiameter_m = 8e-3\n"),
      Contains(
          "case.toml:1: [specimen] kind is required (the specimen generator: cubic | random)"));
  CHECK_THAT(error_of("[specimen]\nkind = \"cubic\"\n[material]\ndelta = 1.0\n"),
             Contains("case.toml:3: [material] file is required"));
  CHECK_THAT(error_of("[material]\nfile = \"mat/gk.toml\"\n"),
             Contains("case.toml: [specimen] table is required"));
  CHECK_THAT(error_of("[specimen]\nkind = \"cubic\"\n[material]\nfile = \"mat/gk.toml\"\n"),
             Contains("case.toml: [test] table is required"));
  CHECK_THAT(error_of(kMinimal + "[plates]\ncontact = \"elastic\"\n"),
             Contains("case.toml:8: [plates] wall_E_Pa is required"));
  CHECK_THAT(error_of("[specimen]\nkind = \"cubic\"\n[[specimen.phases]]\nname = \"a\"\n"),
             Contains("case.toml:3: [[specimen.phases]] #1 volume_fraction is required"));
  CHECK_THAT(
      error_of(kMinimal + "[[material.pairs]]\nphase_a = \"mastic\"\nfile = \"mat/gk.toml\"\n"),
      Contains("case.toml:8: [[material.pairs]] #1 phase_b is required"));
}

TEST_CASE("bad enum values are errors naming key, value and choices", "[scenario][errors]") {
  CHECK_THAT(
      error_of("[specimen]\nkind = \"cubic\"\n[material]\nfile = \"mat/gk.toml\"\n[test]\nkind = "
               "\"dsx\"\n"),
      Contains(
          "case.toml:6: [test] kind = \"dsx\" must be one of dsr, uniaxial, creep, relaxation"));
  CHECK_THAT(error_of("[specimen]\nkind = \"hexagonal\"\n"),
             Contains("case.toml:2: [specimen] kind = \"hexagonal\" must be one of cubic, random"));
  CHECK_THAT(error_of("[specimen]\nkind = \"cubic\"\narea = \"oval\"\n"),
             Contains("case.toml:3: [specimen] area = \"oval\" must be one of circle, square"));
  CHECK_THAT(error_of(kMinimal + "[plates]\ncontact = \"glued\"\n"),
             Contains("case.toml:9: [plates] contact = \"glued\" must be one of rigid, elastic"));
  CHECK_THAT(
      error_of(kMinimal + "[integrator]\nkind = \"rk4\"\n"),
      Contains(
          "case.toml:9: [integrator] kind = \"rk4\" must be one of cvode, explicit, frequency"));
  CHECK_THAT(
      error_of(kMinimal + "[integrator]\nlinear_solver = \"lu\"\n"),
      Contains("case.toml:9: [integrator] linear_solver = \"lu\" must be one of klu, condensed, "
               "direct, amg"));
  CHECK_THAT(
      error_of(
          kMinimal +
          "[[material.pairs]]\nphase_a = \"mastic\"\nphase_b = \"sand\"\nfile = \"mat/gk.toml\"\n"),
      Contains("case.toml:10: [[material.pairs]] #1 phase_b = \"sand\" must name a phase of the "
               "specimen (mastic)"));
}

TEST_CASE("material files: read, missing, and the test temperature checked", "[scenario][errors]") {
  CHECK_THAT(error_of("[specimen]\nkind = \"cubic\"\n[material]\nfile = \"mat/absent.toml\"\n"
                      "[test]\nkind = \"dsr\"\nfreq_Hz = [1.0]\n"),
             Contains("case.toml:4: material file \"mat/absent.toml\""));
  // Not loaded: no error for the absent file.
  CHECK(error_of("[specimen]\nkind = \"cubic\"\n[material]\nfile = \"mat/absent.toml\"\n"
                 "[test]\nkind = \"dsr\"\nfreq_Hz = [1.0]\n",
                 false) == "");
  CHECK_THAT(error_of("[specimen]\nkind = \"cubic\"\n[material]\nfile = \"mat/burgers.toml\"\n"
                      "[test]\nkind = \"dsr\"\nfreq_Hz = [1.0]\ntemp_C = 50.0\n"),
             Contains("case.toml:8: material file \"mat/burgers.toml\": [test] temp_C = 50 must "
                      "equal the material's Tref_C = 30"));
  CHECK_THAT(error_of("[specimen]\nkind = \"cubic\"\n[material]\nfile = \"mat/noshift.toml\"\n"
                      "[test]\nkind = \"dsr\"\nfreq_Hz = [1.0]\ntemp_C = 20.0\n"),
             Contains("[test] temp_C = 20 cannot be used: the material has no [shift] table"));
  // WLF: another temperature is fine; without temp_C a material without shift is used as is.
  CHECK_NOTHROW(parse(kMinimal + "temp_C = 40.0\n"));
  CHECK_NOTHROW(
      parse("[specimen]\nkind = \"cubic\"\n[material]\nfile = \"mat/noshift.toml\"\n"
            "[test]\nkind = \"dsr\"\nfreq_Hz = [1.0]\n"));
  CHECK_THAT(error_of("[specimen]\nkind = \"cubic\"\n[material]\nfile = \"mat/gk.toml\"\n"
                      "tangential_file = \"mat/burgers.toml\"\nalpha = 0.5\n[test]\nkind = "
                      "\"dsr\"\nfreq_Hz = [1.0]\n"),
             Contains("case.toml:6: [material] alpha = 0.5 is not used with tangential_file"));
}

TEST_CASE("TOML syntax errors name file, line and column", "[scenario][errors]") {
  CHECK_THAT(error_of("[specimen]\nkind = \n"), Contains("case.toml:2:"));
  CHECK_THAT(error_of("[specimen]\nkind = \n"), Contains("TOML syntax"));
}

TEST_CASE(
    "scenario: a specimen or a run that cannot be made is refused at read time with the key, the "
    "value and the estimate",
    "[scenario][size_guard]") {
  // Cubic lattice index overflow (diameter_m = 1e10 built 4 particles at x = -429496.7 m before).
  const std::string huge = error_of(
      "[specimen]\nkind = \"cubic\"\ndiameter_m = 1e10\n"
      "[material]\nfile = \"mat/gk.toml\"\n[test]\nkind = \"dsr\"\nfreq_Hz = [1.0]\n");
  CHECK_THAT(huge,
             Contains("case.toml:") && Contains("diameter_m = 1e+10") && Contains("particles"));
  const std::string thin = error_of(
      "[specimen]\nkind = \"cubic\"\ndiameter_m = 2.0\nradius_m = 1e-7\nheight_m = 2e-3\n"
      "[material]\nfile = \"mat/gk.toml\"\n[test]\nkind = \"dsr\"\nfreq_Hz = [1.0]\n");
  CHECK_THAT(thin, Contains("radius_m = 1e-07") && Contains("GB"));
  // checkpoint_every_s = 1e-300 over a 1 Hz point (2 + 3 cycles: 5 s simulated): 5e300 checkpoints.
  const std::string ck = error_of(kMinimal + "[run]\ncheckpoint_every_s = 1e-300\n");
  CHECK_THAT(ck, Contains("checkpoint_every_s = 1e-300") && Contains("checkpoints") &&
                     Contains("at most 1e+05"));
  // 1e-4 s over the same 5 s: 5e4 checkpoints, allowed.
  CHECK(error_of(kMinimal + "[run]\ncheckpoint_every_s = 1e-4\n").empty());
}

TEST_CASE("material_at_temperature warns when a table shift is extrapolated",
          "[scenario][material_at]") {
  io::MaterialFile m{GKModel::burgers(1e8, 1e6, 1e7, 1e5), std::nullopt, std::nullopt, std::nullopt,
                     std::nullopt};
  m.shift = ShiftFunction::table({10.0, 46.0, 82.0}, {4.0, 0.0, -2.6});
  CHECK(material_at_temperature(m, 46.0, "[test] temp_C").warnings.empty());
  CHECK(material_at_temperature(m, 82.0, "[test] temp_C").warnings.empty());  // the end itself
  const auto hot = material_at_temperature(m, 200.0, "[test] temp_C");
  REQUIRE(hot.warnings.size() == 1);
  CHECK_THAT(hot.warnings[0],
             Contains("[test] temp_C = 200") && Contains("10 to 82 C") && Contains("extrapolated"));
  CHECK(material_at_temperature(m, 0.0, "--temp").warnings.size() == 1);
  // A WLF shift is a law, not a table: no warning from here.
  m.shift = ShiftFunction::wlf(46.0, 10.0, 120.0);
  CHECK(material_at_temperature(m, 100.0, "--temp").warnings.empty());
}

TEST_CASE(
    "scenario: the packing caps its failure messages advise are keys; a directory is not a "
    "scenario",
    "[scenario]") {
  const Scenario s = parse(
      "[specimen]\nkind = \"random\"\nparticles = 50\nmax_relaxation_iterations = 1234\n"
      "max_placement_attempts = 99\n"
      "[material]\nfile = \"mat/gk.toml\"\n[test]\nkind = \"dsr\"\nfreq_Hz = [1.0]\n");
  CHECK(s.specimen.random.max_relaxation_iterations == 1234);
  CHECK(s.specimen.random.max_placement_attempts == 99);
  CHECK_THAT(
      error_of("[specimen]\nkind = \"random\"\nmax_relaxation_iterations = 0\n"
               "[material]\nfile = \"mat/gk.toml\"\n[test]\nkind = \"dsr\"\nfreq_Hz = [1.0]\n"),
      Contains("max_relaxation_iterations"));
  try {
    read_scenario(scratch().dir.string());
    FAIL("a directory was read as a scenario");
  } catch (const Error& e) {
    CHECK_THAT(std::string(e.what()), Contains("is a directory, not a file"));
  }
}
