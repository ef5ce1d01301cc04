// Tests of measured temperatures (isotherm_grouping.hpp and fit_material): isotherms grouped within
// a tolerance and labelled by their mean, shift functions at each point's own temperature, barely
// overlapping isotherms shifted jointly with the model, and |E*| for axial data.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "synthetic.hpp"
#include "vedem/calibrate/fit_material.hpp"
#include "vedem/calibrate/isotherm_grouping.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"

using namespace vedem;
using namespace vedem::calibrate;
using Catch::Matchers::Contains;

namespace {

// The truth's WLF: log10 aT(4 C) = +2.15 and aT(37 C) = -1.53 decades about 21 C, so that the
// 2.4-decade isotherms 4 and 21 C overlap by about 0.25 decades (less than the pairwise overlap's
// minimum of 0.25 x 2.4 = 0.6 decades).
const ShiftFunction kWlf = ShiftFunction::wlf(21.0, 13.0, 120.0);
const std::vector<double> kTargets{4.0, 21.0, 37.0};

Dataset measured(double noise_frac = 0.01, double noise_deg = 0.2) {
  return testing::synthetic_measured(testing::mixture_truth(), kWlf, kTargets, 3, 0.4, noise_frac,
                                     noise_deg);
}

}  // namespace

TEST_CASE("group_isotherms: a chain of neighbours closer than the tolerance, labelled by the mean",
          "[isotherms]") {
  const IsothermGrouping g = group_isotherms({4.0, 4.1, 21.0, 21.4, 21.2, 36.8, 37.1, 4.0}, 1.0);
  REQUIRE(g.groups.size() == 3);
  CHECK(g.groups[0].label_C == Approx((4.0 + 4.1 + 4.0) / 3));
  CHECK(g.groups[0].n_points == 3);
  CHECK(g.groups[1].label_C == Approx(21.2));
  CHECK(g.groups[1].T_min_C == 21.0);
  CHECK(g.groups[1].T_max_C == 21.4);
  CHECK(g.groups[2].label_C == Approx(36.95));
  CHECK(g.label_of_point[4] == g.groups[1].label_C);
  CHECK(g.merged());
  // exact temperatures: labels are exactly the temperatures, nothing merged
  const IsothermGrouping e = group_isotherms({10, 22, 22, 34, 10.0}, 1.0);
  REQUIRE(e.groups.size() == 3);
  CHECK(e.groups[1].label_C == 22.0);
  CHECK_FALSE(e.merged());
  // a gap equal to the tolerance separates; tolerance 0 separates every distinct temperature
  CHECK(group_isotherms({20.0, 21.0}, 1.0).groups.size() == 2);
  CHECK(group_isotherms({21.0, 21.2}, 0.0).groups.size() == 2);
  // a chain spanning more than 2x the tolerance is refused, naming the temperatures
  CHECK_THROWS_WITH(group_isotherms({20.0, 20.8, 21.6, 22.4}, 1.0, "f.csv"),
                    Contains("f.csv") && Contains("20, 20.8, 21.6, 22.4") &&
                        Contains("more than 2 x temp_tolerance_C"));
  CHECK_THROWS_WITH(group_isotherms({1.0}, -0.5), Contains("temp_tolerance_C = -0.5"));
  FitOptions o;
  o.temp_tolerance_C = -1;
  CHECK_THROWS_WITH(o.validate(), Contains("temp_tolerance_C = -1"));
}

TEST_CASE(
    "fit_material: jittered measured temperatures form 3 isotherms; WLF at each point's own "
    "temperature; joint shifts; |E*| labels",
    "[isotherms][fit_material]") {
  const Dataset d = measured();
  FitOptions o;
  o.shift = "wlf";
  o.Tref_C = 21.0;
  const FitResult r = fit_material(d, o);
  REQUIRE(r.isotherms.groups.size() == 3);
  REQUIRE(r.per_temperature.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) CHECK(std::abs(r.per_temperature[i].T_C - kTargets[i]) < 0.4);
  // each point keeps its own measured temperature, and WLF is evaluated there
  std::set<double> own;
  for (const auto& p : r.points) {
    own.insert(p.T_C);
    CHECK(p.aT == Approx(r.shift.aT(p.T_C)).epsilon(1e-12));
  }
  CHECK(own.size() > 30);
  // the 4-21 C pair barely overlaps: shifted jointly with the model, without the pairwise warning
  CHECK_FALSE(r.joint_shift_reason.empty());
  for (const auto& n : r.notes)
    CHECK_THAT(n, !Contains("best match at the overlap limit") && !Contains("do not superpose"));
  // the law comes back within the noise (1 % in |E*|, 0.2 deg in phase)
  CHECK(r.overall.Gstar_pct < 1.5);
  CHECK(r.overall.phase_deg < 0.5);
  REQUIRE(r.shift.kind() == ShiftFunction::Kind::wlf);
  for (double T : {4.0, 37.0}) CHECK(std::abs(r.shift.log10_aT(T) - kWlf.log10_aT(T)) < 0.1);
  // axial data are |E*| in the summary and the error texts
  const std::string s = r.summary();
  CHECK_THAT(s, Contains("|E*|"));
  CHECK_THAT(s, !Contains("|G*|"));
}

TEST_CASE(
    "fit_material: free shifts stay one per isotherm; the fit runs with measured "
    "temperatures",
    "[isotherms][fit_material]") {
  const Dataset d = measured();
  FitOptions o;  // shift free
  const FitResult r = fit_material(d, o);
  REQUIRE(r.master);
  CHECK(r.master->T_C.size() == 3);
  CHECK_FALSE(r.joint_shift_reason.empty());
  for (const auto& p : r.points) CHECK(p.aT == Approx(r.shift.aT(p.T_iso_C)).epsilon(1e-12));
  CHECK(r.overall.Gstar_pct < 3.0);
  CHECK(r.overall.phase_deg < 1.0);
  // tolerance 0: every measured temperature is its own isotherm, as before (2 frequencies each)
  o.temp_tolerance_C = 0.0;
  CHECK_THROWS_WITH(fit_material(d, o), Contains("distinct frequencies"));
}

TEST_CASE("fit_material: exact temperatures are unaffected by the tolerance", "[isotherms]") {
  const Dataset d = testing::synthetic_sweeps(
      testing::binder_truth(), ShiftFunction::wlf(46, 10, 120), testing::tfhrc_temps());
  FitOptions a, b;
  a.model = b.model = "gk:6";
  b.temp_tolerance_C = 0.0;
  const FitResult ra = fit_material(d, a), rb = fit_material(d, b);
  CHECK_FALSE(ra.isotherms.merged());
  CHECK(ra.joint_shift_reason.empty());
  CHECK(ra.overall.Gstar_pct == rb.overall.Gstar_pct);
  CHECK(ra.master->log10_aT == rb.master->log10_aT);
}

TEST_CASE("write_fit_outputs for measured axial data: |E*| keys, isotherms and T_iso_C",
          "[isotherms][fit_material]") {
  FitOptions o;
  o.shift = "wlf";
  const FitResult r = fit_material(measured(), o);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "vedem_test_fit_measured";
  std::filesystem::remove_all(dir);
  write_fit_outputs(r, dir.string());
  const auto j = nlohmann::json::parse(io::read_text_file((dir / "fit.json").string()));
  CHECK(j["options"]["temp_tolerance_C"].get<double>() == 1.0);
  CHECK(j["errors"]["overall"]["Estar_pct"].get<double>() == r.overall.Gstar_pct);
  CHECK_FALSE(j["errors"]["overall"].contains("Gstar_pct"));
  CHECK_THAT(j["errors"]["definition"].get<std::string>(), Contains("|E*|"));
  REQUIRE(j["isotherms"]["groups"].size() == 3);
  CHECK(j["shift"].contains("joint_with_model"));
  const std::string csv = io::read_text_file((dir / "fit_points.csv").string());
  CHECK(csv.rfind("material,rep,T_C,T_iso_C,freq_Hz", 0) == 0);
  CHECK(j.dump().find("|G*|") == std::string::npos);
}
