// Model I bonds calibrated on a specimen (diagnose/dem/model_I.hpp): on the 148-particle cubic
// array the calibrated bond moduli give the shear law in torsion and the axial law in axial
// loading at every grid frequency, to the secant iteration's tolerance; on a small random packing
// a ratio no passive bonds can carry is refused with the reason.
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>

#include "dem_cases.hpp"
#include "vedem/diagnose/dem/model_I.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/specimen/laguerre_packing.hpp"

using namespace vedem;
using namespace vedem::diagnose::dem;
using Catch::Matchers::Contains;

namespace {

using Complex = std::complex<double>;

// The Maxwell bond law whose modulus at w is z (z passive).
GKModel maxwell_at(Complex z, double w) {
  const double phi = std::arg(z);
  return GKModel::maxwell(std::abs(z) / std::cos(phi), std::abs(z) / (w * std::sin(phi)));
}

Complex solve(const Specimen& s, PlateMode mode, const GKModel& N, const GKModel& T, double f) {
  SystemOptions so;
  so.mode = mode;
  const FrequencyPoint fp = frequency_point_exact(
      DemSystem(s, BondMaterials(BondMaterial{N, T, 1.0, 1.0}), so), f, false);
  return std::polar(fp.modulus_Pa, fp.phase_deg * kRadPerDeg);
}

// Shear and axial rows at 16 frequencies, 0.1-100 rad/s: 3 decades, a grid of 13.
std::vector<diagnose::DataPoint> shear_and_axial(const GKModel& G, const GKModel& E) {
  auto pts = testing::points_of(G, calibrate::ModulusKind::shear, 16, 0.1, 100.0);
  for (const auto& p : testing::points_of(E, calibrate::ModulusKind::axial, 16, 0.1, 100.0))
    pts.push_back(p);
  return pts;
}

}  // namespace

TEST_CASE("calibrate_model_I: the bond moduli found give G* in torsion and E* in axial loading",
          "[diagnose_dem][model_I]") {
  const Specimen s = testing::cubic_148();
  const GKModel G = testing::liquid_law(), E = testing::axial_law();
  const diagnose::ExtendedModel m = testing::one_isotherm(G, E);
  const auto pts = shear_and_axial(G, E);
  const ModelICalibration c = calibrate_model_I(s, SystemOptions{}, m, pts);
  INFO(c.note);
  REQUIRE(c.done);
  CHECK(c.grid_points == 13);
  REQUIRE(c.grid_Hz.size() == 13);
  REQUIRE(c.bond_n.size() == 13);
  REQUIRE(c.bond_t.size() == 13);
  for (std::size_t i = 0; i < c.grid_Hz.size(); ++i) {
    const double f = c.grid_Hz[i], w = omega_from_hz(f);
    const Complex Gt = G.modulus(w), Et = E.modulus(w);
    const GKModel N = maxwell_at(c.bond_n[i], w), T = maxwell_at(c.bond_t[i], w);
    const Complex Gd = solve(s, PlateMode::torsion, N, T, f);
    const Complex Ed = solve(s, PlateMode::axial, N, T, f);
    INFO("f = " << f << " Hz");
    // The secant iteration stops at |G/E - target| <= 1e-8 |target| (measured at most 2.1e-10);
    // the Maxwell laws rebuilt from n and t and the two sparse solves add round-off (~1e-14),
    // hence 1.01e-8.
    CHECK(std::abs((Gd / Ed) / (Gt / Et) - 1.0) <= 1.01e-8);
    // n and t are scaled by E*_law / E*_DEM, exact by homogeneity up to round-off (measured
    // at most 1.5e-14; 1e-10 leaves room for the solves' conditioning).
    CHECK(std::abs(Ed / Et - 1.0) <= 1e-10);
    CHECK(std::abs(Gd / Gt - 1.0) <= 1.01e-8);
    // Both bonds passive, their ratio inside the reported range.
    CHECK(std::arg(c.bond_n[i]) > 0.0);
    CHECK(std::arg(c.bond_t[i]) > 0.0);
    CHECK(std::abs(c.bond_t[i] / c.bond_n[i]) >= c.alpha_min);
    CHECK(std::abs(c.bond_t[i] / c.bond_n[i]) <= c.alpha_max);
  }
  // The GK fits to those moduli carry the rest: the DEM modulus is monotone in every bond modulus
  // and homogeneous of degree one, so bond laws within a relative e of the moduli give a DEM
  // within e (to first order for complex moduli): the calibrated laws' DEM on the grid stays
  // within the larger fit error.
  const double fG = std::max(c.normal_fit.max_Gstar_pct, c.tangential_fit.max_Gstar_pct);
  const double fP = std::max(c.normal_fit.max_phase_deg, c.tangential_fit.max_phase_deg);
  CHECK(c.shear.n == 13);
  CHECK(c.shear.max_Gstar_pct <= fG);
  CHECK(c.shear.max_phase_deg <= fP);
  CHECK(c.axial.max_Gstar_pct <= fG);
  CHECK(c.axial.max_phase_deg <= fP);

  // Their DEM over the shear points: delta 1, the calibration's solves plus one per chosen
  // frequency (4 of the 16).
  const auto shear = testing::points_of(G, calibrate::ModulusKind::shear, 16, 0.1, 100.0);
  const DemLawRun r =
      model_I_run(s, SystemOptions{}, false, m, c, shear, calibrate::ModulusKind::shear, 4);
  CHECK(r.delta == 1.0);
  CHECK(r.solves == c.solves + 4);
  CHECK(r.dem_vs_law.n == 16);
  CHECK(r.per_temperature.size() == 1);
}

TEST_CASE(
    "calibrate_model_I: any ratio is carried on the cubic array, and one no passive bonds can "
    "carry is refused on a random packing, with the reason",
    "[diagnose_dem][model_I]") {
  // |G*/E*| = 1e-5. On the cubic array torsion strains only the tangential chains and axial
  // loading only the normal ones (the lattice has no diagonal bonds), so the ratio is carried.
  const GKModel G = testing::liquid_law(), E = G.scaled(1e5);
  const diagnose::ExtendedModel m = testing::one_isotherm(G, E);
  const auto pts = shear_and_axial(G, E);
  {
    const ModelICalibration c = calibrate_model_I(testing::cubic_148(), SystemOptions{}, m, pts);
    INFO(c.note);
    CHECK(c.done);
  }
  // A random packing's shear stiffness owes much to its normal bonds, so even tangential bonds
  // 1e-3 of the normal ones give a |G*/E*| far above 1e-5 (measured ~0.2 on such packings): the
  // tangential modulus would have to be negative. (The 300-cell packing of
  // tests/commands/test_diagnose_dem_uniaxial.cpp: smaller ones do not relax to the overlap limit
  // in a disc this thin.)
  RandomPackingOptions ro;
  ro.diameter_m = 2.4e-3;
  ro.height_m = 1.0e-3;
  ro.particles = 300;
  ro.diameter_min_m = 0.3e-3;
  ro.diameter_max_m = 0.34e-3;
  const Specimen random = make_laguerre_packing(ro);
  const ModelICalibration c = calibrate_model_I(random, SystemOptions{}, m, pts);
  CHECK(!c.done);
  CHECK_THAT(c.note, Contains("no passive bond moduli (phase 0-90 deg) reproduce G*/E* = 1e-05") &&
                         Contains("(tangential 1e-3 x normal)") && Contains("|G/E| >= 1/3"));
  CHECK(c.grid_points == 13);
  CHECK(c.bond_n.empty());  // refused at the first grid frequency
}
