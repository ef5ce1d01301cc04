// The aggregate phase (diagnose/dem/plateau_split.hpp, aggregate_skeleton.hpp, aggregate_phase.hpp)
// on the 148-particle cubic array: the exact split of a solid law into G_e and a liquid, the
// skeleton's plateau constant c (the same at f_0 and f_0 / 100 for a rigid skeleton, and the
// plateau per Pa of skeleton spring), and a skeleton that does not percolate reported, not run.
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>

#include "dem_cases.hpp"
#include "vedem/core/log_spaced.hpp"
#include "vedem/diagnose/dem/aggregate_phase.hpp"
#include "vedem/diagnose/dem/plateau_split.hpp"
#include "vedem/experiment/delta_calibration.hpp"
#include "vedem/rheology/gk_from_prony.hpp"

using namespace vedem;
using namespace vedem::diagnose::dem;
using Catch::Matchers::Contains;

namespace {

AggregateChoice choice(double fraction) {
  AggregateChoice c;
  c.fraction = fraction;
  c.source = "test";
  return c;
}

}  // namespace

TEST_CASE("split_plateau: G* = G_e + G*_L exactly, L a liquid", "[diagnose_dem][aggregate]") {
  const GKModel solid = testing::solid_law();
  const std::vector<double> grid = log_spaced(1e-6, 1e6, 49);
  const PlateauSplit s = split_plateau(solid, grid);
  CHECK(s.G_e_Pa == solid.equilibrium_modulus_Pa());
  // 1/G_e = 1/E_m + sum 1/E_k of the law's springs.
  CHECK(s.G_e_Pa == Approx(1.0 / (1e-8 + 1e-7 + 1.0 / 3e6 + 1e-6)).epsilon(1e-12));
  CHECK(s.error.n == 49);
  // Prony round trip: round-off (measured ~1e-14 %); 1e-9 % leaves the conditioning of the
  // 3-element conversion room and still fails any real error.
  CHECK(s.error.max_Gstar_pct < 1e-9);
  CHECK(s.error.max_phase_deg < 1e-9);
  // L flows: no plateau, its modulus vanishes with the frequency (|G*_L| ~ w eta_0).
  CHECK(!s.liquid.is_solid());
  const double w = 1e-9;
  CHECK(std::abs(s.liquid.modulus(w)) < 1e-6 * s.G_e_Pa);
  CHECK(std::abs(solid.modulus(w)) == Approx(s.G_e_Pa).epsilon(1e-6));
}

TEST_CASE("plateau_constant: a rigid skeleton gives the same c at f_0 and f_0 / 100",
          "[diagnose_dem][aggregate]") {
  const Specimen s = testing::cubic_148();
  const PlateauSplit split = split_plateau(testing::solid_law(), {0.01, 1.0, 100.0});
  // 85 % of the sites of the simple cubic lattice (site percolation threshold 0.31).
  const TwoPhaseSpecimen two = two_phase_specimen(s, choice(0.85));
  CHECK(two.aggregate_particles > 0);
  CHECK(std::abs(two.fraction_achieved - 0.85) < 1.0 / 148);  // within one particle's volume
  const SystemOptions so;
  const double delta = calibrate_delta(s, split.liquid, 1.0, so, {1.0}).delta;
  int solves = 0;
  const PlateauConstant pc =
      plateau_constant(two.specimen, so, delta, 1.0, split.liquid, split.G_e_Pa, 0.01, &solves);
  CHECK(solves == 2);
  CHECK(pc.f0_Hz <= 0.01 / 100.0);
  CHECK(std::abs(split.liquid.modulus(omega_from_hz(pc.f0_Hz))) <= 1e-6 * split.G_e_Pa);
  REQUIRE(pc.percolates);
  // The mastic carries at most 1e-6 of the plateau at f_0 and 1e-8 at f_0 / 100, so a rigid
  // skeleton's c agrees between them to 1e-6 / c (c = 0.30 here): 1e-5 allows that, far inside
  // the 1e-3 that decides percolation. (Measured 9e-12: a liquid's modulus there is nearly all
  // loss, i w eta_0, and adds to the real part c only at second order.)
  CHECK(std::abs(pc.c_check / pc.c - 1.0) < 1e-5);
  // c is at most 1: with the spring in every bond delta makes the DEM give exactly G_e (the
  // identity), and the skeleton is a sub-network of those bonds (Rayleigh).
  CHECK(pc.c > 0.0);
  CHECK(pc.c <= 1.0 + 1e-9);
  // By linearity c is the plateau per Pa of skeleton spring: with E_a = G_e / c the two-phase
  // DEM at f_0 is G_e, to the mastic's share (|G*_L| <= 1e-6 G_e in its bonds, held by a skeleton
  // of stiffness c: at most a few 1e-6; measured 1.1e-6).
  const DemSystem sys = two_phase_system(two.specimen, so, delta, 1.0, split.liquid,
                                         with_parallel_spring(split.liquid, split.G_e_Pa / pc.c));
  const std::complex<double> G = quasi_static_modulus(sys, pc.f0_Hz, &solves);
  CHECK(std::abs(G / split.G_e_Pa - 1.0) < 1e-5);
}

TEST_CASE("dem_aggregate_run: a percolating skeleton is run against the extended law",
          "[diagnose_dem][aggregate]") {
  const Specimen s = testing::cubic_148();
  const GKModel solid = testing::solid_law();
  const diagnose::ExtendedModel m = testing::one_isotherm(solid);
  const auto pts = testing::points_of(solid, calibrate::ModulusKind::shear, 16, 0.1, 100.0);
  const DemAggregateRun a =
      dem_aggregate_run(s, SystemOptions{}, 1.0, false, m, pts, 4, choice(0.85));
  INFO(a.reason);
  REQUIRE(a.done);
  CHECK(a.percolates);
  CHECK(a.E_a_Pa == Approx(a.G_e_Pa / a.c).epsilon(1e-12));
  CHECK(a.decomposition.max_Gstar_pct < 1e-9);  // the split, as above
  // The mastic calibration never accepts a step that raises the largest mismatch.
  CHECK(a.mastic_calibration.max_Gstar_pct <= a.interaction.max_Gstar_pct);
  CHECK(a.run.per_temperature.size() == 1);
  CHECK(a.run.dem_vs_law.n == 16);
  // The data are the law itself, so model form is zero (round-off) and the DEM's error against
  // the data is its error against the law.
  CHECK(a.run.model_form.max_Gstar_pct < 1e-10);
  CHECK(a.run.dem_vs_data.Gstar_pct == Approx(a.run.dem_vs_law.Gstar_pct).epsilon(1e-6));
}

TEST_CASE("dem_aggregate_run: a skeleton that does not percolate is reported, not run",
          "[diagnose_dem][aggregate]") {
  // 10 % of the sites: about 15 scattered particles, far below site percolation (0.31), so no
  // skeleton spans the plates and c falls with the frequency with the mastic that holds it
  // (measured 1.9e-13 at f_0 and 1.9e-17 at f_0 / 100).
  const Specimen s = testing::cubic_148();
  const GKModel solid = testing::solid_law();
  const diagnose::ExtendedModel m = testing::one_isotherm(solid);
  const auto pts = testing::points_of(solid, calibrate::ModulusKind::shear, 16, 0.1, 100.0);
  const DemAggregateRun a =
      dem_aggregate_run(s, SystemOptions{}, 1.0, false, m, pts, 4, choice(0.1));
  CHECK(!a.done);
  CHECK(!a.percolates);
  CHECK(!(std::abs(a.c_check / a.c - 1.0) <= 1e-3));
  CHECK_THAT(a.reason, Contains("does not carry a plateau at volume fraction") &&
                           Contains("(test)") && Contains("--dem-aggregate-fraction"));
  // Not run: delta and the two solves for c only, no mastic calibration, no DEM of the points.
  CHECK(a.run.solves == 3);
  CHECK(a.mastic_iterations == 0);
  CHECK(a.run.per_temperature.empty());
  CHECK(a.run.dem_vs_data.n == 0);
  CHECK(a.E_a_Pa == 0.0);
}
