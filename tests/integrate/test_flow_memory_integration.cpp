// Bonds with flow memory integrated in time: the explicit integrator (Strang-split memory transfer
// around the exact linear chain step, ContactLaw::step) converges at second order to a CVODE
// (KLU, analytic Jacobian re-assembled at the state) run at tight rtol on a tiny specimen, and
// the solvers that need a linear system refuse a system with memory, naming the rule.
#include <catch2/catch.hpp>
#include <cmath>

#include "../system/small_specimen.hpp"
#include "vedem/core/error.hpp"
#include "vedem/integrate/condensed_solver.hpp"
#include "vedem/integrate/cvode_integrator.hpp"
#include "vedem/integrate/explicit_integrator.hpp"
#include "vedem/integrate/frequency_solver.hpp"

using namespace vedem;
using namespace vedem::testing;
using Catch::Matchers::Contains;

namespace {

BondMaterial memory_gk9(double gamma_c) {
  BondMaterial m{test_gk9(), std::nullopt, 1.9, 0.6};
  m.memory_strain = gamma_c;
  return m;
}

}  // namespace

TEST_CASE("explicit integration of memory bonds is second order against tight CVODE") {
  // 12 particles (4 free) between rigid plates, GK9 bonds with gamma_c = 5e-5, an axial strain
  // history e(t) = 5e-4 (1 - cos(2 pi t / T)) over T = 2 ms. Bond stresses ~ E_m e ~ 3e5 Pa flow
  // at ~0.1 1/s, so the memory rate |flow rate| / gamma_c reaches ~2e3 1/s: by the end the
  // permanent offsets hold a fifth of the fast Kelvin elements' displacement, and the plate
  // reaction differs from the linear bonds' by 8.5 % of its amplitude (checked).
  // Masses x 1e4 (w_max = 1.5e5 rad/s, critical step 1.3e-5 s): the explicit errors are then far
  // above CVODE's at a few hundred steps, and the drive (3.1e3 rad/s) stays quasi-static.
  // Explicit steps 0.8, 0.4, 0.2, 0.1 x the critical step; error = max over 20 samples of
  // |R_explicit - R_cvode| / max |R|. Measured 9.0e-5, 2.5e-5, 6.3e-6, 1.6e-6: orders 1.84, 2.00,
  // 2.00. (With the second half of the transfer at the start force's rate instead, a rate lagging
  // by half a step, the same runs measured orders 1.05, 1.07, 1.04: the test sees a first-order
  // memory update.) The reference: CVODE rtol 1e-9 (BDF order <= 5); rtol 1e-8 differs from it by
  // 2.2e-8, so its own error is ~1e-9, 1e-3 of the smallest explicit error.
  const double gamma_c = 5e-5;
  SystemOptions so;
  so.mode = PlateMode::axial;
  so.mass_scale = 1e4;
  const Specimen sp = small_specimen(2, 2, 3, true);
  const DemSystem sys(sp, BondMaterials(memory_gk9(gamma_c)), so);
  REQUIRE(sys.free_particles() == 4);
  REQUIRE(sys.layout().memory_contacts == sys.layout().active_contacts);
  BondMaterial plain = memory_gk9(gamma_c);
  plain.memory_strain = std::nullopt;
  const DemSystem lin(sp, BondMaterials(plain), so);
  const double T = 2e-3, w = 2 * kPi / T, s0 = 5e-4 * sys.height_m();
  const PlateInput drive = [=](double t) { return s0 * (1.0 - std::cos(w * t)); };
  const int samples = 20;
  auto history = [&](const DemSystem& s, Integrator& in) {
    std::vector<double> y(s.state_size(), 0.0), R;
    in.reset(0.0, y);
    for (int k = 1; k <= samples; ++k) {
      const double t = T * k / samples;
      in.advance(t, y);
      R.push_back(s.plate_reaction(y.data(), drive(t)));
    }
    return R;
  };
  auto max_diff = [](const std::vector<double>& a, const std::vector<double>& b) {
    double d = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) d = std::max(d, std::abs(a[k] - b[k]));
    return d;
  };
  CvodeOptions co;
  co.rtol = 1e-9;
  co.displacement_scale_m = 1e-3 * 1e-4;  // strain 1e-3 on the 1e-4 m lattice
  co.velocity_scale_m_s = co.displacement_scale_m * sys.max_frequency_rad_s();
  CvodeIntegrator cv(sys, drive, co);
  const auto ref = history(sys, cv);
  const IntegratorSummary cs = cv.summary();
  CvodeOptions loose = co;
  loose.rtol = 1e-8;
  CvodeIntegrator cv8(sys, drive, loose);
  const auto R8 = history(sys, cv8);
  CvodeIntegrator cvl(lin, drive, co);
  const auto Rlin = history(lin, cvl);
  double amp = 0.0;
  for (double r : ref) amp = std::max(amp, std::abs(r));
  const double ref_check = max_diff(R8, ref) / amp, effect = max_diff(Rlin, ref) / amp;
  INFO("CVODE rtol 1e-9: " << cs.one_line() << "; rtol 1e-8 differs by " << ref_check
                           << "; memory changes the reaction by " << effect);
  // The Jacobian is re-assembled at the state (DemSystem::is_linear() is false): CVODE's default
  // re-evaluation, at least once after the first.
  CHECK(cs.jac_evals >= 2);
  CHECK(effect > 0.05);

  const double dt_crit = ExplicitIntegrator(sys, drive, ExplicitOptions{}).critical_dt();
  std::vector<double> err;
  for (double f : {0.8, 0.4, 0.2, 0.1}) {
    ExplicitOptions eo;
    eo.dt_s = f * dt_crit;
    ExplicitIntegrator ex(sys, drive, eo);
    err.push_back(max_diff(history(sys, ex), ref) / amp);
  }
  CHECK(ref_check < 0.1 * err.back());  // the reference's error is below 1e-2 of the smallest
  for (std::size_t k = 1; k < err.size(); ++k) {
    const double order = std::log2(err[k - 1] / err[k]);
    INFO("dt " << (0.8 / (1 << k)) << " x critical: error " << err[k] << ", order " << order);
    CHECK(order > 1.75);
    if (k >= 2) CHECK(order == Approx(2.0).margin(0.1));
  }
  CHECK(err.front() < 2e-4);
}

TEST_CASE("the condensed and frequency-domain solvers refuse a system with memory bonds") {
  const DemSystem sys(small_specimen(2, 2, 3, true), BondMaterials(memory_gk9(1e-2)),
                      SystemOptions{});
  REQUIRE_FALSE(sys.is_linear());
  CHECK_THROWS_WITH(CondensedSolver(sys),
                    Contains("the condensed linear solver needs a linear system") &&
                        Contains("memory_strain") && Contains("nonlinear") &&
                        Contains("kind = \"cvode\" with linear_solver = \"klu\""));
  CHECK_THROWS_WITH(
      FrequencySolver(sys, true),
      Contains("the frequency-domain solver needs a linear system") && Contains("memory_strain"));
  CvodeOptions o;
  o.linear_solver = LinearSolver::condensed;
  CHECK_THROWS_WITH(CvodeIntegrator(
                        sys, [](double) { return 0.0; }, o),
                    Contains("condensed linear solver") && Contains("memory_strain"));
  // With KLU it is accepted.
  o.linear_solver = LinearSolver::klu;
  CHECK_NOTHROW(CvodeIntegrator(
      sys, [](double) { return 0.0; }, o));
}
