// `vedem diagnose` end to end (run_diagnose, commands/diagnose.hpp) on small synthetic data:
// Burgers sweeps at 3 temperatures with a WLF shift and a small deterministic scatter. The files
// and the diagnosis.json contract (baseline, ranked causes with id/evidence/where/score, extended,
// gain); with --dem on a tiny cubic scenario, the dem section and its error budget; a bad --dem
// scenario is refused before anything is written.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "diagnose_test_files.hpp"
#include "vedem/commands/diagnose.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/rheology/gk_model.hpp"
#include "vedem/run/plot.hpp"

using namespace vedem;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

using testing::TempDir;
using testing::write;

// Burgers data at 20, 30, 40 C (WLF-like shift, Tref 30 C), 13 frequencies 0.1-100 Hz each, with a
// deterministic scatter of about 0.5 % in |G*| and 0.1 deg in phase.
std::string synthetic_csv() {
  const GKModel m = GKModel::burgers(7.47e7, 2.53e6, 1.87e6, 1.87e6);
  std::string csv = "material,T_C,freq_Hz,Gstar_Pa,phase_deg\n";
  int k = 0;
  for (double T : {20.0, 30.0, 40.0}) {
    const double log10_aT = -8.0 * (T - 30.0) / (100.0 + T - 30.0);
    for (int i = 0; i <= 12; ++i, ++k) {
      const double f = std::pow(10.0, -1.0 + 3.0 * i / 12.0);
      const double wr = omega_from_hz(f) * std::pow(10.0, log10_aT);
      csv += "mix," + format_value(T) + "," + format_value(f) + "," +
             format_value(m.modulus_abs_Pa(wr) * (1.0 + 0.005 * std::sin(7.3 * k))) + "," +
             format_value(m.phase_deg(wr) + 0.1 * std::cos(5.1 * k)) + "\n";
    }
  }
  return csv;
}

// A tiny cubic DSR scenario: 0.8 mm x 0.6 mm, radius 0.1 mm, rigid plates. Its material file is
// named but not read by diagnose (and need not exist).
std::string tiny_dem_scenario(const TempDir& d, const std::string& integrator) {
  return testing::dem_scenario(
      d, "dem.toml",
      "[specimen]\nkind = \"cubic\"\ndiameter_m = 0.8e-3\nheight_m = 0.6e-3\nradius_m = 1e-4\n"
      "density_kg_m3 = 2000.0\n",
      "dsr", integrator);
}

DiagnoseRunOptions options(const TempDir& d) {
  write(d.file("data.csv"), synthetic_csv());
  DiagnoseRunOptions o = testing::diagnose_options(d, "burgers");
  o.diagnose.material = "mix";
  o.diagnose.Tref_C = 30.0;
  return o;
}

}  // namespace

TEST_CASE("run_diagnose: files and the diagnosis.json contract on synthetic Burgers data",
          "[commands][diagnose]") {
  TempDir d("diag_macro");
  const DiagnoseRunOptions o = options(d);
  const DiagnoseRun run = run_diagnose(o);
  for (const char* f : {"diagnosis.json", "report.md", "points.csv", "curves.csv", "summary.json"})
    CHECK(fs::exists(fs::path(o.out_dir) / f));
  const auto j = nlohmann::json::parse(io::read_text_file(o.out_dir + "/diagnosis.json"));
  CHECK(j["command"] == "diagnose");
  {
    // summary.json: the headline of diagnosis.json, with the inputs and the wall time.
    const auto sj = nlohmann::json::parse(io::read_text_file(o.out_dir + "/summary.json"));
    CHECK(sj["command"] == "diagnose");
    CHECK(sj["status"] == "complete");
    CHECK(sj["inputs"] == j["inputs"]);
    CHECK(sj["results"]["baseline"] == j["baseline"]["errors"]);
    CHECK(sj["results"]["named_cause"] == j["causes"][0]["id"]);
    CHECK(sj["wall_s"].get<double>() > 0.0);
  }
  REQUIRE(j.contains("baseline"));
  CHECK(j["baseline"]["errors"]["n"].get<int>() == 39);
  // The data are the Burgers law with 0.5 % / 0.1 deg of scatter: the baseline fits to about that.
  CHECK(j["baseline"]["errors"]["Gstar_pct"].get<double>() < 1.0);
  CHECK(j["baseline"]["errors"]["phase_deg"].get<double>() < 0.3);
  REQUIRE(j["causes"].is_array());
  REQUIRE(!j["causes"].empty());
  for (const auto& c : j["causes"]) {
    CHECK(c.contains("id"));
    CHECK(c.contains("evidence"));
    CHECK(c.contains("where"));
    CHECK(c.contains("score"));
  }
  CHECK(j["causes"][0]["id"].get<std::string>() == run.diagnosis.causes.front().id);
  CHECK(j.contains("extended"));
  CHECK(j["gain"]["Gstar_pct"]["before"].get<double>() ==
        j["baseline"]["errors"]["Gstar_pct"].get<double>());
  CHECK(j["gain"]["Gstar_pct"]["after"].get<double>() ==
        j["extended"]["errors"]["Gstar_pct"].get<double>());
  CHECK(!j.contains("dem"));
  CHECK(!run.dem);
}

TEST_CASE(
    "run_diagnose --dem: DEM baseline, error budget and the extended law through the same DEM",
    "[commands][diagnose][dem]") {
  TempDir d("diag_dem");
  DiagnoseRunOptions o = options(d);
  o.dem_scenario = tiny_dem_scenario(d, "kind = \"frequency\"\ninertia = true");
  const DiagnoseRun run = run_diagnose(o);
  REQUIRE(run.dem);
  const auto j = nlohmann::json::parse(io::read_text_file(o.out_dir + "/diagnosis.json"));
  REQUIRE(j.contains("dem"));
  const auto& dem = j["dem"];
  CHECK(dem["scenario"] == o.dem_scenario);
  CHECK(dem["particles"].get<std::size_t>() == run.dem->particles);
  CHECK(run.dem->particles > 0);
  CHECK(dem["delta"].get<double>() > 0.0);
  for (const char* k : {"baseline", "extended", "budget", "gain"}) CHECK(dem.contains(k));
  for (const char* k :
       {"model_form", "dem_homogenisation", "integration", "signal_reading", "total"})
    CHECK(dem["budget"].contains(k));

  // Model form is the macro law against the data over the same (all shear) points: the baseline's
  // own errors, the same sums in another order (round-off).
  const auto& mb = run.diagnosis.baseline.quality.errors;
  const auto& mf = run.dem->baseline.model_form;
  CHECK(mf.n == mb.n);
  CHECK(mf.Gstar_pct == Approx(mb.Gstar_pct).epsilon(1e-9));
  CHECK(mf.phase_pct == Approx(mb.phase_pct).epsilon(1e-9));
  CHECK(mf.phase_deg == Approx(mb.phase_deg).epsilon(1e-9));
  CHECK(dem["budget"]["model_form"]["Gstar_pct"].get<double>() == mf.Gstar_pct);

  // DEM homogenisation: one law in every bond and rigid plates make the quasi-static DEM the law
  // itself once delta is calibrated (the identity, docs/DESIGN.md section 1); the one departure is
  // the specimen's inertia, of relative size at most about rho w^2 H^2 / |G*|. Largest here: rho =
  // 2000 kg/m^3, w = 2 pi 100 Hz, H = 0.6 mm, |G*| >= 1e5 Pa (the softest point is ~3e5
  // Pa): 2.8e-6. The largest point error must stay below it, in |G*| (as %) and in phase (as deg of
  // a relative imaginary part); the round-off of the sparse solves and of delta is ~1e-12. Measured
  // (27 particles): max 9.3e-6 % in |G*| and 3.2e-6 deg in phase, against bounds of 2.8e-4 % and
  // 1.6e-4 deg.
  const double rho = 2000.0, w = omega_from_hz(100.0), H = 0.6e-3, Gmin = 1e5;
  const double eps = rho * w * w * H * H / Gmin;
  const auto& h = run.dem->baseline.dem_vs_law;
  CHECK(h.n == 39);
  CHECK(h.max_Gstar_pct < 100.0 * eps);
  CHECK(h.max_phase_deg < eps * 180.0 / kPi);
  const auto& he = run.dem->extended.dem_vs_law;
  CHECK(he.max_Gstar_pct < 100.0 * eps);
  CHECK(he.max_phase_deg < eps * 180.0 / kPi);
  // So the DEM's error against the data is the model form's to within the homogenisation error.
  CHECK(std::abs(run.dem->baseline.dem_vs_data.Gstar_pct - mf.Gstar_pct) <= h.max_Gstar_pct + 1e-9);
  // delta is a property of the specimen for one law (the same for the baseline and extended laws
  // to round-off) and frequency independent.
  CHECK(run.dem->extended.delta == Approx(run.dem->baseline.delta).epsilon(1e-9));
  CHECK(run.dem->baseline.delta_spread == 0.0);  // one frequency
  // Frequency-domain integrator: integration is exact, signal reading not measured.
  CHECK(!run.dem->integration.measured);
  CHECK(dem["budget"]["integration"]["errors"]["Gstar_pct"].get<double>() == 0.0);
  CHECK(dem["budget"]["signal_reading"]["measured"].get<bool>() == false);
  // 3 isotherms x 10 solves (13 frequencies each, 10 chosen) + 1 for delta.
  CHECK(run.dem->baseline.solves == 31);
  CHECK(run.dem->baseline.per_temperature.size() == 3);
  const std::string report = io::read_text_file(o.out_dir + "/report.md");
  CHECK_THAT(report, Contains("## DEM"));
  CHECK_THAT(report,
             Contains("| T (C) | macro baseline | DEM baseline | macro extended | DEM extended |"));
}

TEST_CASE(
    "run_diagnose --dem with cvode: integration and signal reading measured against the exact "
    "answer",
    "[commands][diagnose][dem]") {
  TempDir d("diag_dem_cvode");
  DiagnoseRunOptions o = options(d);
  o.dem_scenario = tiny_dem_scenario(d, "kind = \"cvode\"\nrtol = 1e-6");
  o.plots = true;
  const DiagnoseRun run = run_diagnose(o);
  REQUIRE(run.dem);
  // The error budget as a table and (with gnuplot) a plot: model form, DEM homogenisation,
  // integration, signal reading and the total, |G*| % and phase deg.
  {
    const std::string csv = io::read_text_file(o.out_dir + "/error_budget.csv");
    CHECK_THAT(csv, Contains("model form,") && Contains("DEM homogenisation,") &&
                        Contains("integration (cvode),") && Contains("signal reading,") &&
                        Contains("total (DEM vs data),"));
    // gnuplot is installed by scripts/install-deps.sh: a missing one fails here, not skips.
    REQUIRE(gnuplot_png_terminal());
    INFO(run.plot_note);
    CHECK(fs::exists(fs::path(o.out_dir) / "diagnose_error_budget.png"));
    CHECK(fs::file_size(fs::path(o.out_dir) / "diagnose_error_budget.png") > 1000);
  }
  const auto& ic = run.dem->integration;
  REQUIRE(ic.measured);
  CHECK(ic.integrator == "cvode");
  // The lowest and highest frequency of the 30 C isotherm.
  REQUIRE(ic.freq_Hz.size() == 2);
  CHECK(ic.freq_Hz[0] == Approx(0.1));
  CHECK(ic.freq_Hz[1] == Approx(100.0));
  CHECK(ic.error.n == 2);
  // A time-domain point is read once its last two cycles agree to cycle_tolerance = 1e-3 (relative
  // amplitude, rad of phase), so it cannot be trusted beyond that: 0.1 % and 0.057 deg. CVODE at
  // rtol 1e-6 lands far inside (measured 3.4e-4 % and 2.4e-4 deg).
  CHECK(ic.error.max_Gstar_pct < 0.1);
  CHECK(ic.error.max_phase_deg < 1e-3 * 180.0 / kPi);
  CHECK(ic.max_cycle_amplitude_change <= 1e-3);
  const auto j = nlohmann::json::parse(io::read_text_file(o.out_dir + "/diagnosis.json"));
  CHECK(j["dem"]["budget"]["integration"]["measured"].get<bool>());
  CHECK(j["dem"]["budget"]["signal_reading"]["measured"].get<bool>());
  CHECK(j["dem"]["budget"]["integration"]["errors"]["n"].get<int>() == 2);
}

TEST_CASE("run_diagnose --dem: a bad scenario is named and nothing is written",
          "[commands][diagnose][dem]") {
  TempDir d("diag_dem_bad");
  DiagnoseRunOptions o = options(d);
  SECTION("missing file") {
    o.dem_scenario = d.file("nowhere.toml");
    CHECK_THROWS_WITH(run_diagnose(o), Contains("nowhere.toml"));
  }
  SECTION("unknown key") {
    o.dem_scenario = tiny_dem_scenario(d, "kind = \"frequency\"\ninertia = true\nbogus = 1");
    CHECK_THROWS_WITH(run_diagnose(o), Contains("dem.toml") && Contains("bogus"));
  }
  SECTION("not a DSR test") {
    const std::string path = d.file("creep.toml");
    write(path,
          "[specimen]\nkind = \"cubic\"\ndiameter_m = 0.8e-3\nheight_m = 0.6e-3\nradius_m = 1e-4\n"
          "[material]\nfile = \"unused.toml\"\n[test]\nkind = \"creep\"\nstress_Pa = "
          "100.0\nduration_s = 1.0\n"
          "[integrator]\nkind = \"cvode\"\n");
    o.dem_scenario = path;
    CHECK_THROWS_WITH(run_diagnose(o), Contains("creep.toml") && Contains("dsr"));
  }
  CHECK(!fs::exists(o.out_dir));
}

TEST_CASE("run_diagnose --replicates: only the listed replicates, a missing one refused",
          "[commands][diagnose]") {
  TempDir d("diag_reps");
  // The synthetic data twice, the second copy labelled replicate 2 and 1.5x stiffer: with both
  // the replicates disagree; with --replicates 1 only replicate 1's 39 points are diagnosed.
  std::istringstream in(synthetic_csv());  // material,T_C,freq_Hz,Gstar_Pa,phase_deg
  std::string line, two = "material,rep,T_C,freq_Hz,Gstar_Pa,phase_deg\n";
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    REQUIRE(f.size() == 5u);
    two += f[0] + ",1," + f[1] + "," + f[2] + "," + f[3] + "," + f[4] + "\n";
    two += f[0] + ",2," + f[1] + "," + f[2] + "," + format_value(1.5 * std::stod(f[3])) + "," +
           f[4] + "\n";
  }
  DiagnoseRunOptions o = options(d);
  write(d.file("data.csv"), two);
  o.replicates = {1};
  const DiagnoseRun run = run_diagnose(o);
  CHECK(run.diagnosis.baseline.quality.n == 39);
  CHECK(run.diagnosis.causes.front().id != "replicate_inconsistency");
  o.overwrite = true;
  o.replicates = {};  // both: the 1.5x factor is what the diagnosis names first
  CHECK(run_diagnose(o).diagnosis.causes.front().id == "replicate_inconsistency");
  o.replicates = {3};
  CHECK_THROWS_WITH(run_diagnose(o), Catch::Contains("--replicates 3") &&
                                         Catch::Contains("no rows of replicate 3 of mix"));
}

TEST_CASE("run_diagnose --predict: the laws' prediction of points, identical at the fitted ones",
          "[commands][diagnose]") {
  TempDir d("diag_predict");
  DiagnoseRunOptions o = options(d);
  o.predict = d.file("data.csv");  // the diagnosed points themselves
  const DiagnoseRun run = run_diagnose(o);
  REQUIRE(run.predicted_baseline);
  REQUIRE(run.predicted_extended);
  // At the diagnosed temperatures the table shift is the diagnosis' own free shift, so the
  // prediction is the fit: the same errors to rounding (no replicate factors, no inertia here).
  const auto& b = run.diagnosis.baseline.quality.errors;
  CHECK(run.predicted_baseline->overall_fit_shift.n == b.n);
  CHECK(run.predicted_baseline->overall_fit_shift.Gstar_pct == Approx(b.Gstar_pct).epsilon(1e-9));
  CHECK(run.predicted_baseline->overall_fit_shift.phase_deg == Approx(b.phase_deg).epsilon(1e-9));
  const auto& e = run.diagnosis.extended_quality.errors;
  CHECK(run.predicted_extended->overall_fit_shift.Gstar_pct == Approx(e.Gstar_pct).epsilon(1e-9));
  for (const char* f : {"predicted_points_baseline.csv", "predicted_points_extended.csv"})
    CHECK(fs::exists(fs::path(o.out_dir) / f));
  const auto j = nlohmann::json::parse(io::read_text_file(o.out_dir + "/diagnosis.json"));
  CHECK(j["predicted"]["extended"]["per_temperature"].size() == 3u);
}
