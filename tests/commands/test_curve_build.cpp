// The analytic curve (frequency lists, CSV), the material at a temperature, and building a
// specimen with phases and its bond laws from a scenario.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>

#include "vedem/commands/curve.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/csv.hpp"
#include "vedem/io/material_file.hpp"
#include "vedem/scenario/build.hpp"
#include "vedem/scenario/material_at.hpp"
#include "vedem/specimen/specimen_io.hpp"

using namespace vedem;
using Catch::Matchers::Contains;

namespace {

std::string error_of_spec(const std::string& text) {
  try {
    parse_frequency_spec(text);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

io::MaterialFile material(const std::string& extra = "") {
  return io::parse_material_toml(
      "[model]\nkind = \"burgers\"\nEm_Pa = 7.47e7\nCm_Pa_s = 2.53e6\n"
      "kelvin = [ { E_Pa = 1.87e6, C_Pa_s = 1.87e6 } ]\n" +
          extra,
      "m.toml");
}

}  // namespace

TEST_CASE("frequency lists: comma list and LO:HI:N", "[curve]") {
  CHECK(parse_frequency_spec("0.1,1,10") == std::vector<double>{0.1, 1.0, 10.0});
  CHECK(parse_frequency_spec(" 2 , 3e1 ") == std::vector<double>{2.0, 30.0});
  const auto f = parse_frequency_spec("0.01:100:5");
  REQUIRE(f.size() == 5);
  CHECK(f[0] == 0.01);
  CHECK(f[1] == Approx(0.1).epsilon(1e-14));
  CHECK(f[2] == Approx(1.0).epsilon(1e-14));
  CHECK(f[4] == 100.0);
  CHECK(parse_frequency_spec("1:2:2") == std::vector<double>{1.0, 2.0});
}

TEST_CASE("bad frequency lists name the option, the value and the rule", "[curve][errors]") {
  CHECK_THAT(error_of_spec("1,abc"),
             Contains("--freq-hz = \"1,abc\": item 2 \"abc\" must be a positive finite frequency"));
  CHECK_THAT(error_of_spec("1,-2"), Contains("item 2 \"-2\" must be a positive finite frequency"));
  CHECK_THAT(error_of_spec("1,,2"), Contains("item 2 \"\" must be a positive"));
  CHECK_THAT(error_of_spec("1:10:1"), Contains("--freq-hz = \"1:10:1\": N = 1 must be at least 2"));
  CHECK_THAT(error_of_spec("10:1:5"), Contains("LO = 10 must be less than HI = 1"));
  CHECK_THAT(error_of_spec("1:1:5"), Contains("LO = 1 must be less than HI = 1"));
  CHECK_THAT(error_of_spec("0:1:5"), Contains("LO = \"0\" must be a positive finite frequency"));
  CHECK_THAT(error_of_spec("1:x:5"), Contains("HI = \"x\" must be a positive finite frequency"));
  CHECK_THAT(error_of_spec("1:10:2.5"), Contains("N = \"2.5\" must be a whole number"));
  CHECK_THAT(error_of_spec("1:10"), Contains("needs exactly three fields"));
  CHECK_THAT(error_of_spec(""), Contains("--freq-hz = \"\": must be a list"));
}

TEST_CASE("curve CSV: columns and values of the model", "[curve]") {
  const GKModel m = material().model;
  const std::string text = curve_csv(m, {0.1, 10.0});
  const io::CsvTable t = io::parse_csv(text, "curve");
  REQUIRE(t.header == std::vector<std::string>{"freq_Hz", "omega_rad_s", "Gstar_Pa", "phase_deg",
                                               "Gp_Pa", "Gpp_Pa", "Jp_1_Pa", "Jpp_1_Pa"});
  REQUIRE(t.rows.size() == 2);
  const auto& r = t.rows[1].fields;
  const double w = 2.0 * kPi * 10.0;
  CHECK(std::stod(r[0]) == 10.0);
  CHECK(std::stod(r[1]) == w);
  CHECK(std::stod(r[2]) == m.modulus_abs_Pa(w));
  CHECK(std::stod(r[3]) == m.phase_deg(w));
  CHECK(std::stod(r[4]) == m.storage_Pa(w));
  CHECK(std::stod(r[5]) == m.loss_Pa(w));
  CHECK(std::stod(r[6]) == m.compliance(w).real());
  CHECK(std::stod(r[7]) == -m.compliance(w).imag());
  CHECK(std::stod(r[7]) > 0.0);
}

TEST_CASE("material at a temperature: shift, vertical shift and the rules", "[curve]") {
  const io::MaterialFile wlf =
      material("[shift]\nkind = \"wlf\"\nTref_C = 30.0\nC1 = 15.0\nC2 = 130.0\n");
  const auto at = material_at_temperature(wlf, 40.0, "--temp");
  CHECK(at.aT == Approx(std::pow(10.0, -15.0 * 10.0 / 140.0)));
  const double w = 3.0;
  CHECK(at.model.modulus_abs_Pa(w) == Approx(wlf.model.modulus_abs_Pa(at.aT * w)).epsilon(1e-13));
  CHECK(material_at_temperature(wlf, std::nullopt, "--temp").aT == 1.0);

  const io::MaterialFile vert = material(
      "[shift]\nkind = \"wlf\"\nTref_C = 30.0\nC1 = 15.0\nC2 = 130.0\n"
      "[shift.vertical]\nT_C = [30.0, 50.0]\nlog10_bT = [0.0, -0.2]\n");
  const auto v = material_at_temperature(vert, 50.0, "--temp");
  CHECK(v.bT == Approx(std::pow(10.0, -0.2)));
  CHECK(v.model.modulus_abs_Pa(w) ==
        Approx(v.bT * vert.model.modulus_abs_Pa(v.aT * w)).epsilon(1e-13));

  auto error_of = [](const io::MaterialFile& m, double T) {
    try {
      material_at_temperature(m, T, "--temp");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK_THAT(error_of(material(), 40.0),
             Contains("--temp = 40 cannot be used: the material has no [shift] table"));
  CHECK_THAT(error_of(material("[shift]\nkind = \"none\"\nTref_C = 30.0\n"), 31.0),
             Contains("--temp = 31 must equal the material's Tref_C = 30"));
  CHECK(error_of(material("[shift]\nkind = \"none\"\nTref_C = 30.0\n"), 30.0).empty());
  CHECK_THAT(error_of(wlf, -120.0),
             Contains("--temp = -120 is outside the material's shift function"));
}

TEST_CASE("scenario phases: assigned by volume through the specimen module, deterministic",
          "[build]") {
  CubicArrayOptions o;
  o.diameter_m = 2.0e-3;
  o.height_m = 1.0e-3;
  o.radius_m = 1.0e-4;
  Specimen a = make_cubic_array(o), b = make_cubic_array(o);
  const std::vector<PhaseSpec> phases{{"aggregate", 0.3, 5}, {"filler", 0.1, 5}};
  assign_scenario_phases(a, phases);
  assign_scenario_phases(b, phases);
  const auto fa = phase_volume_fractions(a);
  REQUIRE(fa.size() == 3);
  CHECK(a.phase_names == std::vector<std::string>{"mastic", "aggregate", "filler"});
  const double one = 1.0 / a.particles.size();  // equal spheres: one particle's share
  CHECK(std::abs(fa[1] - 0.3) <= 0.5 * one + 1e-12);
  CHECK(std::abs(fa[2] - 0.1) <= 0.5 * one + 1e-12);
  CHECK(fa[0] + fa[1] + fa[2] == Approx(1.0));
  bool same = true;
  for (std::size_t i = 0; i < a.particles.size(); ++i)
    same = same && a.particles[i].phase == b.particles[i].phase;
  CHECK(same);
  assign_scenario_phases(a, {});
  CHECK(phase_volume_fractions(a) == std::vector<double>{1.0});
}

TEST_CASE("build_specimen and make_bond_materials from a scenario", "[build]") {
  Scenario s;
  s.source = "case.toml";
  s.specimen.kind = SpecimenSpec::Kind::cubic;
  s.specimen.cubic.diameter_m = 1.6e-3;
  s.specimen.cubic.height_m = 0.8e-3;
  s.specimen.cubic.radius_m = 1e-4;
  s.specimen.phases = {{"aggregate", 0.25, 3}};
  s.material.law.normal =
      MaterialRef{"m.toml", "m.toml",
                  material("[shift]\nkind = \"wlf\"\nTref_C = 30.0\nC1 = 15.0\nC2 = 130.0\n")};
  s.material.law.delta = 1.9;
  PairSpec pair{"aggregate", "aggregate", {}};
  pair.law.normal = MaterialRef{"m.toml", "m.toml", material()};
  pair.law.delta = 3.0;
  s.material.pairs.push_back(pair);
  s.test.temp_C = 40.0;

  const BuiltSpecimen b = build_specimen(s);
  CHECK(b.specimen.particles.size() == 148);
  CHECK(b.specimen.bonds.size() == 351);
  CHECK_FALSE(b.packing);
  REQUIRE(b.phase_volume_fraction.size() == 2);

  // The pair's material has no shift: a temperature is refused, naming the rule.
  CHECK_THROWS_WITH(make_bond_materials(s, b.specimen),
                    Contains("cannot be used: the material has no [shift] table"));
  s.material.pairs[0].law.normal.data = s.material.law.normal.data;
  const BondMaterials m = make_bond_materials(s, b.specimen);
  const double aT = std::pow(10.0, -15.0 * 10.0 / 140.0);
  CHECK(m.get(0, 0).delta == 1.9);
  CHECK(m.get(0, 1).delta == 1.9);
  CHECK(m.get(1, 1).delta == 3.0);
  CHECK(m.get(0, 0).normal.Cm_Pa_s() == Approx(2.53e6 * aT));

  const SystemOptions so = make_system_options(s);
  CHECK(so.mode == PlateMode::torsion);
  CHECK(so.drive == PlateDrive::prescribed);
  CHECK(so.plates == PlateBonding::rigid);
}

TEST_CASE("[specimen] file: the specimen is read, and must agree with kind and phases", "[build]") {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("vedem_test_build_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Scenario s;
  s.source = "case.toml";
  s.specimen.cubic.diameter_m = 1.6e-3;
  s.specimen.cubic.height_m = 0.8e-3;
  s.specimen.cubic.radius_m = 1e-4;
  s.specimen.phases = {{"aggregate", 0.25, 3}};
  const BuiltSpecimen built = build_specimen(s);
  write_specimen(built.specimen, (dir / "specimen.txt").string());

  s.specimen.file = "specimen.txt";
  s.specimen.file_path = (dir / "specimen.txt").string();
  const BuiltSpecimen read = build_specimen(s);
  CHECK(read.from_file);
  CHECK(read.specimen.particles.size() == built.specimen.particles.size());
  CHECK(read.specimen.phase_names == built.specimen.phase_names);
  CHECK(read.phase_volume_fraction == built.phase_volume_fraction);

  s.specimen.phases = {{"sand", 0.25, 3}};
  CHECK_THROWS_WITH(
      build_specimen(s),
      Contains("case.toml: [specimen] file = \"specimen.txt\": has phases (mastic, aggregate)"));
  s.specimen.phases.clear();
  s.specimen.kind = SpecimenSpec::Kind::random;
  CHECK_THROWS_WITH(build_specimen(s),
                    Contains("holds a \"cubic\" specimen but kind = \"random\""));
  std::error_code ec;
  fs::remove_all(dir, ec);
}
