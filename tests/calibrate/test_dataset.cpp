// Tests of the measured-data reader: the shipped TFHRC file and small bad files.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "vedem/calibrate/dataset.hpp"
#include "vedem/core/error.hpp"

using namespace vedem;
using namespace vedem::calibrate;

namespace {
const std::string kTfhrc = std::string(VEDEM_SOURCE_DIR) + "/data/tfhrc_ptf_binders_lanes1-5.csv";

std::string error_of(const std::string& text) {
  try {
    parse_dataset(text, "bad.csv");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("dataset: the shipped TFHRC binder file", "[dataset]") {
  const Dataset d = read_dataset(kTfhrc);
  // 5 lanes x (7 temperatures x rep 1 + 3 temperatures x reps 2, 3) x 31 frequencies.
  CHECK(d.points.size() == 5u * (7u + 6u) * 31u);
  const auto mats = d.materials();
  REQUIRE(mats.size() == 5);
  CHECK(mats.front() == "ptf-lane-1");
  CHECK(mats.back() == "ptf-lane-5");
  CHECK(d.temperatures() == std::vector<double>{10, 22, 34, 46, 58, 70, 82});
  CHECK(d.replicates("ptf-lane-3") == std::vector<int>{1, 2, 3});
  CHECK(d.warnings.empty());

  const Dataset one = d.select("ptf-lane-2", {1});
  CHECK(one.points.size() == 7u * 31u);
  const Dataset hot = d.select("ptf-lane-2", {2, 3});
  CHECK(hot.points.size() == 2u * 3u * 31u);
  CHECK(hot.temperatures() == std::vector<double>{58, 70, 82});

  // The first data row of the file, every column read.
  const Measurement& m = d.points.front();
  CHECK(m.material == "ptf-lane-1");
  CHECK(m.rep == 1);
  CHECK(m.T_C == 10.0);
  CHECK(m.omega_rad_s == 0.1);
  CHECK(m.freq_Hz() == Approx(0.1 / (2 * 3.14159265358979)).epsilon(1e-12));
  CHECK(m.kind == ModulusKind::shear);
  CHECK(m.modulus_Pa == 5.41e6);
  CHECK(m.phase_deg == 45.9);
  CHECK(*m.Gp_Pa == 3.77e6);
  CHECK(*m.torque_mNm == 0.383);
  CHECK(m.line == 2);
  CHECK_FALSE(m.inertia_affected);

  CHECK_THROWS_WITH(d.select("ptf-lane-9"),
                    Catch::Contains("no material 'ptf-lane-9'") && Catch::Contains("ptf-lane-1"));
  CHECK_THROWS_WITH(d.select("ptf-lane-1", {4}), Catch::Contains("has no replicate 4"));
  CHECK_THROWS_WITH(d.select(""), Catch::Contains("holds 5 materials"));
}

TEST_CASE("dataset: any column order, freq_Hz, axial rows, comments", "[dataset]") {
  const Dataset d = parse_dataset(
      "# comment before the header\n"
      "phase_deg,Estar_Pa,freq_Hz,T_C\n"
      "30,1e9,1,20\n"
      "# comment between rows\n"
      "35,8e8,0.1,20\n",
      "ok.csv");
  REQUIRE(d.points.size() == 2);
  CHECK(d.points[0].kind == ModulusKind::axial);
  CHECK(d.points[0].omega_rad_s == Approx(2 * 3.14159265358979));
  CHECK(d.points[1].line == 5);
  CHECK(d.points[0].material.empty());
  CHECK(d.points[0].rep == 1);
  CHECK(d.select("").points.size() == 2);  // the one (unnamed) material
}

TEST_CASE("dataset: errors name file, line and column", "[dataset]") {
  const std::string hdr = "material,rep,T_C,omega_rad_s,Gstar_Pa,phase_deg\n";
  CHECK_THAT(
      error_of("material,T_C,Gstar_Pa,phase_deg\nA,10,1e6,40\n"),
      Catch::Contains("bad.csv:1:") && Catch::Contains("missing column freq_Hz or omega_rad_s"));
  CHECK_THAT(error_of("omega_rad_s,Gstar_Pa,phase_deg\n1,1e6,40\n"),
             Catch::Contains("missing column T_C"));
  CHECK_THAT(error_of("T_C,omega_rad_s,phase_deg\n10,1,40\n"),
             Catch::Contains("missing column Gstar_Pa"));
  CHECK_THAT(error_of("T_C,omega_rad_s,Gstar_Pa\n10,1,1e6\n"),
             Catch::Contains("missing column phase_deg"));
  CHECK_THAT(error_of(hdr + "A,1,10,1,1e6,40\nA,1,10,2,abc,40\n"),
             Catch::Contains("bad.csv:3, column 5 (Gstar_Pa): 'abc' is not a finite number"));
  CHECK_THAT(
      error_of(hdr + "A,1,10,1,-5e5,40\n"),
      Catch::Contains("bad.csv:2, column 5 (Gstar_Pa): Gstar_Pa = -500000 must be positive"));
  CHECK_THAT(error_of(hdr + "A,1,10,1,1e6,0\n"),
             Catch::Contains("column 6 (phase_deg): phase_deg = 0 must be in (0, 90]"));
  CHECK_THAT(error_of(hdr + "A,1,10,1,1e6,181\n"),
             Catch::Contains("phase_deg = 181 must be in (0, 90]"));
  CHECK_THAT(error_of(hdr + "A,1,10,1,1e6,40\nA,1,10,1,1.1e6,41\n"),
             Catch::Contains("bad.csv:3: duplicates line 2") && Catch::Contains("rep 1"));
  CHECK_THAT(error_of(hdr + "A,1.5,10,1,1e6,40\n"),
             Catch::Contains("rep = 1.5 must be a positive integer"));
  CHECK_THAT(error_of(hdr + "A,1,,1,1e6,40\n"), Catch::Contains("column 3 (T_C): empty"));
  CHECK_THAT(error_of(hdr + "A,1,10,0,1e6,40\n"),
             Catch::Contains("omega_rad_s = 0 must be positive"));
  CHECK_THAT(error_of("T_C,omega_rad_s,Gstar_Pa,Estar_Pa,phase_deg\n10,1,1e6,2e6,40\n"),
             Catch::Contains("bad.csv:2: fills both Gstar_Pa and Estar_Pa"));
  CHECK_THAT(error_of("T_C,omega_rad_s,Gstar_Pa,Estar_Pa,phase_deg\n10,1,,,40\n"),
             Catch::Contains("needs Gstar_Pa (shear) or Estar_Pa"));
  CHECK_THAT(error_of("T_C,freq_Hz,omega_rad_s,Gstar_Pa,phase_deg\n10,1,1,1e6,40\n"),
             Catch::Contains("must equal 2 pi freq_Hz"));
  CHECK_THAT(error_of("T_C,omega_rad_s,Gstar_Pa,phase_deg,strain_pct\n10,1,1e6,40,-1\n"),
             Catch::Contains("strain_pct = -1 must be non-negative"));
  CHECK_THAT(error_of(hdr), Catch::Contains("no data rows"));
  CHECK_THAT(error_of(hdr + "A,1,10,1,1e6\n"), Catch::Contains("bad.csv:2: row has 5 fields"));
}

TEST_CASE("dataset: a phase above 90 deg is kept, flagged and warned about", "[dataset]") {
  const Dataset d = parse_dataset(
      "T_C,omega_rad_s,Gstar_Pa,phase_deg\n82,1,300,85\n82,100,1.4e4,93.5\n", "inertia.csv");
  REQUIRE(d.points.size() == 2);
  CHECK_FALSE(d.points[0].inertia_affected);
  CHECK(d.points[1].inertia_affected);
  REQUIRE(d.warnings.size() == 1);
  CHECK_THAT(d.warnings[0], Catch::Contains("inertia.csv:3") && Catch::Contains("93.5"));
}

TEST_CASE("dataset: phases that look like radians are warned about, per material and modulus kind",
          "[dataset]") {
  // Material a: phases 1.1-1.3 (radians of 63-74 deg) -> warned. Material b: 60-70 deg -> not.
  const Dataset d = parse_dataset(
      "material,T_C,freq_Hz,Gstar_Pa,phase_deg\n"
      "a,46,1,1e4,1.3\na,46,3,2e4,1.2\na,46,10,4e4,1.1\n"
      "b,46,1,1e4,70\nb,46,3,2e4,65\nb,46,10,4e4,60\n",
      "rad.csv");
  REQUIRE(d.warnings.size() == 1);
  CHECK_THAT(d.warnings[0], Catch::Contains("rad.csv") && Catch::Contains("material 'a'") &&
                                Catch::Contains("radians"));
  // Two points are too few to judge.
  CHECK(parse_dataset("T_C,freq_Hz,Gstar_Pa,phase_deg\n46,1,1e4,1.3\n46,3,2e4,1.2\n", "two.csv")
            .warnings.empty());
}
