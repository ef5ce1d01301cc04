// The preconditioned Krylov frequency-domain solve equals the direct complex LU, with its own
// residual far below what the solver is used for.
#include <catch2/catch.hpp>
#include <cmath>

#include "../system/small_specimen.hpp"
#include "vedem/integrate/frequency_solver.hpp"

using namespace vedem;
using namespace vedem::testing;

namespace {
const double kTwoPi = 2.0 * M_PI;

std::vector<SystemOptions> prescribed_plate_options() {
  std::vector<SystemOptions> out;
  for (const SystemOptions& o : all_plate_options())
    if (o.drive == PlateDrive::prescribed) out.push_back(o);
  return out;
}
}  // namespace

TEST_CASE(
    "Krylov frequency solve equals the complex LU on mixed laws, elastic walls, with and without "
    "inertia") {
  // Three laws of different phase angles (GK9, Burgers + solid, Maxwell), so P^-1 K* is not a
  // scalar and GMRES has to work; both plate modes, rigid and elastic walls.
  const Specimen s = small_specimen(4, 4, 5, true);
  const BondMaterials mats = two_phase_materials();
  for (const SystemOptions& o : prescribed_plate_options()) {
    const DemSystem sys(s, mats, o);
    for (bool inertia : {false, true}) {
      FrequencySolverOptions ko, lo;
      ko.lu_fallback = false;  // a Krylov failure must show, not be hidden by the fallback
      lo.method = FrequencyMethod::lu;
      FrequencySolver kry(sys, inertia, ko), lu(sys, inertia, lo);
      for (double f : {1e-3, 1.0, 1e3, 1e5}) {
        const FrequencyResult rk = kry.solve(kTwoPi * f);
        const FrequencyResult rl = lu.solve(kTwoPi * f);
        std::complex<double> dq2 = 0.0;
        double q2 = 0.0;
        for (std::size_t i = 0; i < kry.displacement().size(); ++i) {
          dq2 += std::norm(kry.displacement()[i] - lu.displacement()[i]);
          q2 += std::norm(lu.displacement()[i]);
        }
        const double dR =
            std::abs(rk.plate_stiffness - rl.plate_stiffness) / std::abs(rl.plate_stiffness);
        const double dQ = std::sqrt(std::abs(dq2) / q2);
        INFO("mode " << int(o.mode) << " bonding " << int(o.plates) << " inertia " << inertia
                     << " f " << f << " Hz: iterations " << rk.iterations << ", residual krylov "
                     << rk.relative_residual << ", lu " << rl.relative_residual << " after "
                     << rl.refinement_steps << " refinement steps; difference R " << dR << ", Q "
                     << dQ);
        CHECK(rk.method == "krylov");
        CHECK(rk.krylov_converged);
        // The Krylov solve stops on the recomputed residual: it must be below its tolerance.
        CHECK(rk.relative_residual <= ko.rtol);
        // The LU alone leaves scaled residuals of 1e-12..6e-10 here (it grows with the
        // conditioning); iterative refinement must bring it to the same tolerance.
        CHECK(rl.method == "lu");
        CHECK(rl.relative_residual <= lo.rtol);
        // Both now solve the same system to 1e-12: the answers differ by at most the condition
        // number of the scaled system times 2e-12. The plate stiffness, a work-like quantity
        // b^T K* (b s + B Q), is insensitive to the ill-determined directions of Q.
        CHECK(dR <= 1e-9);
        CHECK(dQ <= 1e-8);  // measured <= 2.3e-11
      }
    }
  }
}

TEST_CASE("one law everywhere: the preconditioner is exact up to a complex scalar") {
  // K* = k*(w) K_1 and P = |k*(w)| K_1 without inertia: the Krylov space of the scalar k*/|k*| is
  // exhausted after one iteration (a second may be taken to confirm the residual).
  const Specimen s = small_specimen(4, 4, 5, true);
  const DemSystem sys(s, BondMaterials(BondMaterial{test_gk9(), std::nullopt, 1.9, 0.6}),
                      SystemOptions{});
  FrequencySolver kry(sys, false);
  for (double f : {1e-2, 1.0, 1e2}) {
    const FrequencyResult r = kry.solve(kTwoPi * f);
    INFO("f " << f << " Hz: iterations " << r.iterations << ", residual " << r.relative_residual);
    CHECK(r.method == "krylov");
    CHECK(r.iterations <= 2);
    CHECK(r.relative_residual <= 1e-12);
  }
}

TEST_CASE("Krylov solve that cannot converge falls back to the LU or throws, as asked") {
  const DemSystem sys(small_specimen(4, 4, 5, true), two_phase_materials(), SystemOptions{});
  FrequencySolverOptions o;
  o.max_iterations = 1;  // mixed laws: one GMRES iteration cannot reach 1e-12
  o.restart = 1;
  FrequencySolver fb(sys, true, o);
  const FrequencyResult r = fb.solve(kTwoPi * 10.0);
  CHECK(r.method == "lu");
  CHECK_FALSE(r.krylov_converged);
  CHECK(r.iterations == 1);
  CHECK(r.relative_residual <= o.rtol);
  o.lu_fallback = false;
  FrequencySolver strict(sys, true, o);
  CHECK_THROWS_WITH(strict.solve(kTwoPi * 10.0), Catch::Contains("GMRES did not reach rtol") &&
                                                     Catch::Contains("max_iterations = 1"));
}

TEST_CASE("frequency solver options are checked") {
  const DemSystem sys(small_specimen(3, 3, 3, true), two_phase_materials(), SystemOptions{});
  FrequencySolverOptions o;
  o.rtol = 0.0;
  CHECK_THROWS_WITH(FrequencySolver(sys, true, o), Catch::Contains("rtol = 0 must be positive"));
  o = {};
  o.rtol = 2.0;
  CHECK_THROWS_WITH(FrequencySolver(sys, true, o), Catch::Contains("must be below 1"));
  o = {};
  o.max_iterations = 0;
  CHECK_THROWS_WITH(FrequencySolver(sys, true, o),
                    Catch::Contains("max_iterations = 0 must be at least 1"));
  o = {};
  o.restart = 0;
  CHECK_THROWS_WITH(FrequencySolver(sys, true, o), Catch::Contains("restart = 0"));
  o = {};
  o.max_refinement_steps = -1;
  CHECK_THROWS_WITH(FrequencySolver(sys, true, o),
                    Catch::Contains("max_refinement_steps = -1 must not be negative"));
  o = {};
  o.reuse_max_iterations = 0;
  CHECK_THROWS_WITH(FrequencySolver(sys, true, o),
                    Catch::Contains("reuse_max_iterations = 0 must be at least 1"));
  o = {};
  o.max_refinement_steps = -1;
  CHECK_THROWS_WITH(FrequencySolver(sys, true, o),
                    Catch::Contains("max_refinement_steps = -1 must not be negative"));
  FrequencySolver ok(sys, true);
  CHECK_THROWS_WITH(ok.solve(-1.0), Catch::Contains("omega_rad_s"));
}

TEST_CASE(
    "reusing the preconditioner factor over a sweep gives the same answers with fewer "
    "factorizations") {
  const Specimen s = small_specimen(4, 4, 5, true);
  for (bool mixed : {false, true}) {
    const BondMaterials mats =
        mixed ? two_phase_materials()
              : BondMaterials(BondMaterial{test_gk9(), std::nullopt, 1.9, 0.6});
    const DemSystem sys(s, mats, SystemOptions{});
    FrequencySolverOptions ro;
    ro.reuse_factor = true;
    ro.lu_fallback = false;
    FrequencySolver reuse(sys, true, ro), fresh(sys, true);
    int solves = 0;
    for (double lf = -2.0; lf <= 2.0001; lf += 0.25, ++solves) {
      const double w = kTwoPi * std::pow(10.0, lf);
      const FrequencyResult a = reuse.solve(w), b = fresh.solve(w);
      INFO("mixed " << mixed << " f " << std::pow(10.0, lf) << " Hz: reused " << a.factor_reused
                    << ", iterations " << a.iterations << ", residual " << a.relative_residual);
      CHECK(a.relative_residual <= ro.rtol);
      // Same system, both residuals <= 1e-12: as in the LU comparison above.
      CHECK(std::abs(a.plate_stiffness - b.plate_stiffness) <= 1e-9 * std::abs(b.plate_stiffness));
    }
    CHECK(fresh.factorizations() == solves);
    INFO("mixed " << mixed << ": " << reuse.factorizations() << " factorizations for " << solves
                  << " frequencies");
    // One law: P(w) differs between frequencies only by scale and by w^2 M (~1e-10 of K here), so
    // the first factor serves the whole sweep.
    if (!mixed)
      CHECK(reuse.factorizations() == 1);
    else
      CHECK(reuse.factorizations() < solves);
  }
}
