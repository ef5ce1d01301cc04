// The `vedem` program itself, when it is built next to this test (same build directory): exit
// status, the one-line error "vedem <cmd>: error: ..." on stderr, and no output left by bad input.
// Each test fails when the program is missing (program.hpp).
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "program.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/rheology/gk_model.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

using vedem::testing::vedem_program;

struct Result {
  int status = -1;
  std::string out, err;
};

// Runs the program with `args` (already quoted for the shell), capturing stdout and stderr.
Result run(const std::string& program, const std::string& args, const fs::path& dir) {
  const std::string out = (dir / "stdout.txt").string(), err = (dir / "stderr.txt").string();
  const std::string cmd = program + " " + args + " >" + out + " 2>" + err;
  Result r;
  r.status = vedem::testing::sh(cmd);
  r.out = vedem::io::read_text_file(out);
  r.err = vedem::io::read_text_file(err);
  return r;
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace

TEST_CASE("the vedem program: commands run, bad input is one line on stderr and leaves nothing",
          "[cli]") {
  const std::string vedem = vedem_program();
  const fs::path dir = fs::temp_directory_path() / ("vedem_test_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string src = VEDEM_SOURCE_DIR;

  // fit of the seed 002 M-0 curve: files, and the summary on stdout.
  Result r = run(vedem,
                 "fit --data " + src +
                     "/data/seed002_gk_params.csv --material M-0 --tref 30 --model burgers "
                     "--no-plots --out " +
                     (dir / "fit").string(),
                 dir);
  CHECK(r.status == 0);
  CHECK_THAT(r.out, Contains("overall: |G*|"));
  CHECK_THAT(r.err, Contains("vedem fit: fitting"));  // the progress line
  CHECK(fs::exists(dir / "fit" / "material.toml"));
  // ... read back by vedem curve unchanged.
  r = run(vedem,
          "curve --material " + (dir / "fit" / "material.toml").string() +
              " --freq-hz 1,10 --out " + (dir / "curve.csv").string(),
          dir);
  CHECK(r.status == 0);
  CHECK(fs::exists(dir / "curve.csv"));
  // --quiet: nothing on stdout or stderr.
  r = run(vedem,
          "--quiet fit --data " + src +
              "/data/seed002_gk_params.csv --material M-0 --tref 30 --model burgers "
              "--no-plots --out " +
              (dir / "fit_q").string(),
          dir);
  CHECK(r.status == 0);
  CHECK(r.out.empty());
  CHECK(r.err.empty());

  // Bad input: exit status 1, one line naming what was wrong, no output directory.
  r = run(vedem,
          "fit --data " + src + "/data/seed002_gk_params.csv --material M-0 --tref 40 --out " +
              (dir / "bad_fit").string(),
          dir);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("vedem fit: error: ") && Contains("--tref = 40 must be"));
  CHECK(lines(r.err) == 1);
  CHECK(!fs::exists(dir / "bad_fit"));

  // --replicates and --refine-shifts reach the fit (echoed in fit.json); a replicate 0 is refused.
  r = run(vedem,
          "fit --data " + src +
              "/data/tfhrc_ptf_binders_lanes1-5.csv --material ptf-lane-1 --model gk:4 "
              "--replicates 1,2 --refine-shifts --no-plots --out " +
              (dir / "fit_rep").string(),
          dir);
  REQUIRE(r.status == 0);
  {
    const auto j =
        nlohmann::json::parse(vedem::io::read_text_file((dir / "fit_rep" / "fit.json").string()));
    CHECK(j["inputs"]["replicates"] == nlohmann::json::array({1, 2}));
    CHECK(j["inputs"]["refine_shifts"] == true);
  }
  r = run(vedem,
          "fit --data " + src +
              "/data/tfhrc_ptf_binders_lanes1-5.csv --material ptf-lane-1 --replicates 0 "
              "--out " +
              (dir / "bad_rep").string(),
          dir);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("--replicates"));
  CHECK(!fs::exists(dir / "bad_rep"));

  std::ofstream(dir / "bad.toml")
      << "[specimen]\nkind = \"cubic\"\ndiameter_m = 0.8e-3\nheight_m = 0.6e-3\n"
         "radius_m = 1e-4\n[material]\nfile = \""
      << src
      << "/examples/materials/seed002_M-0_30C_burgers.toml\"\n[test]\nkind = \"dsr\"\n"
         "freq_Hz = [1.0, -2.0]\n[integrator]\nkind = \"frequency\"\n";
  for (const char* cmd : {"simulate", "specimen"}) {
    r = run(vedem,
            std::string(cmd) + " " + (dir / "bad.toml").string() + " --out " +
                (dir / "bad_out").string(),
            dir);
    CHECK(r.status == 1);
    CHECK_THAT(r.err, StartsWith(std::string("vedem ") + cmd + ": error: ") &&
                          Contains("bad.toml:") && Contains("freq_Hz"));
    CHECK(lines(r.err) == 1);
    CHECK(!fs::exists(dir / "bad_out"));
  }
  r = run(vedem, "simulate", dir);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("vedem simulate: error:"));
  fs::remove_all(dir);
}

TEST_CASE("the vedem program caps OpenMP at one thread unless OMP_THREAD_LIMIT is set", "[cli]") {
  const std::string vedem = vedem_program();
  const fs::path dir = fs::temp_directory_path() / ("vedem_test_omp_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // bench.json records the environment the benchmark ran in; the quick frequency section is the
  // cheapest command that writes it (a 500-particle specimen, well under a second here).
  auto limit_seen = [&](const std::string& env) {
    const fs::path out = dir / "bench";
    fs::remove_all(out);
    const Result r = run(env + " " + vedem,
                         "--quiet bench --quick --sections frequency --out " + out.string(), dir);
    INFO(r.err);
    REQUIRE(r.status == 0);
    return nlohmann::json::parse(vedem::io::read_text_file(
        (out / "bench.json").string()))["machine"]["OMP_THREAD_LIMIT"]
        .get<std::string>();
  };
  CHECK(limit_seen("env -u OMP_THREAD_LIMIT") == "1");  // set by the program before libgomp starts
  CHECK(limit_seen("env OMP_THREAD_LIMIT=2") == "2");   // the user's value is kept
  fs::remove_all(dir);
}

TEST_CASE("vedem diagnose: the uniaxial DEM's budget and errors are of |E*|, the dsr DEM's of |G*|",
          "[cli][diagnose]") {
  const std::string vedem = vedem_program();
  const fs::path dir =
      fs::temp_directory_path() / ("vedem_test_cli_diag_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Shear and axial sweeps (|E*| = 3 |G*|) of a Burgers law at 20, 30, 40 C, 13 frequencies 0.1-100
  // Hz each, with a deterministic scatter of about 0.5 % and 0.1 deg; a 148-particle cubic array
  // for each test (1.4 s in all here).
  const vedem::GKModel m = vedem::GKModel::burgers(7.47e7, 2.53e6, 1.87e6, 1.87e6);
  std::string csv = "material,rep,T_C,freq_Hz,Gstar_Pa,Estar_Pa,phase_deg\n";
  int k = 0;
  for (const bool axial : {false, true})
    for (double T : {20.0, 30.0, 40.0})
      for (int i = 0; i <= 12; ++i, ++k) {
        const double f = std::pow(10.0, -1.0 + 3.0 * i / 12.0);
        const double wr =
            vedem::omega_from_hz(f) * std::pow(10.0, -8.0 * (T - 30.0) / (100.0 + T - 30.0));
        const std::string mod = vedem::format_value((axial ? 3.0 : 1.0) * m.modulus_abs_Pa(wr) *
                                                    (1.0 + 0.005 * std::sin(7.3 * k)));
        csv += "mix,1," + vedem::format_value(T) + "," + vedem::format_value(f) + "," +
               (axial ? "" : mod) + "," + (axial ? mod : "") + "," +
               vedem::format_value(m.phase_deg(wr) + 0.1 * std::cos(5.1 * k)) + "\n";
      }
  std::ofstream(dir / "data.csv") << csv;
  for (const char* kind : {"dsr", "uniaxial"})
    std::ofstream(dir / (std::string(kind) + ".toml"))
        << "[specimen]\nkind = \"cubic\"\ndiameter_m = 1.6e-3\nheight_m = 0.8e-3\nradius_m = 1e-4\n"
           "density_kg_m3 = 2000.0\n[material]\nfile = \"unused.toml\"\n[test]\nkind = \""
        << kind << "\"\nfreq_Hz = [1.0]\n[integrator]\nkind = \"frequency\"\n";
  const Result r =
      run(vedem,
          "diagnose --data " + (dir / "data.csv").string() + " --model burgers --dem " +
              (dir / "dsr.toml").string() + " --dem " + (dir / "uniaxial.toml").string() +
              " --no-plots --out " + (dir / "out").string(),
          dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
  const std::size_t dsr = r.out.find("  DEM " + (dir / "dsr.toml").string()),
                    uni = r.out.find("  DEM uniaxial " + (dir / "uniaxial.toml").string());
  REQUIRE(dsr != std::string::npos);
  REQUIRE(uni != std::string::npos);
  REQUIRE(dsr < uni);
  const std::string dsr_lines = r.out.substr(dsr, uni - dsr), uni_lines = r.out.substr(uni);
  for (const char* line :
       {"budget: model form ", "DEM homogenisation ", "DEM baseline ", "DEM extended "}) {
    INFO(line);
    CHECK_THAT(dsr_lines, Contains(std::string(line) + "|G*| "));
    CHECK_THAT(uni_lines, Contains(std::string(line) + "|E*| "));
  }
  CHECK_THAT(uni_lines, !Contains("|G*|"));
  fs::remove_all(dir);
}
