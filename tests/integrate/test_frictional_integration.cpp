// Frictional bonds integrated in time: stick below the Coulomb limit, slip with the tangential
// force capped at mu |f_n| above it (CVODE + KLU, the Jacobian re-assembled at the state), CVODE
// and the explicit integrator (return mapping) agreeing on a tiny cyclic case, and the solvers that
// need a linear system refusing a frictional one.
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

// Two particles, A on the bottom plate and B on the top plate, joined by one bond whose normal is
// tilted by beta from the axis: an axial plate displacement w gives u_n = w cos(beta) and
// |u_t| = |w| sin(beta). Elastic law k_n = E A / L = 1e4 N/m, k_t = alpha k_n.
Specimen tilted_pair(double beta) {
  const double L = 1e-4;
  Specimen s;
  s.kind = "test";
  s.diameter_m = 4e-4;
  const Vec3 a{0.0, 0.0, 0.5e-4}, b{L * std::sin(beta), 0.0, 0.5e-4 + L * std::cos(beta)};
  s.height_m = b[2] + 0.5e-4;
  for (const Vec3& x : {a, b}) {
    Particle p;
    p.x_m = x;
    p.radius_m = 0.5e-4;
    p.mass_kg = 1e-9;
    p.inertia_kg_m2 = {1e-18, 1e-18, 1e-18, 0, 0, 0};
    s.particles.push_back(p);
  }
  Bond bd;
  bd.i = 0;
  bd.j = 1;
  bd.point_m = {0.5 * (a[0] + b[0]), 0.0, 0.5 * (a[2] + b[2])};
  bd.normal = {std::sin(beta), 0.0, std::cos(beta)};
  bd.area_m2 = 1e-8;
  bd.length_m = L;
  s.bonds.push_back(bd);
  s.plate_contacts.push_back({0, Plate::bottom, {0.0, 0.0, 0.0}, 1e-8, 0.5e-4});
  s.plate_contacts.push_back({1, Plate::top, {b[0], 0.0, s.height_m}, 1e-8, 0.5e-4});
  return s;
}

struct RampResult {
  std::vector<double> t, fn, ft, slip;  // per sample: normal force, |f_t|, |slip|
  double eta = 0.0, mu = 0.0, kn = 0.0, kt = 0.0;
  IntegratorSummary summary;
};

// Pushes the top plate down at V = 1e-4 m/s for 10 ms and records the bond's forces and slip.
RampResult compress(double beta, double mu) {
  BondMaterial m{GKModel(1e8, std::nullopt, {}), std::nullopt, 1.0, 1.0};
  m.friction_mu = mu;
  SystemOptions so;
  so.mode = PlateMode::axial;
  const DemSystem sys(tilted_pair(beta), BondMaterials(m), so);
  REQUIRE(sys.dof() == 0);
  REQUIRE(sys.state_size() == 2);  // the two slips (the elastic chains have no internal states)
  const double V = 1e-4;
  CvodeOptions o;
  o.rtol = 1e-8;
  o.displacement_scale_m = 1e-6;
  CvodeIntegrator cv(
      sys, [V](double t) { return -V * t; }, o);
  std::vector<double> y(2, 0.0);
  cv.reset(0.0, y);
  RampResult r;
  const auto& law = *sys.laws()[0].frictional;
  r.eta = law.eta_slip();
  r.mu = mu;
  r.kn = law.normal().k_m();
  r.kt = law.tangential().k_m();
  for (int k = 1; k <= 100; ++k) {
    const double t = 1e-4 * k;
    cv.advance(t, y);
    const auto f = sys.contact_force(0, y.data(), -V * t);
    r.t.push_back(t);
    r.fn.push_back(f[0]);
    r.ft.push_back(std::hypot(f[1], f[2]));
    r.slip.push_back(std::hypot(y[0], y[1]));
  }
  r.summary = cv.summary();
  return r;
}

}  // namespace

TEST_CASE("a tangential load below mu |f_n| sticks: no slip, the bonded force") {
  // alpha tan(beta) = tan(20 deg) = 0.364 < mu = 0.5: inside the cone all the way.
  const double beta = 20.0 * kPi / 180.0, V = 1e-4;
  const RampResult r = compress(beta, 0.5);
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    CHECK(r.fn[k] < 0.0);
    CHECK(r.ft[k] < r.mu * -r.fn[k]);
    // ds/dt is exactly zero inside the cone, so the slip never leaves zero and f_t = k_t u_t
    // (to the round-off of u_t = V t sin(beta)).
    CHECK(r.slip[k] == 0.0);
    CHECK(r.ft[k] == Approx(r.kt * V * r.t[k] * std::sin(beta)).epsilon(1e-12));
  }
}

TEST_CASE("above mu |f_n| it slips with the tangential force capped at mu |f_n|") {
  // alpha tan(45 deg) = 1 > mu = 0.5. Regularised slip: |f_t| - mu |f_n| = eta ds/dt (>= 0), and
  // once the start-up transient (time eta / k_t = 1e-6 s) has gone, the steady slip rate is
  //   ds/dt = V sin(beta) - mu (k_n / k_t) V cos(beta),
  // so the cap is exceeded by exactly eta ds/dt, here 3.5e-7 N on forces up to 7e-3 N (5e-5 of
  // |f_t|: the regularisation's tolerance). CVODE at rtol 1e-8 resolves the excess to about
  // rtol |f_t| / excess = 2e-4 of itself; the bound on it is 1e-2.
  const double beta = 45.0 * kPi / 180.0, V = 1e-4, mu = 0.5;
  const RampResult r = compress(beta, mu);
  const double rate = V * std::sin(beta) - mu * r.kn / r.kt * V * std::cos(beta);
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    const double cap = r.mu * -r.fn[k];
    CHECK(r.slip[k] > 0.0);
    CHECK(r.ft[k] >= cap);
    CHECK(r.ft[k] - cap <= r.eta * V * std::sin(beta));  // never more than eta x the drive's rate
    CHECK((r.ft[k] - cap) == Approx(r.eta * rate).epsilon(1e-2));
    // The slip takes up what the cone does not allow: s = V t sin(beta) - |f_t| / k_t.
    CHECK(r.slip[k] == Approx(V * r.t[k] * std::sin(beta) - r.ft[k] / r.kt).epsilon(1e-6));
  }
  CHECK(r.summary.jac_evals >= 1);
}

TEST_CASE("CVODE (KLU) and the explicit integrator agree on a tiny frictional cyclic test") {
  // 12 particles (4 free) between rigid plates, GK9 bonds with mu = 0.3 and a slip time of 1e-6 s,
  // two cycles of axial tension-compression at 100 Hz from rest (C1 ramp over the first cycle):
  // under compression the bonds' tangential forces are capped at 0.3 |f_n|, in tension at zero.
  // With slip_time_s given, both integrate the same regularised law (CVODE its ODE form, the
  // explicit integrator the viscoplastic incremental update).
  BondMaterial m{test_gk9(), std::nullopt, 1.9, 0.6};
  m.friction_mu = 0.3;
  m.slip_time_s = 1e-6;
  SystemOptions so;
  so.mode = PlateMode::axial;
  const Specimen sp = small_specimen(2, 2, 3, true);
  const DemSystem sys(sp, BondMaterials(m), so);
  BondMaterial bonded = m;
  bonded.friction_mu = std::nullopt;
  bonded.slip_time_s = std::nullopt;
  const DemSystem lin(sp, BondMaterials(bonded), so);
  REQUIRE(sys.free_particles() == 4);
  const double f = 100.0, w = 2 * kPi * f, s0 = 1e-7;
  const PlateInput drive = [=](double t) {
    const double ramp = t < 1.0 / f ? 0.5 * (1.0 - std::cos(kPi * t * f)) : 1.0;
    return s0 * ramp * std::sin(w * t);
  };
  auto history = [&](const DemSystem& s, Integrator& in, std::vector<double>* yend) {
    std::vector<double> y(s.state_size(), 0.0), R;
    in.reset(0.0, y);
    for (int k = 1; k <= 64; ++k) {  // the second cycle, 64 samples
      const double t = (1.0 + k / 64.0) / f;
      in.advance(t, y);
      R.push_back(s.plate_reaction(y.data(), drive(t)));
    }
    if (yend) *yend = y;
    return R;
  };
  CvodeOptions co;
  co.rtol = 1e-4;
  co.displacement_scale_m = 1e-8;
  co.velocity_scale_m_s = 1e-8 * sys.max_frequency_rad_s();
  CvodeIntegrator cv(sys, drive, co);
  std::vector<double> ycv;
  const auto Rc = history(sys, cv, &ycv);
  ExplicitIntegrator ex(sys, drive, ExplicitOptions{});
  const auto Re = history(sys, ex, nullptr);
  ExplicitIntegrator ex_lin(lin, drive, ExplicitOptions{});
  const auto Rl = history(lin, ex_lin, nullptr);
  double amp = 0.0, diff = 0.0, fric_effect = 0.0;
  for (std::size_t k = 0; k < Rc.size(); ++k) {
    amp = std::max(amp, std::abs(Rc[k]));
    diff = std::max(diff, std::abs(Rc[k] - Re[k]));
    fric_effect = std::max(fric_effect, std::abs(Rl[k] - Re[k]));
  }
  // Both regimes occur at the end (some bonds stick, some have slipped).
  int sticking = 0, slipping = 0;
  for (std::size_t ci = 0; ci < sys.contacts().size(); ++ci) {
    const auto& c = sys.contacts()[ci];
    if (!sys.laws()[c.law].frictional) continue;
    const auto fc = sys.contact_force(static_cast<int>(ci), ycv.data(), drive(2.0 / f));
    const double* sl =
        ycv.data() + 2 * sys.dof() + c.z_offset + sys.laws()[c.law].frictional->slip_offset();
    if (std::hypot(fc[1], fc[2]) < 0.999 * 0.3 * std::max(0.0, -fc[0])) ++sticking;
    if (sl[0] != 0.0 || sl[1] != 0.0) ++slipping;
  }
  INFO("max |R_cvode - R_explicit| / max |R| = "
       << diff / amp << ", friction effect " << fric_effect / amp << ", sticking " << sticking
       << ", slipped " << slipping << ", cvode " << cv.summary().one_line());
  CHECK(sticking > 0);
  CHECK(slipping > 0);
  // Tolerances: CVODE rtol 1e-4 (on the contact forces; measured 3.3e-5 from a rtol 1e-6 run,
  // which is 3.7e-6 from this explicit run); the explicit step (6.6e-8 s) is second order, 1.6e-7
  // from a run at half the step. Bound: 10 x rtol.
  CHECK(diff <= 1e-3 * amp);
  // ...and friction changes the reaction by far more than that.
  CHECK(fric_effect >= 0.05 * amp);
}

TEST_CASE("the condensed and frequency-domain solvers refuse a frictional system") {
  BondMaterial m{test_gk9(), std::nullopt, 1.9, 0.6};
  m.friction_mu = 0.3;
  const DemSystem sys(small_specimen(2, 2, 3, true), BondMaterials(m), SystemOptions{});
  CHECK_THROWS_WITH(CondensedSolver(sys), Contains("condensed linear solver") &&
                                              Contains("nonlinear") && Contains("klu") &&
                                              Contains("explicit"));
  CHECK_THROWS_WITH(FrequencySolver(sys, true),
                    Contains("frequency-domain solver") && Contains("nonlinear"));
  CvodeOptions o;
  o.linear_solver = LinearSolver::condensed;
  CHECK_THROWS_WITH(CvodeIntegrator(
                        sys, [](double) { return 0.0; }, o),
                    Contains("condensed linear solver"));
}
