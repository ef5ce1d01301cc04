// Tests of model-free shifting, the WLF/Arrhenius fits and the van Gurp-Palmen check.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>

#include "synthetic.hpp"
#include "vedem/calibrate/master_curve.hpp"
#include "vedem/calibrate/shift_fit.hpp"
#include "vedem/calibrate/van_gurp_palmen.hpp"
#include "vedem/core/error.hpp"

using namespace vedem;
using namespace vedem::calibrate;

namespace {
std::vector<Isotherm> isotherms_of(const Dataset& d) {
  std::map<double, Isotherm> m;
  for (const auto& p : d.points) {
    m[p.T_C].T_C = p.T_C;
    m[p.T_C].points.push_back(IsothermPoint{p.omega_rad_s, p.modulus_Pa, p.phase_deg});
  }
  std::vector<Isotherm> out;
  for (auto& [T, I] : m) out.push_back(I);
  return out;
}
}  // namespace

TEST_CASE("free shifts recover the WLF shifts the data were made with", "[master]") {
  const ShiftFunction wlf = ShiftFunction::wlf(46, 10, 120);
  const auto iso =
      isotherms_of(testing::synthetic_sweeps(testing::binder_truth(), wlf, testing::tfhrc_temps()));
  MasterCurveOptions o;
  o.Tref_C = 46;
  const MasterCurve mc = build_master_curve(iso, o);
  REQUIRE(mc.T_C.size() == 7);
  CHECK(mc.Tref_C == 46);
  for (std::size_t i = 0; i < 7; ++i) {
    INFO("T = " << mc.T_C[i]);
    // Exact TTS data: the only error is the linear interpolation between points 0.1 decade apart
    // (curvature x h^2 / 8 ~ 1e-3 of a decade in log|G*| at most, and it largely cancels between
    // the pair); measured below 2e-6 decades.
    CHECK(mc.log10_aT[i] == Approx(wlf.log10_aT(mc.T_C[i])).margin(1e-4));
    CHECK(mc.log10_bT[i] == 0.0);
  }
  CHECK(mc.log10_aT[3] == 0.0);  // Tref is a measured temperature: exactly 0 there
  for (const auto& p : mc.pairs) {
    CHECK(p.note.empty());
    CHECK(p.rms_log10G < 1e-4);  // the pairs superpose
    CHECK(p.rms_phase_deg < 0.01);
  }

  // WLF fitted to the free shifts gives back the constants; Arrhenius cannot follow WLF's
  // curvature.
  const ShiftFit w = fit_wlf(mc.T_C, mc.log10_aT, mc.Tref_C);
  CHECK(w.function.C1() == Approx(10.0).epsilon(1e-4));
  CHECK(w.function.C2_C() == Approx(120.0).epsilon(1e-4));
  CHECK(w.rms_residual < 1e-4);
  const ShiftFit a = fit_arrhenius(mc.T_C, mc.log10_aT, mc.Tref_C);
  CHECK(a.rms_residual > 0.1);  // curvature of WLF over 72 C, tenths of a decade
  CHECK(a.function.Ea_J_mol() > 1e5);
}

TEST_CASE("a Tref between two isotherms takes the curvature of the shifts from a wider set",
          "[master]") {
  // WLF (Tref 46 C, C1 10, C2 120 C): log10 aT(58) - log10 aT(64) = 0.3953 decades exactly. A
  // window of the 58 and 70 C isotherms alone can only draw the straight line between them, which
  // misses it by 0.0165 decades (3.9 % in time); the cubic through the four nearest of every
  // isotherm (46..82 C) misses it by the Lagrange remainder, of order h^4 f'''' / 24 with h = 12 C
  // (2.9e-4 decades for this WLF, computed by hand). Measured pairwise shifts add < 1e-4 (the
  // first test); bound 5e-4.
  const ShiftFunction wlf = ShiftFunction::wlf(46, 10, 120);
  const auto every =
      isotherms_of(testing::synthetic_sweeps(testing::binder_truth(), wlf, testing::tfhrc_temps()));
  const auto window =
      isotherms_of(testing::synthetic_sweeps(testing::binder_truth(), wlf, {58, 70}));
  const double exact = wlf.log10_aT(58) - wlf.log10_aT(64);
  MasterCurveOptions wide;
  wide.Tref_C = 46;
  const MasterCurve all = build_master_curve(every, wide);

  MasterCurveOptions o;
  o.Tref_C = 64;
  const MasterCurve straight = build_master_curve(window, o);
  CHECK(std::abs(straight.log10_aT[0] - exact) > 0.015);  // the bias the support removes
  o.tref_support_T_C = all.T_C;
  o.tref_support_log10_aT = all.log10_aT;
  const MasterCurve curved = build_master_curve(window, o);
  CHECK(curved.log10_aT[0] == Approx(exact).margin(5e-4));
  CHECK(curved.log10_aT[1] == Approx(wlf.log10_aT(70) - wlf.log10_aT(64)).margin(5e-4));
  // The support only places Tref: the step between the window's isotherms is its own.
  CHECK(curved.log10_aT[0] - curved.log10_aT[1] ==
        Approx(straight.log10_aT[0] - straight.log10_aT[1]).margin(1e-12));

  MasterCurveOptions bad = o;
  bad.tref_support_log10_aT.pop_back();
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("7 temperatures but 6 shifts"));
  bad = o;
  std::swap(bad.tref_support_T_C[1], bad.tref_support_T_C[2]);
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("strictly ascending: 22 C follows 34 C"));
  bad = o;
  bad.tref_support_T_C = {58};
  bad.tref_support_log10_aT = {0};
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("holds one temperature"));
  bad = o;
  bad.Tref_C = 90;
  CHECK_THROWS_WITH(build_master_curve(window, bad),
                    Catch::Contains("Tref_C = 90 C lies outside the tref_support temperatures"));
}

TEST_CASE("vertical shifts are recovered with the horizontal ones", "[master]") {
  const ShiftFunction wlf = ShiftFunction::wlf(46, 10, 120);
  const double vslope = 0.004;  // log10 bT per C
  const auto iso = isotherms_of(
      testing::synthetic_sweeps(testing::binder_truth(), wlf, testing::tfhrc_temps(), vslope));
  MasterCurveOptions o;
  o.vertical = true;  // Tref defaults to the middle temperature, 46 C
  const MasterCurve mc = build_master_curve(iso, o);
  CHECK(mc.Tref_C == 46);
  for (std::size_t i = 0; i < 7; ++i) {
    INFO("T = " << mc.T_C[i]);
    // As above; measured errors below 4e-6 decades.
    CHECK(mc.log10_aT[i] == Approx(wlf.log10_aT(mc.T_C[i])).margin(1e-4));
    CHECK(mc.log10_bT[i] == Approx(vslope * (mc.T_C[i] - 46)).margin(1e-4));
  }
  // Without vertical shifts the same data cannot superpose in |G*| and phase at once.
  o.vertical = false;
  const MasterCurve h = build_master_curve(iso, o);
  double worst = 0;
  for (const auto& p : h.pairs) worst = std::max(worst, p.rms_phase_deg);
  CHECK(worst > 0.2);
}

TEST_CASE("shifting needs two temperatures and enough points", "[master]") {
  const auto iso = isotherms_of(
      testing::synthetic_sweeps(testing::binder_truth(), ShiftFunction::wlf(46, 10, 120), {46}));
  CHECK_THROWS_WITH(build_master_curve(iso),
                    Catch::Contains("needs at least 2 temperatures; the data have 1 (T = 46 C)"));
  std::vector<Isotherm> two{{10, {{1, 1e6, 40}, {2, 2e6, 39}}},
                            {22, {{1, 1e5, 50}, {2, 2e5, 49}, {3, 3e5, 48}}}};
  CHECK_THROWS_WITH(build_master_curve(two),
                    Catch::Contains("isotherm 10 C has 2 distinct frequencies"));
  MasterCurveOptions bad;
  bad.min_overlap_fraction = 0;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("min_overlap_fraction = 0 must be in (0, 1]"));
  CHECK_THROWS_WITH(fit_wlf({10, 20, 30}, {-1, 0, 1}, 20),
                    Catch::Contains("do not fall with temperature"));
  CHECK_THROWS_WITH(fit_arrhenius({10, 20}, {-1, 1}, 20),
                    Catch::Contains("do not fall with temperature"));
  CHECK_THROWS_WITH(fit_wlf({10}, {0}, 10), Catch::Contains("at least 2 temperatures"));
}

TEST_CASE("shift fits are exact on their own functions", "[master]") {
  const std::vector<double> T{0, 15, 30, 45, 60, 75};
  std::vector<double> yw, ya;
  const ShiftFunction w = ShiftFunction::wlf(30, 17.44, 51.6),
                      a = ShiftFunction::arrhenius(30, 2.1e5);
  for (double t : T) {
    yw.push_back(w.log10_aT(t));
    ya.push_back(a.log10_aT(t));
  }
  // C1 is solved in closed form, C2 by a scan and golden section to ~1e-9 of its log.
  const ShiftFit fw = fit_wlf(T, yw, 30);
  CHECK(fw.function.C1() == Approx(17.44).epsilon(1e-6));
  CHECK(fw.function.C2_C() == Approx(51.6).epsilon(1e-6));
  CHECK(fw.max_abs_residual < 1e-8);
  const ShiftFit fa = fit_arrhenius(T, ya, 30);  // linear least squares: round-off only
  CHECK(fa.function.Ea_J_mol() == Approx(2.1e5).epsilon(1e-12));
  CHECK(fa.max_abs_residual < 1e-12);
}

TEST_CASE("van Gurp-Palmen: simple material passes, a complex one fails", "[master]") {
  const GKModel truth = testing::binder_truth();
  const ShiftFunction wlf = ShiftFunction::wlf(46, 10, 120);
  const auto iso = isotherms_of(testing::synthetic_sweeps(truth, wlf, testing::tfhrc_temps()));
  const VgpCheck ok = van_gurp_palmen(iso, {}, 1.0);
  REQUIRE(ok.pairs.size() == 6);
  for (const auto& p : ok.pairs) CHECK(p.overlap);
  // One curve in the vGP plane; only the interpolation between points remains (measured 0.004 deg).
  CHECK(ok.worst_rms_deg < 0.02);
  CHECK(ok.acceptable);

  // Thermorheologically complex: the spectrum's shape changes with temperature (the slow elements
  // stiffen relative to the fast ones as T rises), so no shift superposes the phase.
  Dataset d;
  for (double T : testing::tfhrc_temps()) {
    std::vector<KelvinElement> k = truth.kelvin();
    const double s = std::pow(10.0, 0.01 * (T - 46));
    for (std::size_t i = 10; i < k.size(); ++i) {
      k[i].E_Pa *= s;
      k[i].C_Pa_s *= s;
    }
    const GKModel gT = GKModel::generalized_kelvin(truth.Em_Pa(), truth.Cm_Pa_s() * s, k);
    const Dataset one = testing::synthetic_sweeps(gT, wlf, {T});
    d.points.insert(d.points.end(), one.points.begin(), one.points.end());
  }
  const VgpCheck bad = van_gurp_palmen(isotherms_of(d), {}, 1.0);
  INFO(bad.verdict);
  CHECK(bad.worst_rms_deg > 1.0);
  CHECK_FALSE(bad.acceptable);
  CHECK_THAT(bad.verdict, Catch::Contains("NOT acceptable"));
}
