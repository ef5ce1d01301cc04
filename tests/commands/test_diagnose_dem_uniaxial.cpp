// `vedem diagnose --dem` with a uniaxial scenario beside a dsr one (commands/diagnose.hpp): data
// with shear and axial rows from different chains (normal_shear_mismatch hidden), the uniaxial DEM
// compared with the axial rows, Model II bonds for the baseline (c G* in every bond) and seed
// 000's Model I bonds for the extended law (normal chains from its axial law, tangential from its
// shear law); the rules on the scenarios (one per kind, a uniaxial scenario needs axial rows).
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "../diagnose/cases.hpp"
#include "diagnose_test_files.hpp"
#include "vedem/commands/diagnose.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"

using namespace vedem;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

using testing::TempDir;
using testing::to_csv;
using testing::write;

// A 148-particle cubic array (1.6 mm x 0.8 mm, radius 0.1 mm) between rigidly bonded plates, in
// the frequency domain with inertia, for a test of the given kind.
std::string cubic_scenario(const TempDir& d, const std::string& name, const std::string& kind) {
  return testing::dem_scenario(
      d, name,
      "[specimen]\nkind = \"cubic\"\ndiameter_m = 1.6e-3\nheight_m = 0.8e-3\nradius_m = 1e-4\n"
      "density_kg_m3 = 2000.0\n",
      kind, "kind = \"frequency\"\ninertia = true");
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
  TempDir d("diag_uni_mismatch");
  testing::CaseSpec c;
  const GKModel ax = axial_law();
  c.axial = [ax](double w) { return ax.modulus(w); };
  const testing::Generated g = testing::generate(c);
  write(d.file("data.csv"), to_csv(g.data));
  DiagnoseRunOptions o = testing::diagnose_options(d, "gk");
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
  // The extended law's Model I bonds, calibrated on each specimen (both are the same cubic array
  // here), with the direct mapping's runs kept beside them.
  for (const DemDiagnosis* dm : {&*run.dem, &u}) {
    CHECK_THAT(dm->bonds_extended, Contains("Model I calibrated"));
    REQUIRE(dm->model_I);
    INFO(dm->model_I->note);
    REQUIRE(dm->model_I->done);
    REQUIRE(dm->extended_direct);
    CHECK(dm->extended.delta == 1.0);
  }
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
  within_inertia(*u.extended_direct, eps_axial);
  within_inertia(run.dem->baseline, inertia_bound(calibrate::ModulusKind::shear));
  // In torsion the direct Model I mapping is not the shear law alone: some normal chains of the
  // cubic array are strained too (measured 0.19 % mean, 0.65 % max in |G*|, 0.04 deg mean).
  CHECK(run.dem->extended_direct->dem_vs_law.max_Gstar_pct > 100.0 * eps_axial);
  // The calibrated bonds: the DEM modulus is monotone in every bond modulus and homogeneous of
  // degree one, so bond laws each within a relative error e of the bond moduli found give a DEM
  // within e (exact for real moduli, to first order for complex ones): the quasi-static DEM on the
  // calibration grid stays within the larger GK-fit error of the two bond laws (measured: torsion
  // 0.0167 % / 0.0097 deg against fits of 0.0171 % / 0.0100 deg; axial = the normal fit,
  // 1.3e-4 %), and at the data's points within that plus the inertia bound.
  for (const DemDiagnosis* dm : {&*run.dem, &u}) {
    const ModelICalibration& mc = *dm->model_I;
    const double fG = std::max(mc.normal_fit.max_Gstar_pct, mc.tangential_fit.max_Gstar_pct);
    const double fP = std::max(mc.normal_fit.max_phase_deg, mc.tangential_fit.max_phase_deg);
    CHECK(mc.shear.max_Gstar_pct <= fG);
    CHECK(mc.shear.max_phase_deg <= fP);
    CHECK(mc.axial.max_Gstar_pct <= fG);
    CHECK(mc.axial.max_phase_deg <= fP);
    const double eps =
        inertia_bound(dm->axial ? calibrate::ModulusKind::axial : calibrate::ModulusKind::shear);
    CHECK(dm->extended.dem_vs_law.max_Gstar_pct <= fG + 100.0 * eps);
    CHECK(dm->extended.dem_vs_law.max_phase_deg <= fP + eps * 180.0 / kPi);
    // The calibration beats the direct mapping in torsion, where the direct one mixes chains.
    if (!dm->axial)
      CHECK(dm->extended.dem_vs_law.max_Gstar_pct < dm->extended_direct->dem_vs_law.max_Gstar_pct);
  }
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

TEST_CASE(
    "run_diagnose --dem: Model I bonds that no packing of passive bonds can give are "
    "reported, and the direct mapping is run",
    "[commands][diagnose][dem][uniaxial]") {
  // The axial law above has E*/G* = 6 where both flow (its dashpots are 6x the shear law's): a
  // ratio an unconfined isotropic material cannot have (E <= 3 G for a positive bulk modulus). On
  // a cubic array torsion and axial loading strain different bonds, so any ratio is carried; a
  // random packing's shear stiffness comes from its normal bonds too, which bounds |G*/E*| from
  // below (measured 0.21 here against the 1/6 wanted).
  TempDir d("diag_uni_random");
  testing::CaseSpec c;
  const GKModel ax = axial_law();
  c.axial = [ax](double w) { return ax.modulus(w); };
  write(d.file("data.csv"), to_csv(testing::generate(c).data));
  DiagnoseRunOptions o = testing::diagnose_options(d, "gk");
  const std::string path = d.file("random.toml");
  write(path,
        "[specimen]\nkind = \"random\"\ndiameter_m = 2.4e-3\nheight_m = 1.0e-3\nparticles = "
        "300\ndiameter_min_m = 0.3e-3\ndiameter_max_m = 0.34e-3\nseed = 1\ndensity_kg_m3 = "
        "2000.0\n[material]\nfile = \"unused.toml\"\n[test]\nkind = \"dsr\"\nfreq_Hz = "
        "[1.0]\n[integrator]\nkind = \"frequency\"\n");
  o.dem_scenarios = {path};
  const DiagnoseRun run = run_diagnose(o);
  REQUIRE(run.dem);
  REQUIRE(run.dem->model_I);
  const ModelICalibration& mc = *run.dem->model_I;
  CHECK(!mc.done);
  CHECK_THAT(mc.note, Contains("no passive bond moduli (phase 0-90 deg) reproduce G*/E* = "));
  CHECK(!run.dem->extended_direct);
  CHECK_THAT(run.dem->bonds_extended, Contains("Model I: normal chains from the axial law"));
  const auto j = nlohmann::json::parse(io::read_text_file(o.out_dir + "/diagnosis.json"));
  CHECK(!j["dem"]["model_I_calibration"]["done"].get<bool>());
  CHECK(j["dem"]["model_I_calibration"]["note"].get<std::string>() == mc.note);
  CHECK_THAT(io::read_text_file(o.out_dir + "/report.md"),
             Contains("Model I bonds could not be calibrated on this specimen"));
}

TEST_CASE("run_diagnose --dem: the scenario rules are named and nothing is written",
          "[commands][diagnose][dem][uniaxial]") {
  TempDir d("diag_uni_rules");
  testing::CaseSpec c;  // shear rows only
  write(d.file("data.csv"), to_csv(testing::generate(c).data));
  DiagnoseRunOptions o = testing::diagnose_options(d, "gk");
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
