// Plausibility warnings (issue 20, item 7), non-finite results (item 6) and the --replicates
// message (item 10), through the vedem program as a user runs it: a warning goes on stderr, also
// under --quiet, and into the JSON "warnings" array; an inf never reaches a result file.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "program.hpp"
#include "vedem/core/constants.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/io/material_file.hpp"
#include "vedem/rheology/gk_model.hpp"
#include "vedem/rheology/shift.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;

namespace {

struct Result {
  int status = -1;
  std::string out, err;
};

Result run(const std::string& args, const fs::path& dir) {
  const std::string out = (dir / "stdout.txt").string(), err = (dir / "stderr.txt").string();
  Result r;
  r.status =
      vedem::testing::sh(vedem::testing::vedem_program() + " " + args + " >" + out + " 2>" + err);
  r.out = vedem::io::read_text_file(out);
  r.err = vedem::io::read_text_file(err);
  return r;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("vedem_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

nlohmann::json read_json(const fs::path& p) {
  return nlohmann::json::parse(vedem::io::read_text_file(p.string()));
}

// A Burgers material whose table shift was fitted at 10, 46 and 82 C (Tref 46 C).
fs::path table_shift_material(const fs::path& dir) {
  vedem::io::MaterialFile m{vedem::GKModel::burgers(1e8, 1e6, 1e7, 1e5), std::nullopt, std::nullopt,
                            std::nullopt, std::nullopt};
  m.shift = vedem::ShiftFunction::table({10.0, 46.0, 82.0}, {4.0, 0.0, -2.6});
  const fs::path p = dir / "table_shift.toml";
  vedem::io::write_material_file(p.string(), m);
  return p;
}

}  // namespace

TEST_CASE("fit: phases that look like radians give a warning on stderr and in fit.json",
          "[warnings][fit]") {
  const fs::path dir = fresh_dir("warn_fit");
  // Lane 1 of the TFHRC data with its phases converted to radians (values near 0.8).
  std::ifstream in(std::string(VEDEM_SOURCE_DIR) + "/data/tfhrc_ptf_binders_lanes1-5.csv");
  std::ofstream csv(dir / "radians.csv");
  csv << "material,rep,T_C,omega_rad_s,Gstar_Pa,phase_deg\n";
  std::string line;
  std::getline(in, line);  // header
  int rows = 0;
  while (std::getline(in, line)) {
    if (line.rfind("ptf-lane-1,", 0) != 0) continue;
    std::stringstream ss(line);
    std::string f[6];
    for (auto& x : f) std::getline(ss, x, ',');
    csv << f[0] << ',' << f[1] << ',' << f[2] << ',' << f[3] << ',' << f[4] << ','
        << std::stod(f[5]) * vedem::kRadPerDeg << '\n';
    ++rows;
  }
  csv.close();
  REQUIRE(rows > 20);
  // --quiet: nothing on stdout, the warning still on stderr (it is a problem with the input).
  const Result r = run("--quiet fit --data " + (dir / "radians.csv").string() +
                           " --model burgers --no-plots --out " + (dir / "out").string(),
                       dir);
  REQUIRE(r.status == 0);
  CHECK(r.out.empty());
  CHECK_THAT(r.err, Contains("vedem fit: warning: ") && Contains("look like radians"));
  const auto fit = read_json(dir / "out" / "fit.json");
  REQUIRE(fit["warnings"].size() == 1);
  CHECK_THAT(fit["warnings"][0].get<std::string>(), Contains("look like radians"));
  const auto summary = read_json(dir / "out" / "summary.json");
  CHECK(summary["results"]["warnings"] == fit["warnings"]);
  fs::remove_all(dir);
}

TEST_CASE("curve: a table shift extrapolated beyond its temperatures gives a warning on stderr",
          "[warnings][curve]") {
  const fs::path dir = fresh_dir("warn_curve");
  const fs::path mat = table_shift_material(dir);
  const std::string base =
      "curve --material " + mat.string() + " --freq-hz 1,10 --out " + (dir / "c.csv").string();
  const Result hot = run(base + " --temp 200", dir);
  REQUIRE(hot.status == 0);
  CHECK_THAT(hot.err, Contains("vedem curve: warning: ") && Contains("--temp = 200") &&
                          Contains("10 to 82 C") && Contains("extrapolated"));
  const Result inside = run(base + " --temp 30", dir);
  REQUIRE(inside.status == 0);
  CHECK(inside.err.empty());
  fs::remove_all(dir);
}

TEST_CASE("simulate: an extrapolated test temperature is listed once in summary.json warnings",
          "[warnings][simulate]") {
  const fs::path dir = fresh_dir("warn_simulate");
  const fs::path mat = table_shift_material(dir);
  std::ofstream(dir / "s.toml")
      << "[specimen]\nkind = \"cubic\"\ndiameter_m = 1.6e-3\nheight_m = 0.8e-3\nradius_m = 1e-4\n"
         "area = \"circle\"\ndensity_kg_m3 = 2000.0\n"
         "[material]\nfile = \""
      << mat.filename().string()
      << "\"\n[test]\nkind = \"dsr\"\nfreq_Hz = [1.0, 10.0]\nstrain = 5e-5\n"
         "temperatures_C = [150.0, 200.0, 30.0]\n"
         "[plates]\ncontact = \"rigid\"\n[integrator]\nkind = \"frequency\"\n"
         "[output]\nvtk = false\nplots = false\n";
  const Result r = run(
      "--quiet simulate " + (dir / "s.toml").string() + " --out " + (dir / "out").string(), dir);
  REQUIRE(r.status == 0);
  const auto summary = read_json(dir / "out" / "summary.json");
  // 150 C and 200 C extrapolate (one warning each, not one per item), 30 C does not.
  REQUIRE(summary["warnings"].size() == 2);
  CHECK_THAT(summary["warnings"][0].get<std::string>(),
             Contains("150") && Contains("extrapolated"));
  CHECK_THAT(summary["warnings"][1].get<std::string>(),
             Contains("200") && Contains("extrapolated"));
  CHECK_THAT(r.err, Contains("vedem simulate: warning: ") && Contains("200"));
  fs::remove_all(dir);
}

TEST_CASE("curve: a frequency whose 2 pi f is not finite is refused, nothing is written",
          "[finite][curve]") {
  const fs::path dir = fresh_dir("finite_curve");
  const fs::path mat = table_shift_material(dir);
  const fs::path out = dir / "c.csv";
  const Result r =
      run("curve --material " + mat.string() + " --freq-hz 1e308 --out " + out.string(), dir);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("--freq-hz") && Contains("1e+308") && Contains("not finite"));
  CHECK(!fs::exists(out));
  const Result range =
      run("curve --material " + mat.string() + " --freq-hz 1:1e308:3 --out " + out.string(), dir);
  CHECK(range.status == 1);
  CHECK_THAT(range.err, Contains("HI = 1e+308") && Contains("not finite"));
  CHECK(!fs::exists(out));
  fs::remove_all(dir);
}

TEST_CASE("fit: --replicates 0 names the option, the value and the rule", "[cli][fit]") {
  const fs::path dir = fresh_dir("replicates0");
  const std::string data = std::string(VEDEM_SOURCE_DIR) + "/data/tfhrc_ptf_binders_lanes1-5.csv";
  const Result r = run("fit --data " + data + " --material ptf-lane-1 --replicates 0 --out " +
                           (dir / "out").string(),
                       dir);
  CHECK(r.status != 0);
  CHECK_THAT(r.err, Contains("--replicates") && Contains("0") && Contains(">= 1"));
  CHECK(r.err.size() < 300);  // not CLI11's bound of the largest double (309 digits)
  CHECK(!fs::exists(dir / "out"));
  fs::remove_all(dir);
}
