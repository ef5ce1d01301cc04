// Tests of the AMPT summary reader (ampt_summary.hpp) and of --data globs (data_files.hpp): files
// written in the accepted layout from a known law, read back and fitted; malformed files refused
// with file:line and the rule.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "synthetic.hpp"
#include "vedem/calibrate/ampt_summary.hpp"
#include "vedem/calibrate/data_files.hpp"
#include "vedem/calibrate/fit_material.hpp"
#include "vedem/core/error.hpp"

using namespace vedem;
using namespace vedem::calibrate;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

const ShiftFunction kWlf = ShiftFunction::wlf(21.0, 13.0, 120.0);

void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

// One summary file of specimen `id` at target T0 from the mixture truth (1 % / 0.2 deg noise).
std::string summary_text(const std::string& id, int rep, double T0, bool material_key) {
  const GKModel truth = testing::mixture_truth();
  std::ostringstream o, E, P, T;
  o << "Test Information,,,,,,\nOperator,lab\n"
    << (material_key ? "Material,MixA\n" : "")
    << "Date,2026-01-01\n\nSpecimen information,,,,,,\nSpecimen ID," << id
    << "\nAir voids (%),7.1\n\nTest results summary,,,,,,\nFrequency";
  E << "Dynamic modulus (MPa)";
  P << "Phase angle (Degrees)";
  T << "Average temperature (C)";
  const auto& f = testing::ampt_freqs_Hz();
  for (std::size_t k = 0; k < f.size(); ++k) {
    o << "," << f[k] << " Hz";
    const double Tk = testing::jittered(T0, rep, static_cast<int>(k), 0.4);
    const double wr = kWlf.aT(Tk) * 2.0 * kPi * f[k];
    const double u = std::sin(3.7 * (rep * 100 + T0 + static_cast<double>(k)));
    E << "," << truth.modulus_abs_Pa(wr) * (1.0 + 0.01 * u) / 1e6;
    P << "," << truth.phase_deg(wr) + 0.2 * std::cos(5.3 * (rep * 10 + T0 + k));
    T << "," << Tk;
  }
  o << "\n"
    << E.str() << "\nStandard error (%),1,1,1,1,1,1\n"
    << P.str() << "\n"
    << T.str() << "\n";
  return o.str();
}

fs::path write_set(const std::string& name, bool material_key) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (int s = 1; s <= 3; ++s)
    for (double T0 : {4.0, 21.0, 37.0})
      write(dir / ("MixA_S" + std::to_string(s) + "_" + std::to_string(static_cast<int>(T0)) +
                   "C_Sum.csv"),
            summary_text("S" + std::to_string(s), s, T0, material_key));
  write(dir / "notes.txt", "not data\n");
  return dir;
}

}  // namespace

TEST_CASE("AMPT summaries: a glob of 9 files read as axial rows and fitted back to the law",
          "[ampt]") {
  const fs::path dir = write_set("vedem_test_ampt", true);
  std::string description;
  const Dataset d = read_measured_data((dir / "*_Sum.csv").string(), &description);
  REQUIRE(d.points.size() == 9 * 6);
  CHECK(d.materials() == std::vector<std::string>{"MixA"});
  CHECK(d.replicates("MixA") == std::vector<int>{1, 2, 3});
  CHECK_THAT(description, Contains("9 AMPT summary file(s)") && Contains("rep 1 = specimen S1") &&
                              Contains("name the material in Test Information"));
  for (const auto& p : d.points) {
    CHECK(p.kind == ModulusKind::axial);
    CHECK(p.modulus_Pa > 1e7);  // MPa x 1e6 (the truth spans about 80 MPa to 25 GPa)
  }
  FitOptions o;
  o.shift = "wlf";
  o.Tref_C = 21.0;
  const FitResult r = fit_material(d, o);
  CHECK(r.modulus == "axial");
  CHECK(r.per_temperature.size() == 3);
  CHECK(r.overall.Gstar_pct < 1.5);  // noise 1 %
  CHECK(r.overall.phase_deg < 0.5);  // noise 0.2 deg
  const GKModel truth = testing::mixture_truth();
  for (double T : {4.0, 21.0, 37.0})
    for (double f : {0.1, 1.0, 25.0}) {
      const double wt = kWlf.aT(T) * 2 * kPi * f, wf = r.shift.aT(T) * 2 * kPi * f;
      CHECK(std::abs(r.model.modulus_abs_Pa(wf) / truth.modulus_abs_Pa(wt) - 1.0) < 0.03);
      CHECK(std::abs(r.model.phase_deg(wf) - truth.phase_deg(wt)) < 0.6);
    }
}

TEST_CASE("AMPT summaries: the material from the files' common stem prefix", "[ampt]") {
  const fs::path dir = write_set("vedem_test_ampt_stem", false);
  std::string description;
  const Dataset d = read_measured_data((dir / "MixA_S?_*C_Sum.csv").string(), &description);
  CHECK(d.materials() == std::vector<std::string>{"MixA"});
  CHECK_THAT(description, Contains("the common prefix of the file names"));
  // one file, not a glob: detected by its first line
  const Dataset one = read_measured_data((dir / "MixA_S2_21C_Sum.csv").string());
  CHECK(one.points.size() == 6);
  CHECK(one.points.front().T_C > 20.5);
}

TEST_CASE("AMPT summaries: malformed files are refused with file:line and the rule", "[ampt]") {
  const fs::path dir = fs::temp_directory_path() / "vedem_test_ampt_bad";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string good = summary_text("S1", 1, 21.0, true);
  auto refused = [&](const std::string& text, const std::string& what) {
    const fs::path p = dir / "x_Sum.csv";
    write(p, text);
    CHECK_THROWS_WITH(read_measured_data(p.string()), Contains(p.string()) && Contains(what));
  };
  auto replace = [&](std::string from, std::string to) {
    std::string t = good;
    const auto k = t.find(from);
    REQUIRE(k != std::string::npos);
    return t.replace(k, from.size(), to);
  };
  refused(replace("Specimen ID,S1\n", ""), "no 'Specimen ID,<id>' line");
  refused(replace("Phase angle (Degrees)", "Phase (rad)"), "no row 'Phase angle (Degrees)'");
  refused(replace("Frequency,25 Hz", "Frequency,25"), ":11: the first line of 'Test results");
  refused(replace("Operator,lab", "Operator,lab,extra"),
          ":2: a line of section 'Test Information'");
  refused(replace("Specimen information,,,,,,\n", ""), "out of order");
  refused(replace("Average temperature (C),", "Average temperature (C),x"),
          "is not a finite decimal number");
  std::string long_row = good;
  const auto k = long_row.find("Average temperature (C),");
  long_row.replace(k, long_row.find('\n', k) - k, "Average temperature (C),1,2,3,4,5,6,7");
  refused(long_row, ":15: row 'Average temperature (C)' has 7 values; the frequency header has 6");
  // a glob whose files are not all AMPT summaries
  write(dir / "y_Sum.csv", "T_C,freq_Hz,Estar_Pa,phase_deg\n21,1,1e9,20\n");
  write(dir / "x_Sum.csv", good);
  CHECK_THROWS_WITH(read_measured_data((dir / "*_Sum.csv").string()),
                    Contains("y_Sum.csv:1") && Contains("not an AMPT summary"));
  CHECK_THROWS_WITH(read_measured_data((dir / "*_None.csv").string()), Contains("no file matches"));
}
