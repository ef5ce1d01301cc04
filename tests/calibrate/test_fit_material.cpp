// Tests of fit_material and write_fit_outputs: synthetic truths, option errors, files, and the
// measured targets on the shipped TFHRC binders (replicate 1, all 7 temperatures).
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "synthetic.hpp"
#include "vedem/calibrate/fit_material.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/io/csv.hpp"
#include "vedem/io/material_file.hpp"

using namespace vedem;
using namespace vedem::calibrate;
namespace fs = std::filesystem;

namespace {
const std::string kTfhrc = std::string(VEDEM_SOURCE_DIR) + "/data/tfhrc_ptf_binders_lanes1-5.csv";

const Dataset& tfhrc() {
  static const Dataset d = read_dataset(kTfhrc);
  return d;
}

FitResult fit_lane(const std::string& lane, const std::string& model, bool vertical,
                   bool refine = false) {
  FitOptions o;
  o.material = lane;
  o.replicates = {1};
  o.model = model;
  o.vertical = vertical;
  o.refine_shifts = refine;
  return fit_material(tfhrc(), o);
}

double max_truth_error(const GKModel& fit, const GKModel& truth, double lo, double hi,
                       double* phase) {
  double e = 0.0;
  *phase = 0.0;
  for (double lw = lo; lw <= hi; lw += 0.01) {
    const double w = std::pow(10.0, lw);
    e = std::max(e, std::abs(fit.modulus_abs_Pa(w) / truth.modulus_abs_Pa(w) - 1.0));
    *phase = std::max(*phase, std::abs(fit.phase_deg(w) - truth.phase_deg(w)));
  }
  return e;
}
}  // namespace

TEST_CASE("fit_material recovers a known GK truth and its WLF shifts", "[fit_material]") {
  const GKModel truth = testing::binder_truth();
  const ShiftFunction wlf = ShiftFunction::wlf(46, 10, 120);
  const Dataset d = testing::synthetic_sweeps(truth, wlf, testing::tfhrc_temps());
  for (const char* shift : {"free", "wlf"}) {
    INFO("shift " << shift);
    FitOptions o;
    o.shift = shift;
    const FitResult r = fit_material(d, o);
    INFO(r.summary());
    REQUIRE(r.master);
    CHECK(r.master->Tref_C == 46);
    REQUIRE(r.wlf);
    // Exact TTS data: free shifts within 1e-5 decades (interpolation only), so WLF to ~1e-4.
    CHECK(r.wlf->function.C1() == Approx(10).epsilon(1e-4));
    CHECK(r.wlf->function.C2_C() == Approx(120).epsilon(1e-4));
    CHECK(r.shift.kind_name() == std::string(std::string(shift) == "free" ? "table" : "wlf"));
    CHECK(r.vgp->acceptable);
    CHECK(r.replicate_handling.empty());
    // The fitted curve against the truth over the reduced range of the data (w_r from 5e-4 to
    // 2e6 rad/s): a GK of ~2 elements per decade matches this smooth spectrum to < 0.05 % and
    // < 0.02 deg (measured 2e-6 and 5e-5 deg with free shifts).
    double ph = 0.0;
    const double eg = max_truth_error(r.model, truth, -3.3, 6.2, &ph);
    CHECK(eg < 5e-4);
    CHECK(ph < 0.02);
    CHECK(r.overall.Gstar_pct < 0.02);
    CHECK(r.overall.phase_deg < 0.01);
    CHECK(r.per_temperature.size() == 7);
  }
}

TEST_CASE("fit_material with vertical shifts recovers bT", "[fit_material]") {
  const GKModel truth = testing::binder_truth();
  const ShiftFunction wlf = ShiftFunction::wlf(46, 10, 120);
  // log10 bT = rate (T - 46 C). Over 10..82 C the classical factor T rho / (Tref rho_ref) spans
  // log10(355/283) = 0.098 decades: rate 0.002 (|log10 bT| <= 0.072) stays inside it, rate 0.004
  // (0.144) does not and must be flagged.
  for (double rate : {0.002, 0.004}) {
    INFO("rate " << rate);
    const Dataset d = testing::synthetic_sweeps(truth, wlf, testing::tfhrc_temps(), rate);
    FitOptions o;
    o.vertical = true;
    const FitResult r = fit_material(d, o);
    INFO(r.summary());
    REQUIRE(r.vertical);
    for (std::size_t i = 0; i < r.vertical->T_C.size(); ++i)
      CHECK(r.vertical->log10_bT[i] == Approx(rate * (r.vertical->T_C[i] - 46)).margin(1e-4));
    CHECK(r.overall.Gstar_pct < 0.02);
    CHECK(r.overall.phase_deg < 0.01);
    int flagged = 0;
    for (const auto& n : r.notes)
      flagged += n.find("vertical shift factors reach") != std::string::npos;
    CHECK(flagged == (rate > 0.003 ? 1 : 0));
  }
}

TEST_CASE("fit_material handles a disagreeing replicate explicitly", "[fit_material]") {
  const GKModel truth = testing::binder_truth();
  const ShiftFunction wlf = ShiftFunction::wlf(46, 10, 120);
  Dataset d = testing::synthetic_sweeps(truth, wlf, testing::tfhrc_temps(), 0.0, "m", 1);
  const Dataset r2 = testing::synthetic_sweeps(truth, wlf, {58, 70, 82}, 0.0, "m", 2, 1.6);
  d.points.insert(d.points.end(), r2.points.begin(), r2.points.end());

  FitOptions o;  // all replicates, policy "scale"
  const FitResult s = fit_material(d, o);
  REQUIRE(s.replicates.findings.size() == 1);
  CHECK(s.replicates.findings[0].factor_max == Approx(1.6).epsilon(1e-9));
  REQUIRE(s.replicate_handling.size() == 3);
  for (const auto& h : s.replicate_handling) {
    CHECK(h.action == "scaled");
    CHECK(h.factor == Approx(1.6).epsilon(1e-9));
  }
  // Scaled onto replicate 1, the replicate lies on the truth again.
  CHECK(s.overall.n == 10 * 31);
  CHECK(s.overall.Gstar_pct < 0.02);
  int noted = 0;
  for (const auto& p : s.points) noted += p.note.find("replicate factor 1.6") != std::string::npos;
  CHECK(noted == 3 * 31);

  o.replicate_policy = "exclude";
  const FitResult x = fit_material(d, o);
  CHECK(x.overall.n == 7 * 31);
  int excluded = 0;
  for (const auto& p : x.points) excluded += !p.used;
  CHECK(excluded == 3 * 31);

  o.replicate_policy = "average";
  CHECK_THROWS_WITH(fit_material(d, o),
                    Catch::Contains("replicate_policy = 'average' must be scale or exclude"));
}

TEST_CASE("fit_material: option and data errors", "[fit_material]") {
  const GKModel truth = testing::binder_truth();
  const ShiftFunction wlf = ShiftFunction::wlf(46, 10, 120);
  const Dataset one = testing::synthetic_sweeps(truth, wlf, {46});
  FitOptions o;
  CHECK_THROWS_WITH(fit_material(one, o),
                    Catch::Contains("single temperature (46 C) but shift = free"));
  o.shift = "none";
  const FitResult r = fit_material(one, o);  // a single isotherm without TTS is fine
  CHECK(r.shift.kind() == ShiftFunction::Kind::none);
  CHECK(r.overall.Gstar_pct < 0.05);
  const Dataset many = testing::synthetic_sweeps(truth, wlf, {34, 46});
  CHECK_THROWS_WITH(fit_material(many, o),
                    Catch::Contains("has 2 temperatures; shift = none fits one only"));

  FitOptions b;
  b.model = "gk:0";
  CHECK_THROWS_WITH(fit_material(many, b), Catch::Contains("model = 'gk:0' must be"));
  b.model = "gk:3";
  b.shift = "vft";
  CHECK_THROWS_WITH(fit_material(many, b), Catch::Contains("shift = 'vft'"));
  b.shift = "free";
  b.objective = "l1";
  CHECK_THROWS_WITH(fit_material(many, b), Catch::Contains("objective = 'l1'"));
  b.objective = "seed002";
  b.material = "asphalt";
  CHECK_THROWS_WITH(fit_material(many, b), Catch::Contains("no material 'asphalt'"));
  b.material = "";
  b.replicates = {2};
  CHECK_THROWS_WITH(fit_material(many, b), Catch::Contains("has no replicate 2"));
  b.replicates = {};
  const FitResult g3 = fit_material(many, b);  // gk:3 as asked, eq 35
  CHECK(g3.model.kelvin_count() <= 3);
  CHECK(g3.selection.candidates.size() == 1);
}

TEST_CASE("write_fit_outputs writes material.toml, fit.json and fit_points.csv", "[fit_material]") {
  const GKModel truth = testing::binder_truth();
  const Dataset d = testing::synthetic_sweeps(truth, ShiftFunction::wlf(46, 10, 120),
                                              testing::tfhrc_temps(), 0.002);
  FitOptions o;
  o.vertical = true;
  const FitResult r = fit_material(d, o);
  const fs::path dir = fs::temp_directory_path() / "vedem_test_fit_outputs" / "nested";
  fs::remove_all(dir.parent_path());
  write_fit_outputs(r, dir.string());

  const io::MaterialFile m = io::read_material_file((dir / "material.toml").string());
  CHECK(m.model.kind() == r.model.kind());
  CHECK(m.model.compliance(10.0) == r.model.compliance(10.0));  // exact round trip
  REQUIRE(m.shift);
  CHECK(m.shift->kind() == ShiftFunction::Kind::table);
  CHECK(m.shift->log10_aT(10) == r.shift.log10_aT(10));
  REQUIRE(m.vertical);
  CHECK(m.vertical->log10_bT == r.vertical->log10_bT);
  REQUIRE(m.provenance);
  CHECK(m.provenance->material == "syn");
  CHECK(*m.provenance->err_Gstar_pct == r.overall.Gstar_pct);

  const auto j = nlohmann::json::parse(io::read_text_file((dir / "fit.json").string()));
  CHECK(j["material"] == "syn");
  CHECK(j["errors"]["overall"]["Gstar_pct"].get<double>() == r.overall.Gstar_pct);
  CHECK(j["errors"]["per_temperature"].size() == 7);
  CHECK(j["shift"]["free"].size() == 7);
  CHECK(j["shift"]["wlf"]["C1"].get<double>() > 0);
  CHECK(j["selection"]["chosen_N"].get<int>() == static_cast<int>(r.model.kelvin_count()));
  CHECK(j["replicates"]["has_replicates"] == false);
  CHECK(j["van_gurp_palmen"]["acceptable"] == true);

  const io::CsvTable t = io::read_csv_file((dir / "fit_points.csv").string());
  CHECK(t.rows.size() == r.points.size());
  const auto c = t.column("Gstar_fit_Pa");
  REQUIRE(c);
  CHECK(*io::parse_finite_double(t.rows[0].fields[*c]) == r.points[0].modulus_fit_Pa);
  CHECK(t.column("reduced_freq_Hz"));
}

TEST_CASE("refine_with_shifts recovers perturbed shifts with the model", "[fit_material]") {
  const GKModel truth = testing::binder_truth();
  const ShiftFunction wlf = ShiftFunction::wlf(46, 10, 120);
  const std::vector<double> T{22, 46, 70};
  const Dataset d = testing::synthetic_sweeps(truth, wlf, T, 0.003);
  std::vector<ShiftedPoint> pts;
  for (const auto& m : d.points)
    pts.push_back(ShiftedPoint{m.omega_rad_s, m.modulus_Pa, m.phase_deg,
                               m.T_C == 22   ? 0
                               : m.T_C == 46 ? 1
                                             : 2});
  std::vector<double> la, lb;
  for (double t : T) {
    la.push_back(wlf.log10_aT(t) + (t == 46 ? 0.0 : 0.05));  // 12 % off in aT
    lb.push_back(0.003 * (t - 46) + (t == 46 ? 0.0 : -0.02));
  }
  const JointFit j = refine_with_shifts(pts, truth, la, lb, 1, true);
  // From the truth's own parameters the only error is in the shifts, which L-BFGS removes to
  // the tolerance of the objective (relative change 1e-10): measured ~1e-6 decades.
  for (int g = 0; g < 3; ++g) {
    CHECK(j.log10_aT[g] == Approx(wlf.log10_aT(T[g])).margin(1e-3));
    CHECK(j.log10_bT[g] == Approx(0.003 * (T[g] - 46)).margin(1e-3));
  }
  CHECK(j.log10_aT[1] == 0.0);  // the reference group is held
  CHECK(j.fit.errors.Gstar_pct < 0.05);
  CHECK_THROWS_WITH(refine_with_shifts(pts, truth, la, lb, 3, true),
                    Catch::Contains("reference group 3"));
}

// ---- measured targets on the shipped data -----------------------------------------------------
// Targets: GK, horizontal shifts only: mean |G*| error <= 1.5 %, mean phase error <= 1.2 deg;
// GK with vertical shifts: <= 1.0 % and <= 0.4 deg. These are measured results: a change of
// method that makes them worse fails here.

TEST_CASE("TFHRC lanes 1-5: GK, horizontal shifts only, Burgers beside", "[tfhrc][targets]") {
  for (int lane = 1; lane <= 5; ++lane) {
    const std::string name = "ptf-lane-" + std::to_string(lane);
    const FitResult g = fit_lane(name, "auto", false);
    const FitResult b = fit_lane(name, "burgers", false);
    std::cout << name << " GK horizontal: N = " << g.model.kelvin_count() << ", "
              << g.overall.text() << ", " << g.timings.total_s
              << " s; Burgers: " << b.overall.text() << "\n";
    INFO(g.summary());
    CHECK(g.overall.n == 217);
    CHECK(g.overall.Gstar_pct <= 1.5);
    CHECK(g.overall.phase_deg <= 1.2);
    CHECK(g.model.kind() == "gk");
    // Burgers has one retardation time for ~11 decades: tens of % (measured 33-44 %, 13-19 deg).
    CHECK(b.overall.Gstar_pct > 20.0);
    CHECK(b.overall.phase_deg > 8.0);
    // The horizontal-only isotherms of these binders disagree by ~2 deg at equal |G*|.
    REQUIRE(g.vgp);
    CHECK(g.vgp->worst_rms_deg > 1.0);
    CHECK_FALSE(g.vgp->acceptable);
  }
}

TEST_CASE("TFHRC lanes 1, 2, 3, 5: GK with vertical shifts", "[tfhrc][targets]") {
  for (int lane : {1, 2, 3, 5}) {
    const std::string name = "ptf-lane-" + std::to_string(lane);
    const FitResult g = fit_lane(name, "auto", true);
    const FitResult b = fit_lane(name, "burgers", true);
    std::cout << name << " GK vertical: N = " << g.model.kelvin_count() << ", " << g.overall.text()
              << ", " << g.timings.total_s << " s; Burgers: " << b.overall.text() << "\n";
    INFO(g.summary());
    CHECK(g.overall.Gstar_pct <= 1.0);
    CHECK(g.overall.phase_deg <= 0.4);
    CHECK(b.overall.Gstar_pct > 20.0);
  }
}

// Lane 4 with model-free vertical shifts misses the phase target (0.52 deg): its isotherms at
// 34-58 C have phase curves of different shapes (a plateau near 62-64 deg) that no shift
// superposes, the phase alone does not locate those shifts and they fall back to |G*| offsets (see
// master_curve.hpp). Refining the shifts jointly with the model, and choosing N again by the same
// BIC on the joint fits, meets the targets on every lane; this is the test of that method.
TEST_CASE("TFHRC lanes 1-5: GK with vertical shifts refined jointly, N by BIC on the joint fits",
          "[tfhrc][targets]") {
  for (int lane = 1; lane <= 5; ++lane) {
    const std::string name = "ptf-lane-" + std::to_string(lane);
    const FitResult g = fit_lane(name, "auto", true, true);
    std::cout << name << " GK vertical, joint: N = " << g.model.kelvin_count()
              << " (model-free curve: N = "
              << g.selection.candidates[static_cast<std::size_t>(g.selection.chosen)].N << "), "
              << g.overall.text() << ", " << g.timings.total_s << " s\n";
    INFO(g.summary());
    CHECK(g.overall.Gstar_pct <= 1.0);
    CHECK(g.overall.phase_deg <= 0.4);
    // The joint scan: its first candidate is the size chosen on the model-free curve, the chosen
    // one has the lowest BIC of all tried, and the reported model is the chosen one.
    const SelectionReport& js = g.joint_selection;
    REQUIRE(js.candidates.size() >= 2);
    REQUIRE(js.chosen >= 0);
    CHECK(js.candidates.front().grid_size ==
          g.selection.candidates[static_cast<std::size_t>(g.selection.chosen)].grid_size);
    for (const auto& c : js.candidates)
      CHECK(c.bic >= js.candidates[static_cast<std::size_t>(js.chosen)].bic);
    CHECK(js.candidates[static_cast<std::size_t>(js.chosen)].N ==
          static_cast<int>(g.model.kelvin_count()));
    CHECK(js.candidates[static_cast<std::size_t>(js.chosen)].errors.phase_deg ==
          Approx(g.overall.phase_deg));
  }
}

TEST_CASE("TFHRC lane 4: GK with vertical shifts (regression bounds)", "[tfhrc]") {
  const FitResult g = fit_lane("ptf-lane-4", "auto", true);
  INFO(g.summary());
  CHECK(g.overall.Gstar_pct <= 1.0);
  CHECK(g.overall.phase_deg <= 0.6);
  int fallbacks = 0;
  for (const auto& p : g.master->pairs) fallbacks += !p.note.empty();
  CHECK(fallbacks == 2);  // the 34-46 and 46-58 C pairs
}
