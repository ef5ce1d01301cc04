// Tests of vedem_io: atomic writes, CSV tables, the material file (round trip and every error).
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/io/csv.hpp"
#include "vedem/io/material_file.hpp"

using namespace vedem;
using namespace vedem::io;
namespace fs = std::filesystem;

namespace {

fs::path scratch_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("vedem_test_io_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Runs parse_material_toml on `text` and returns the error message ("" when it parsed).
std::string material_error(const std::string& text) {
  try {
    parse_material_toml(text, "m.toml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

const char* kBase =
    "[model]\nkind = \"gk\"\nEm_Pa = 3.4e8\nCm_Pa_s = 3.0e6\n"
    "kelvin = [ { E_Pa = 2.3e8, C_Pa_s = 2.3e5 }, { E_Pa = 1.2e8, C_Pa_s = 1.2e6 } ]\n";

}  // namespace

TEST_CASE("write_file_atomic replaces the file and leaves no temporary behind", "[io]") {
  const fs::path d = scratch_dir("atomic");
  const std::string p = (d / "out.txt").string();
  write_file_atomic(p, "first\n");
  CHECK(read_text_file(p) == "first\n");
  write_file_atomic(p, "second, longer content\n");
  CHECK(read_text_file(p) == "second, longer content\n");
  int files = 0;
  for (const auto& e : fs::directory_iterator(d)) {
    (void)e;
    ++files;
  }
  CHECK(files == 1);  // the temporary was renamed, not left over
  CHECK_THROWS_WITH(write_file_atomic((d / "no_such_dir" / "x.txt").string(), "x"),
                    Catch::Contains("cannot write") && Catch::Contains("no_such_dir"));
  CHECK_THROWS_WITH(read_text_file((d / "missing.txt").string()), Catch::Contains("missing.txt"));
}

TEST_CASE("CSV: comments, quotes, line numbers and malformed rows", "[io]") {
  const std::string text =
      "# a comment\n"
      "a, b ,c\n"
      "\n"
      "1,\"x, y\",3\n"
      "  # indented comment\n"
      "4,\"say \"\"hi\"\"\",6\n";
  const CsvTable t = parse_csv(text, "t.csv");
  CHECK(t.header_line == 2);
  REQUIRE(t.header.size() == 3);
  CHECK(t.header[1] == "b");
  REQUIRE(t.rows.size() == 2);
  CHECK(t.rows[0].line == 4);
  CHECK(t.rows[0].fields[1] == "x, y");
  CHECK(t.rows[1].line == 6);
  CHECK(t.rows[1].fields[1] == "say \"hi\"");
  CHECK(t.column("c") == std::optional<std::size_t>(2));
  CHECK_FALSE(t.column("d"));

  CHECK_THROWS_WITH(parse_csv("a,b\n1,2,3\n", "t.csv"),
                    Catch::Contains("t.csv:2:") && Catch::Contains("3 fields"));
  CHECK_THROWS_WITH(parse_csv("a,a\n", "t.csv"), Catch::Contains("'a' twice"));
  CHECK_THROWS_WITH(parse_csv("# only\n", "t.csv"), Catch::Contains("no header"));
  CHECK_THROWS_WITH(parse_csv("a,b\n\"1,2\n", "t.csv"), Catch::Contains("t.csv:2: unterminated"));

  CHECK(parse_finite_double("1e3") == Approx(1000.0));
  CHECK_FALSE(parse_finite_double("1e3x"));
  CHECK_FALSE(parse_finite_double("nan"));
  CHECK_FALSE(parse_finite_double("inf"));
  CHECK_FALSE(parse_finite_double(""));
  CHECK_FALSE(parse_finite_double("1e999"));
  CHECK(csv_field("a,b") == "\"a,b\"");
  CHECK(csv_field("plain") == "plain");
}

TEST_CASE("material file: the DESIGN example reads with the right values", "[io]") {
  const std::string text =
      std::string(kBase) + "[shift]\nkind = \"wlf\"\nTref_C = 30.0\nC1 = 15.0\nC2 = 130\n";
  const MaterialFile m = parse_material_toml(text, "m.toml");
  CHECK(m.model.kind() == "gk");
  CHECK(m.model.Em_Pa() == 3.4e8);
  CHECK(m.model.Cm_Pa_s() == 3.0e6);
  REQUIRE(m.model.kelvin_count() == 2);
  CHECK(m.model.kelvin()[1].C_Pa_s == 1.2e6);
  REQUIRE(m.shift);
  CHECK(m.shift->kind() == ShiftFunction::Kind::wlf);
  CHECK(m.shift->C2_C() == 130.0);  // an integer in the file reads as a double
  CHECK_FALSE(m.vertical);
  CHECK_FALSE(m.dem);
}

TEST_CASE("material file: round trip of every section is exact", "[io]") {
  const GKModel model = GKModel::generalized_kelvin(
      3.4e8, 3.0e6, {{2.3e8, 2.3e5}, {1.2e8, 1.2e6}, {1.0 / 3.0, 7.123456789012345e-3}});
  MaterialFile mf{model, ShiftFunction::table({10, 22, 34, 46}, {3.1, 1.7, 0.55, -0.4}),
                  VerticalShift{{10, 22, 34, 46}, {0.01, -0.02, 0.0, 0.125}}, DemFactors{1.91, 0.4},
                  Provenance{}};
  mf.provenance->source_file = "data/x \"quoted\".csv";
  mf.provenance->material = "ptf-lane-1";
  mf.provenance->modulus = "shear";
  mf.provenance->note = "line1\nline2";
  mf.provenance->err_Gstar_pct = 1.25;
  mf.provenance->err_phase_deg = 0.3;

  const fs::path d = scratch_dir("roundtrip");
  const std::string p = (d / "material.toml").string();
  write_material_file(p, mf);
  const MaterialFile r = read_material_file(p);

  CHECK(r.model.kind() == "gk");
  CHECK(r.model.Em_Pa() == mf.model.Em_Pa());
  CHECK(r.model.Cm_Pa_s() == mf.model.Cm_Pa_s());
  REQUIRE(r.model.kelvin_count() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(r.model.kelvin()[i].E_Pa == mf.model.kelvin()[i].E_Pa);  // bit-exact
    CHECK(r.model.kelvin()[i].C_Pa_s == mf.model.kelvin()[i].C_Pa_s);
  }
  REQUIRE(r.shift);
  CHECK(r.shift->kind() == ShiftFunction::Kind::table);
  CHECK(r.shift->table_log10_aT() == mf.shift->table_log10_aT());
  CHECK(r.shift->Tref_C() == mf.shift->Tref_C());
  REQUIRE(r.vertical);
  CHECK(r.vertical->log10_bT == mf.vertical->log10_bT);
  REQUIRE(r.dem);
  CHECK(*r.dem->delta == 1.91);
  CHECK(*r.dem->alpha == 0.4);
  REQUIRE(r.provenance);
  CHECK(r.provenance->source_file == mf.provenance->source_file);
  CHECK(r.provenance->note == "line1\nline2");
  CHECK(*r.provenance->err_Gstar_pct == 1.25);
  CHECK_FALSE(r.provenance->err_phase_pct);
  // Writing what was read gives the same text.
  CHECK(material_toml(r) == material_toml(mf));

  // The other model kinds and shift kinds.
  for (const GKModel& g : {GKModel::burgers(1e8, 1e6, 2e7, 3e5), GKModel::maxwell(1e8, 1e6),
                           GKModel::kelvin_voigt(1e6, 1e4), GKModel::solid(1e8, {{1e7, 1e5}})}) {
    for (const ShiftFunction& s : {ShiftFunction::wlf(30, 15, 130),
                                   ShiftFunction::arrhenius(50, 2e5), ShiftFunction::none(20)}) {
      const MaterialFile x{g, s, std::nullopt, std::nullopt, std::nullopt};
      const MaterialFile y = parse_material_toml(material_toml(x), "x.toml");
      CHECK(y.model.kind() == g.kind());
      CHECK(y.model.compliance(3.0) == g.compliance(3.0));
      CHECK(y.shift->kind() == s.kind());
      CHECK(y.shift->log10_aT(s.Tref_C() + 7.0 * (s.kind() != ShiftFunction::Kind::none)) ==
            s.log10_aT(s.Tref_C() + 7.0 * (s.kind() != ShiftFunction::Kind::none)));
    }
  }
}

TEST_CASE("material file: unknown keys and bad values name file, line, key, value and rule",
          "[io]") {
  const std::string base(kBase);
  // Unknown keys anywhere.
  CHECK_THAT(material_error(base + "colour = 3\n"),
             Catch::Contains("m.toml:6:") && Catch::Contains("unknown key 'colour'"));
  CHECK_THAT(material_error(base + "[extra]\nx = 1\n"), Catch::Contains("unknown key 'extra'"));
  CHECK_THAT(
      material_error("[model]\nkind = \"burgers\"\nEm_Pa = 1e8\nCm_Pa_s = 1e6\n"
                     "kelvin = [ { E_Pa = 1e7, C_Pa_s = 1e5, tau = 3 } ]\n"),
      Catch::Contains("m.toml:5:") && Catch::Contains("[model] kelvin[0] unknown key 'tau'"));
  CHECK_THAT(
      material_error(base + "[shift]\nkind = \"arrhenius\"\nTref_C = 30\nEa_J_mol = 2e5\nC1 = 3\n"),
      Catch::Contains("m.toml:10:") &&
          Catch::Contains("unknown key 'C1' for kind = \"arrhenius\""));
  CHECK_THAT(material_error(base + "[dem]\ndelta = 1.9\nbeta = 2\n"),
             Catch::Contains("unknown key 'beta'"));
  CHECK_THAT(material_error(base + "[provenance]\nauthor = \"x\"\n"),
             Catch::Contains("unknown key 'author'"));
  CHECK_THAT(material_error(base + "[shift]\nkind = \"none\"\nTref_C = 30\n[shift.vertical]\n"
                                   "T_C = [30]\nlog10_bT = [0]\nb = 1\n"),
             Catch::Contains("[shift.vertical] unknown key 'b'"));

  // Values.
  CHECK_THAT(material_error("[model]\nkind = \"gk\"\nEm_Pa = -3\nCm_Pa_s = 1e6\n"),
             Catch::Contains("m.toml:3: [model] Em_Pa = -3 must be positive and finite"));
  CHECK_THAT(material_error("[model]\nkind = \"gk\"\nEm_Pa = 1e8\nCm_Pa_s = \"big\"\n"),
             Catch::Contains("m.toml:4: [model] Cm_Pa_s must be a number"));
  CHECK_THAT(material_error("[model]\nkind = \"gk\"\nEm_Pa = 1e8\nCm_Pa_s = inf\n"),
             Catch::Contains("Cm_Pa_s = inf must be positive and finite"));
  CHECK_THAT(material_error("[model]\nkind = \"gk\"\nEm_Pa = 1e8\nCm_Pa_s = 1e6\n"
                            "kelvin = [ { E_Pa = 1e7, C_Pa_s = 0 } ]\n"),
             Catch::Contains("m.toml:5: [model] kelvin[0] C_Pa_s = 0 must be positive and finite"));
  CHECK_THAT(material_error("[model]\nkind = \"gk\"\nEm_Pa = 1e8\nCm_Pa_s = 1e6\n"
                            "kelvin = [ { E_Pa = 1e7 } ]\n"),
             Catch::Contains("kelvin[0] needs C_Pa_s"));
  CHECK_THAT(material_error("[model]\nkind = \"spring\"\nEm_Pa = 1e8\n"),
             Catch::Contains("m.toml:2: [model] kind = \"spring\" must be one of"));
  CHECK_THAT(material_error("[model]\nkind = \"burgers\"\nEm_Pa = 1e8\nCm_Pa_s = 1e6\n"),
             Catch::Contains("needs exactly 1 kelvin element, has 0"));
  CHECK_THAT(material_error("[model]\nkind = \"gk\"\nEm_Pa = 1e8\n"),
             Catch::Contains("needs Cm_Pa_s"));
  CHECK_THAT(material_error("[model]\nkind = \"solid_gk\"\nEm_Pa = 1e8\nCm_Pa_s = 1\n"
                            "kelvin = [ { E_Pa = 1e7, C_Pa_s = 1 } ]\n"),
             Catch::Contains("has no free dashpot"));
  CHECK_THAT(material_error("[shift]\nkind = \"wlf\"\n"), Catch::Contains("no [model] table"));
  CHECK_THAT(material_error(base + "[shift]\nkind = \"wlf\"\nTref_C = 30\nC1 = 15\n"),
             Catch::Contains("[shift] needs C2"));
  CHECK_THAT(material_error(base + "[shift]\nkind = \"wlf\"\nTref_C = 30\nC1 = 15\nC2 = -1\n"),
             Catch::Contains("m.toml:10: [shift] C2 = -1 must be positive and finite"));
  CHECK_THAT(
      material_error(base + "[shift]\nkind = \"table\"\nT_C = [10, 20]\nlog10_aT = [1, 2]\n"),
      Catch::Contains("log10_aT[1] = 2 must be less than"));
  CHECK_THAT(material_error(base + "[shift]\nkind = \"table\"\nT_C = [10, 20]\nlog10_aT = [1, -1]\n"
                                   "Tref_C = 14\n"),
             Catch::Contains("Tref_C = 14 must equal") && Catch::Contains("(15)"));
  CHECK_THAT(
      material_error(base + "[shift]\nkind = \"table\"\nT_C = [10, \"x\"]\nlog10_aT = [1, -1]\n"),
      Catch::Contains("[shift] T_C[1] must be a number"));
  CHECK_THAT(material_error(base + "[shift]\nkind = \"none\"\nTref_C = 30\n[shift.vertical]\n"
                                   "T_C = [30, 20]\nlog10_bT = [0, 1]\n"),
             Catch::Contains("T_C[1] = 20 must be greater than"));
  CHECK_THAT(material_error(base + "[dem]\ndelta = 0\n"),
             Catch::Contains("m.toml:7: [dem] delta = 0 must be positive and finite"));
  CHECK_THAT(material_error(base + "[provenance]\nerr_Gstar_pct = -1\n"),
             Catch::Contains("err_Gstar_pct = -1 must be non-negative"));
  CHECK_THAT(material_error(base + "[provenance]\nmodulus = \"torsion\"\n"),
             Catch::Contains("must be \"shear\" or \"axial\""));
  CHECK_THAT(material_error("[model\nkind = 1\n"),
             Catch::Contains("m.toml:1:") && Catch::Contains("TOML syntax"));
  CHECK(material_error(base).empty());
}

TEST_CASE(
    "CSV: a UTF-8 byte-order mark keeps the first column name, Latin-1 is refused with file, line "
    "and column, hexadecimal is no number",
    "[io][encoding]") {
  const CsvTable t = parse_csv("\xEF\xBB\xBFmaterial,T_C\nbinder,46\n", "bom.csv");
  REQUIRE(t.header.size() == 2);
  CHECK(t.header[0] == "material");  // not "\xEF\xBB\xBFmaterial"
  CHECK(t.column("material") == std::optional<std::size_t>(0));

  // "Caf\xE9" is Latin-1 for the UTF-8 "Caf\xC3\xA9": refused at line 2, column 4.
  CHECK_THROWS_WITH(
      parse_csv("material,T_C\nCaf\xE9,46\n", "latin1.csv"),
      Catch::Contains("latin1.csv:2:4:") && Catch::Contains("0xE9") && Catch::Contains("UTF-8"));
  CHECK(parse_csv("material,T_C\nCaf\xC3\xA9,46\n", "utf8.csv").rows[0].fields[0] == "Caf\xC3\xA9");

  // The same rules for a file on disk (read_text_file decodes every text file vedem reads).
  const fs::path d = scratch_dir("encoding");
  {
    std::ofstream f(d / "latin1.csv", std::ios::binary);
    f << "material,T_C\n# comment\nb\xE9,46\n";
  }
  CHECK_THROWS_WITH(read_csv_file((d / "latin1.csv").string()),
                    Catch::Contains("latin1.csv:3:2:") && Catch::Contains("0xE9"));

  CHECK_FALSE(parse_finite_double("0x10"));  // strtod alone reads 16
  CHECK_FALSE(parse_finite_double("0x1p3"));
  CHECK_FALSE(parse_finite_double("infinity"));
  CHECK(parse_finite_double("-1.5E-3") == Approx(-1.5e-3));
  CHECK(parse_finite_double("+2") == Approx(2.0));
}
