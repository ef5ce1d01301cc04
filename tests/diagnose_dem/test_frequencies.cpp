// The pieces that place and read the DEM solves and map a law to bonds (diagnose/dem/
// frequencies.hpp, bonds.hpp, table6.hpp): exact on cases whose answer is known by construction.
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>

#include "dem_cases.hpp"
#include "vedem/diagnose/dem/bonds.hpp"
#include "vedem/diagnose/dem/frequencies.hpp"
#include "vedem/diagnose/dem/table6.hpp"

using namespace vedem;
using namespace vedem::diagnose::dem;
using calibrate::ModulusKind;

TEST_CASE("ratio_at: ln r linear in ln f is reproduced, and held beyond the ends",
          "[diagnose_dem][frequencies]") {
  // r(f) = exp(a + b ln f) with complex a, b: ln r is linear in ln f, so the interpolation is
  // exact between the nodes up to round-off.
  const std::complex<double> a(0.1, 0.2), b(-0.05, 0.03);
  auto r_of = [&](double f) { return std::exp(a + b * std::log(f)); };
  const std::vector<double> f{0.1, 1.0, 30.0};
  const std::vector<std::complex<double>> r{r_of(0.1), r_of(1.0), r_of(30.0)};
  for (double x : {0.1, 0.3, 1.0, 7.0, 30.0})
    CHECK(std::abs(ratio_at(f, r, x) / r_of(x) - 1.0) < 1e-14);
  CHECK(ratio_at(f, r, 0.01) == r.front());
  CHECK(ratio_at(f, r, 100.0) == r.back());
  CHECK(ratio_at({2.0}, {r_of(2.0)}, 50.0) == r_of(2.0));
}

TEST_CASE("chosen_frequencies and calibration_grid", "[diagnose_dem][frequencies]") {
  // Distinct frequencies (within 1e-9 relative) when at most n, else n log-spaced.
  const auto few = chosen_frequencies({3.0, 1.0, 1.0 * (1 + 1e-12), 2.0}, 5);
  CHECK(few == std::vector<double>{1.0, 2.0, 3.0});
  const auto many = chosen_frequencies({1.0, 2.0, 5.0, 10.0, 20.0, 100.0}, 3);
  REQUIRE(many.size() == 3);
  CHECK(many[0] == 1.0);
  CHECK(many[1] == Approx(10.0).epsilon(1e-14));
  CHECK(many[2] == 100.0);
  // 4 per decade, ends included: 3 decades -> 13, and at least 2.
  CHECK(calibration_grid(0.01, 10.0).size() == 13);
  CHECK(calibration_grid(1.0, 1.0 + 1e-6).size() == 2);
}

TEST_CASE("reduced_range and law_at follow the model's own shifts", "[diagnose_dem][bonds]") {
  diagnose::ExtendedModel m = testing::one_isotherm(testing::liquid_law());
  m.T_C = {28.0, 46.0};
  m.log10_aT = {2.0, 0.0};
  m.log10_bT = {0.1, 0.0};
  m.vertical = true;
  m.ref_group = 1;
  auto pts = testing::points_of(m.shear, ModulusKind::shear, 4, 1.0, 10.0);
  for (auto& p : pts) p.group = 1;  // at 46 C: reduced = physical
  pts[0].group = 0;                 // 1 rad/s at 28 C: reduced 100 rad/s
  const auto [lo, hi] = reduced_range(m, pts);
  CHECK(lo == Approx(std::pow(10.0, 1.0 / 3.0) / (2 * kPi)).epsilon(1e-14));
  CHECK(hi == Approx(100.0 / (2 * kPi)).epsilon(1e-14));
  // bT X*(aT w) at 28 C.
  const GKModel at28 = law_at(m, 0, ModulusKind::shear);
  const double w = 3.0;
  CHECK(std::abs(at28.modulus(w) / (std::pow(10.0, 0.1) * m.shear.modulus(100.0 * w)) - 1.0) <
        1e-13);
  // Model II: the law in every bond with the scenario's alpha; Model I with a separate chain.
  const BondMaterial b2 = bond_at(m, 1, ModulusKind::shear, 1.9, 0.7);
  CHECK(!b2.tangential);
  CHECK(b2.delta == 1.9);
  CHECK(b2.alpha == 0.7);
  m.axial = testing::axial_law();
  m.has_axial_rows = true;
  const BondMaterial b1 = bond_at(m, 1, ModulusKind::shear, 1.9, 0.7);
  REQUIRE(b1.tangential);
  CHECK(b1.alpha == 1.0);
  CHECK(std::abs(b1.normal.modulus(w) / testing::axial_law().modulus(w) - 1.0) < 1e-13);
  CHECK(std::abs(b1.tangential->modulus(w) / m.shear.modulus(w) - 1.0) < 1e-13);
}

TEST_CASE("table6: one row per shared temperature, the all row from the overall errors",
          "[diagnose_dem][table6]") {
  DemLawRun b, e, a;
  auto summary = [](double g) {
    calibrate::ErrorSummary s;
    s.n = 1;
    s.Gstar_pct = g;
    return s;
  };
  for (double T : {10.0, 28.0, 46.0}) {
    b.per_temperature.push_back({T, summary(T + 1), summary(T + 2), summary(T + 3)});
    e.per_temperature.push_back({T, summary(T + 4), summary(T + 5), summary(T + 6)});
  }
  a.per_temperature = {b.per_temperature[0], b.per_temperature[1]};
  b.model_form = summary(100);
  b.dem_vs_data = summary(101);
  e.model_form = summary(102);
  e.dem_vs_data = summary(103);
  a.dem_vs_data = summary(104);
  const Table6 t = table6(b, e);
  REQUIRE(t.rows.size() == 3);
  CHECK(t.rows[1].T_C == 28.0);
  CHECK(t.rows[1].macro_baseline.Gstar_pct == 29.0);
  CHECK(t.rows[1].dem_baseline.Gstar_pct == 30.0);
  CHECK(t.rows[1].macro_extended.Gstar_pct == 32.0);
  CHECK(t.rows[1].dem_extended.Gstar_pct == 33.0);
  CHECK(!t.rows[1].dem_aggregate);
  CHECK(t.all.macro_baseline.Gstar_pct == 100.0);
  CHECK(t.all.dem_extended.Gstar_pct == 103.0);
  const Table6 ta = table6(b, e, &a);
  REQUIRE(ta.rows.size() == 2);  // the aggregate run has two temperatures
  REQUIRE(ta.rows[0].dem_aggregate);
  CHECK(ta.rows[0].dem_aggregate->Gstar_pct == 12.0);
  CHECK(ta.all.dem_aggregate->Gstar_pct == 104.0);
}
