// `vedem diagnose --dem` with a uniaxial scenario beside a dsr one (diagnose_run.hpp): data with
// shear and axial rows from different chains (normal_shear_mismatch hidden), the uniaxial DEM
// compared with the axial rows, Model II bonds for the baseline (c G* in every bond) and seed
// 000's Model I bonds for the extended law (normal chains from its axial law, tangential from its
// shear law); the rules on the scenarios (one per kind, a uniaxial scenario needs axial rows).
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "../diagnose/cases.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/scenario/diagnose_run.hpp"

using namespace vedem;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name) {
    path = fs::temp_directory_path() /
           ("vedem_test_diag_uni_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// The generated data as a DESIGN.md section 4 CSV (values written so they read back exactly).
std::string to_csv(const calibrate::Dataset& d) {
  std::string csv = "material,rep,T_C,omega_rad_s,Gstar_Pa,Estar_Pa,phase_deg\n";
  for (const auto& m : d.points) {
    const bool shear = m.kind == calibrate::ModulusKind::shear;
    csv += m.material + "," + std::to_string(m.rep) + "," + format_value(m.T_C) + "," +
           format_value(m.omega_rad_s) + "," + (shear ? format_value(m.modulus_Pa) : "") + "," +
           (shear ? "" : format_value(m.modulus_Pa)) + "," + format_value(m.phase_deg) + "\n";
  }
  return csv;
}

// A 148-particle cubic array (1.6 mm x 0.8 mm, radius 0.1 mm) between rigidly bonded plates, in
// the frequency domain with inertia, for a test of the given kind.
std::string cubic_scenario(const TempDir& d, const std::string& name, const std::string& kind) {
  const std::string path = d.file(name);
  write(path,
        "[specimen]\nkind = \"cubic\"\ndiameter_m = 1.6e-3\nheight_m = 0.8e-3\nradius_m = 1e-4\n"
        "density_kg_m3 = 2000.0\n[material]\nfile = \"unused.toml\"\nalpha = 1.0\n[test]\nkind = "
        "\"" +
            kind +
            "\"\nfreq_Hz = [1.0]\nstrain = 5e-5\n[plates]\ncontact = \"rigid\"\n[integrator]\n"
            "kind = \"frequency\"\ninertia = true\n");
  return path;
}

// The axial law of tests/diagnose's normal_shear_mismatch case: the binder's springs x3 (an
// incompressible material) but its dashpots x6, so |E*|/|G*| and the phase difference change
// with frequency.
GKModel axial_law() {
  const GKModel b = testing::binder_law();
  std::vector<KelvinElement> k = b.kelvin();
  for (auto& e : k) {
    e.E_Pa *= 3.0;
    e.C_Pa_s *= 6.0;
  }
  return GKModel(3.0 * b.Em_Pa(), 6.0 * b.Cm_Pa_s(), k);
}

// The truth's own errors against the noisy axial rows.
calibrate::ErrorSummary truth_axial_errors(const testing::CaseSpec& c,
                                           const calibrate::Dataset& data) {
  calibrate::ErrorAccumulator acc;
  for (const auto& m : data.points)
    if (m.kind == calibrate::ModulusKind::axial) {
      const std::complex<double> z = c.axial(c.shift.aT(m.T_C) * m.omega_rad_s);
      acc.add(m.modulus_Pa, std::abs(z), m.phase_deg, std::atan2(z.imag(), z.real()) * 180.0 / kPi);
    }
  return acc.summary();
}

}  // namespace

TEST_CASE(
    "run_diagnose --dem dsr + uniaxial: axial rows through the uniaxial DEM, Model I bonds "
    "for a separate axial chain",
    "[commands][diagnose][dem][uniaxial]") {
  TempDir d("mismatch");
  testing::CaseSpec c;
  const GKModel ax = axial_law();
  c.axial = [ax](double w) { return ax.modulus(w); };
  const testing::Generated g = testing::generate(c);
  write(d.file("data.csv"), to_csv(g.data));
  DiagnoseRunOptions o;
  o.data = d.file("data.csv");
  o.diagnose.model = "gk";
  o.out_dir = d.file("out");
  o.plots = false;
  o.dem_scenarios = {cubic_scenario(d, "dsr.toml", "dsr"),
                     cubic_scenario(d, "uni.toml", "uniaxial")};
  const DiagnoseRun run = run_diagnose(o);
  REQUIRE(!run.diagnosis.causes.empty());
  CHECK(run.diagnosis.causes.front().id == "normal_shear_mismatch");
  REQUIRE(run.diagnosis.extended.axial.has_value());
  REQUIRE(run.dem);
  REQUIRE(run.dem_uniaxial);
  const DemDiagnosis& u = *run.dem_uniaxial;
  CHECK(u.axial);
  CHECK(!run.dem->axial);
  CHECK_THAT(u.bonds_baseline, Contains("Model II"));
  CHECK_THAT(u.bonds_extended, Contains("Model I:"));
  CHECK_THAT(run.dem->bonds_extended, Contains("Model I:"));
  // Every axial row (2 replicates x 4 temperatures x 16 frequencies) and only those.
  CHECK(u.baseline.dem_vs_data.n == 128);
  CHECK(u.extended.dem_vs_data.n == 128);
  CHECK(run.dem->baseline.dem_vs_data.n == 128);
  CHECK(u.baseline.per_temperature.size() == 4);

  // The identity, up to the specimen's inertia: at a point of angular frequency w and modulus |X*|
  // its relative size is at most about rho w^2 H^2 / |X*| (rho = 2000 kg/m^3, H = 0.8 mm), so the
  // bound is the largest of that over the rows of the kind (round-off of the sparse solves is
  // ~1e-12). With one law in every bond (Model II) the DEM is that law in any test; with Model I
  // on a cubic array the uniaxial test strains only the normal chains of the vertical columns (the
  // lattice has no diagonal bonds, so no lateral strain), so there too the DEM is the axial law.
  // Here the bounds are 1.3e-6 (axial rows) and 6.5e-6 (shear rows); measured at most 3.2e-6 %
  // and 3.7e-6 deg (uniaxial, both laws) and 1.2e-5 % and 1.4e-5 deg (dsr baseline).
  auto inertia_bound = [&](calibrate::ModulusKind k) {
    double m = 0.0;
    for (const auto& p : g.data.points)
      if (p.kind == k)
        m = std::max(m, 2000.0 * p.omega_rad_s * p.omega_rad_s * 0.8e-3 * 0.8e-3 / p.modulus_Pa);
    return m;
  };
  auto within_inertia = [&](const DemLawRun& r, double eps) {
    INFO(r.law << ": bound " << eps);
    CHECK(r.dem_vs_law.max_Gstar_pct < 100.0 * eps);
    CHECK(r.dem_vs_law.max_phase_deg < eps * 180.0 / kPi);
  };
  const double eps_axial = inertia_bound(calibrate::ModulusKind::axial);
  within_inertia(u.baseline, eps_axial);
  within_inertia(u.extended, eps_axial);
  within_inertia(run.dem->baseline, inertia_bound(calibrate::ModulusKind::shear));
  // In torsion Model I is not the shear law alone: some normal chains of the cubic array are
  // strained too (measured 0.19 % mean, 0.65 % max in |G*|, 0.04 deg mean), the DEM's own
  // homogenisation error, reported in the budget of the extended law.
  CHECK(run.dem->extended.dem_vs_law.n == 128);
  CHECK(run.dem->extended.dem_vs_law.max_Gstar_pct > 0.0);
  // So each DEM error against the data is its law's to within the homogenisation error
  // (triangle inequality per point).
  for (const DemDiagnosis* dm : {&*run.dem, &u})
    for (const DemLawRun* r : {&dm->baseline, &dm->extended}) {
      CHECK(std::abs(r->dem_vs_data.Gstar_pct - r->model_form.Gstar_pct) <=
            r->dem_vs_law.max_Gstar_pct + 1e-9);
      CHECK(std::abs(r->dem_vs_data.phase_deg - r->model_form.phase_deg) <=
            r->dem_vs_law.max_phase_deg + 1e-9);
    }
  // The gain the truth implies, over all rows (shear through the dsr DEM, axial through the
  // uniaxial one; pooled means, n = 128 each): the diagnosis brings the extended law within 25 %
  // of the truth's own error against the same noisy data (tests/diagnose, check_gain), and the DEM
  // adds at most its homogenisation error, so the DEM baseline-to-extended factor is at least
  // e_baseline / (1.25 e_truth + e_homogenisation). The baseline (one chain, E* = c G*) misses
  // the axial rows by far more than the noise.
  auto pooled = [&](double dsr, double uni) { return 0.5 * (dsr + uni); };
  const auto& eb = u.baseline.dem_vs_data;
  const auto& ee = u.extended.dem_vs_data;
  const auto& db = run.dem->baseline.dem_vs_data;
  const auto& de = run.dem->extended.dem_vs_data;
  const auto& dh = run.dem->extended.dem_vs_law;
  const auto& uh = u.extended.dem_vs_law;
  const auto& truth = g.truth_errors;
  CHECK(truth.n == 256);
  const double bG = pooled(db.Gstar_pct, eb.Gstar_pct), eG = pooled(de.Gstar_pct, ee.Gstar_pct);
  const double bP = pooled(db.phase_deg, eb.phase_deg), eP = pooled(de.phase_deg, ee.phase_deg);
  CHECK(bG / eG >= bG / (1.25 * truth.Gstar_pct + pooled(dh.Gstar_pct, uh.Gstar_pct)));
  CHECK(bP / eP >= bP / (1.25 * truth.phase_deg + pooled(dh.phase_deg, uh.phase_deg)));
  const calibrate::ErrorSummary truth_axial = truth_axial_errors(c, g.data);
  CHECK(eb.Gstar_pct > 3.0 * truth_axial.Gstar_pct);
  CHECK(eb.phase_deg > 3.0 * truth_axial.phase_deg);
  // Frequency-domain integrator: exact; no aggregate phase for a liquid law.
  CHECK(!u.integration.measured);
  CHECK(!u.aggregate);
  // diagnosis.json: "dem" (dsr) and "dem_uniaxial", each with its budget; the report and files.
  const auto j = nlohmann::json::parse(io::read_text_file(o.out_dir + "/diagnosis.json"));
  REQUIRE(j.contains("dem"));
  REQUIRE(j.contains("dem_uniaxial"));
  CHECK(j["dem"]["test"] == "dsr");
  CHECK(j["dem_uniaxial"]["test"] == "uniaxial");
  CHECK(j["dem_uniaxial"]["rows"] == "axial");
  CHECK(j["dem_uniaxial"]["scenario"] == o.dem_scenarios[1]);
  CHECK(j["dem_uniaxial"]["extended"]["errors"]["Gstar_pct"].get<double>() == ee.Gstar_pct);
  CHECK(j["dem_uniaxial"]["gain"]["phase_deg"]["before"].get<double>() == eb.phase_deg);
  for (const char* k : {"model_form", "dem_homogenisation", "integration", "total"})
    CHECK(j["dem_uniaxial"]["budget"].contains(k));
  CHECK(fs::exists(fs::path(o.out_dir) / "error_budget_uniaxial.csv"));
  const auto sj = nlohmann::json::parse(io::read_text_file(o.out_dir + "/summary.json"));
  CHECK(sj["results"].contains("dem_uniaxial_budget"));
  const std::string report = io::read_text_file(o.out_dir + "/report.md");
  CHECK_THAT(report, Contains("## DEM, uniaxial (") && Contains("| part | abs(E*) (%) |"));
}

TEST_CASE("run_diagnose --dem: the scenario rules are named and nothing is written",
          "[commands][diagnose][dem][uniaxial]") {
  TempDir d("rules");
  testing::CaseSpec c;  // shear rows only
  write(d.file("data.csv"), to_csv(testing::generate(c).data));
  DiagnoseRunOptions o;
  o.data = d.file("data.csv");
  o.diagnose.model = "gk";
  o.out_dir = d.file("out");
  o.plots = false;
  SECTION("a uniaxial scenario needs axial rows") {
    o.dem_scenarios = {cubic_scenario(d, "uni.toml", "uniaxial")};
    CHECK_THROWS_WITH(run_diagnose(o), Contains("--dem " + d.file("uni.toml")) &&
                                           Contains("axial rows (Estar_Pa)") &&
                                           Contains("data.csv has none"));
  }
  SECTION("a dsr scenario needs shear rows") {
    testing::CaseSpec a;  // shear and axial rows, the axial ones kept alone
    const GKModel ax = axial_law();
    a.axial = [ax](double w) { return ax.modulus(w); };
    calibrate::Dataset data = testing::generate(a).data;
    std::vector<calibrate::Measurement> axial;
    for (const auto& m : data.points)
      if (m.kind == calibrate::ModulusKind::axial) axial.push_back(m);
    data.points = axial;
    write(d.file("axial.csv"), to_csv(data));
    o.data = d.file("axial.csv");
    o.dem_scenarios = {cubic_scenario(d, "dsr.toml", "dsr")};
    CHECK_THROWS_WITH(run_diagnose(o), Contains("--dem " + d.file("dsr.toml")) &&
                                           Contains("shear rows (Gstar_Pa)") &&
                                           Contains("axial.csv has none"));
  }
  SECTION("one scenario per kind") {
    o.dem_scenarios = {cubic_scenario(d, "a.toml", "dsr"), cubic_scenario(d, "b.toml", "dsr")};
    CHECK_THROWS_WITH(run_diagnose(o), Contains("b.toml") && Contains("a second dsr scenario") &&
                                           Contains("a.toml") &&
                                           Contains("at most one dsr and one uniaxial"));
  }
  CHECK(!fs::exists(o.out_dir));
}
