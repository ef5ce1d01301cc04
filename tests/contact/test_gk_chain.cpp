// Tests of vedem::GKChain: analytic Jacobian vs finite differences, k*(w) vs the macroscopic
// G*(w), the order of the incremental step against the exact response to a sinusoidal
// displacement, exactness of the step for a linear (here constant) force, and input checks.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "laws_for_tests.hpp"
#include "vedem/contact/gk_chain.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/jacobian_check.hpp"
#include "vedem/rheology/prony.hpp"

using namespace vedem;
using vedem::testing::burgers_chain;
using vedem::testing::gk9_chain;

namespace {

// Exact force of a chain at rest at t = 0 under u(t) = u0 sin(w t): with the relaxation function
// G(t) = G_e + sum_j g_j exp(-t/lambda_j) (exact Prony conversion of the chain),
//   f(t) = G_e u(t) + sum_j g_j u0 w (a_j cos wt + w sin wt - a_j exp(-a_j t)) / (a_j^2 + w^2),
// a_j = 1/lambda_j (the convolution f = int G(t-s) u'(s) ds done in closed form).
struct ExactSine {
  PronySeries prony;
  double u0, w;
  double force(double t) const {
    double f = prony.G_e_Pa * u0 * std::sin(w * t);
    for (const auto& e : prony.elements) {
      const double a = 1.0 / e.lambda_s;
      f += e.G_Pa * u0 * w * (a * std::cos(w * t) + w * std::sin(w * t) - a * std::exp(-a * t)) /
           (a * a + w * w);
    }
    return f;
  }
};

// Max |f_step - f(t)| over the step points of (t_from, t_end], over the steady force amplitude
// |k*| u0, for the chain started (a) at rest, compared with the exact response from rest, or
// (b) on the exact periodic state, compared with the steady response Im(k* u0 exp(i w t)).
double sine_error(const GKChain& chain, const ExactSine& ex, bool periodic_start, double t_from,
                  double t_end, int steps) {
  const std::complex<double> F = chain.stiffness(ex.w) * ex.u0;  // steady force amplitude
  std::vector<double> z(chain.internal_count(), 0.0);
  if (periodic_start) {  // z_i = Im(F / (k_i + i w c_i)), z_vp = Im(F / (i w c_m)) at t = 0
    for (int i = 0; i < chain.kelvin_count(); ++i)
      z[i] = std::imag(F / std::complex<double>(chain.k()[i], ex.w * chain.c()[i]));
    if (chain.has_dashpot())
      z[chain.kelvin_count()] = std::imag(F / std::complex<double>(0.0, ex.w * chain.c_m()));
  }
  const double dt = t_end / steps;
  const auto coeffs = chain.step_coefficients(dt);
  double err = 0.0, u_prev = 0.0;
  for (int n = 1; n <= steps; ++n) {
    const double t = n * dt;
    const double u = ex.u0 * std::sin(ex.w * t);
    const double f = chain.step(u_prev, u, coeffs, z.data());
    const double fe =
        periodic_start ? std::imag(F * std::exp(std::complex<double>(0.0, ex.w * t))) : ex.force(t);
    if (t > t_from) err = std::max(err, std::abs(f - fe));
    u_prev = u;
  }
  return err / std::abs(F);
}

}  // namespace

TEST_CASE("GKChain: analytic ODE Jacobian matches central finite differences (9 elements)",
          "[contact][gk_chain]") {
  const GKChain chain = gk9_chain();
  const int m = chain.internal_count();
  REQUIRE(m == 10);
  const double u = 1.3e-6;
  std::vector<double> z(m);
  for (int j = 0; j < m; ++j) z[j] = 1e-7 * (0.3 + 0.07 * j) * (j % 2 ? -1.0 : 1.0);

  std::vector<double> dz_du(m), dz_dz(m * m);
  chain.rate_jacobian(dz_du.data(), dz_dz.data());
  // x = (u, z), y = (force, rates); the force is k_m (u - sum of z), so its row is k_m, -k_m, ...
  auto analytic = [&](std::int64_t row, std::int64_t col) {
    if (row == 0) return col == 0 ? chain.k_m() : -chain.k_m();
    return col == 0 ? dz_du[row - 1] : dz_dz[(row - 1) * m + col - 1];
  };
  std::vector<double> x{u};
  x.insert(x.end(), z.begin(), z.end());
  const JacobianFunction f = [&](const std::vector<double>& xs, std::vector<double>& y) {
    y[0] = chain.force(xs[0], xs.data() + 1);
    chain.rates(xs[0], xs.data() + 1, y.data() + 1);
  };
  // The law is linear, so central differences are exact up to round-off (core/jacobian_check.hpp):
  // step h = 1e-4 of the displacement scale 1e-6 m; the magnitudes of a row's terms sum to at most
  // S_i sum |x_j| = S_i 2.3e-6 m, so round-off is ~ eps x 2.3e-6 / 1e-10 = 5e-12 of the row S_i,
  // well inside the 1e-9 asked.
  JacobianCheckOptions o;
  o.scale = 1e-6;
  o.relative_step = 1e-4;
  o.tolerance = 1e-9;
  const JacobianCheckResult r = check_jacobian(f, x, 1 + m, analytic, o);
  INFO(r.text());
  CHECK(r.passed());
  CHECK(r.entries == (1 + m) * (1 + m));
}

TEST_CASE("GKChain: complex stiffness equals A/L delta times the macroscopic complex modulus",
          "[contact][gk_chain]") {
  using namespace vedem::testing;
  for (const GKModel& macro : {gk9_macro(), burgers_macro()}) {
    const GKChain chain = GKChain::from_macro(macro, kArea, kLength, kDelta);
    const double factor = kArea / kLength * kDelta;
    for (double lw = -6.0; lw <= 6.0; lw += 0.5) {
      const double w = std::pow(10.0, lw);
      const std::complex<double> expect = factor * macro.modulus(w);
      // Same formula evaluated on scaled numbers: agreement to a few ulps of the sum.
      CHECK(std::abs(chain.stiffness(w) - expect) <= 1e-12 * std::abs(expect));
    }
    CHECK(chain.stiffness(0.0) == std::complex<double>(0.0, 0.0));  // liquid: no static stiffness
  }
  // A solid keeps its equilibrium stiffness at w = 0.
  const GKChain solid(GKModel::solid(2e4, {{1e4, 1e2}}));
  CHECK(std::abs(solid.stiffness(0.0) - 1.0 / (1.0 / 2e4 + 1.0 / 1e4)) < 1e-9);
}

TEST_CASE("GKChain: incremental step is second order for a sinusoidal displacement",
          "[contact][gk_chain]") {
  // A 1 Hz sine, two periods, 32 to 1024 steps per period. The force is only assumed linear
  // over each step, so the local error is O(dt^3) and the global O(dt^2): log2 of successive
  // error ratios must be 2 (measured 1.99-2.06 here). Errors run from 4e-3 down to 1e-5 of the
  // amplitude, far above the round-off of the exact solutions (~1e-13), so the ratios are clean.
  // (a) From rest the velocity jumps at t = 0 and the force has a start-up layer on the fastest
  //     relaxation times (3.6e-6 s for the 9-element law), which no step here resolves: the error
  //     is measured over the second period, where that layer has died out.
  // (b) From the exact periodic state there is no layer: both periods count.
  for (const GKChain& chain : {gk9_chain(), burgers_chain()}) {
    const ExactSine ex{to_prony(chain.as_model()), 1e-6, 2.0 * kPi};
    for (bool periodic : {false, true}) {
      std::vector<double> err;
      for (int n = 64; n <= 2048; n *= 2)
        err.push_back(sine_error(chain, ex, periodic, periodic ? 0.0 : 1.0, 2.0, n));
      for (std::size_t k = 1; k < err.size(); ++k) {
        const double order = std::log2(err[k - 1] / err[k]);
        INFO((periodic ? "periodic start" : "from rest")
             << ", steps per period " << (32 << k) << ": error " << err[k] << ", order " << order);
        CHECK(order == Approx(2.0).margin(0.3));
      }
      // Measured 3.2e-3 at 32 steps per period, 3.1e-6 at 1024.
      CHECK(err.front() < 5e-3);
      CHECK(err.back() < 5e-6);
    }
  }
}

TEST_CASE("GKChain: step is exact for a constant force (creep) at any step size",
          "[contact][gk_chain]") {
  // Force control: from rest, a zero-length step takes u to F/k_m (the elastic response); each
  // further step solves for the u1 that keeps f = F, using f1 = f_trial + S (u1 - u0), S the step
  // stiffness (the step is affine in u1). The update is exact for a force linear over the step,
  // so the displacement equals J(t) F to round-off even with steps of decades.
  for (const GKChain& chain : {gk9_chain(), burgers_chain()}) {
    const GKModel law = chain.as_model();
    const double F = -0.25;  // N, compression
    std::vector<double> z(chain.internal_count(), 0.0), ztmp;
    double u = 0.0;
    {
      const double f = chain.step(0.0, F / chain.k_m(), 0.0, z.data());
      CHECK(f == Approx(F).epsilon(1e-15));
      u = F / chain.k_m();
    }
    double t = 0.0, worst = 0.0;
    for (double t1 : {1e-6, 1e-3, 1.0, 10.0, 1e3, 1e4}) {
      const double dt = t1 - t;
      ztmp = z;
      const double f_trial = chain.step(u, u, dt, ztmp.data());
      const double u1 = u + (F - f_trial) / chain.step_stiffness(dt);
      const double f = chain.step(u, u1, dt, z.data());
      CHECK(std::abs(f - F) <= 1e-12 * std::abs(F));
      worst = std::max(worst, std::abs(u1 - F * law.creep_compliance(t1)) /
                                  std::abs(F * law.creep_compliance(t1)));
      u = u1;
      t = t1;
    }
    INFO("max relative creep error " << worst);
    // Round-off only: u1 comes from differences of O(F) quantities over six steps (measured 1e-11).
    CHECK(worst < 1e-10);
  }
}

TEST_CASE("GKChain: the step's parts agree with each other and with the ODE form",
          "[contact][gk_chain]") {
  const GKChain chain = gk9_chain();
  const int m = chain.internal_count();
  std::vector<double> z0(m);
  for (int j = 0; j < m; ++j) z0[j] = 1e-8 * (1.0 + j);
  const double u0 = 2e-7, u1 = 3e-7;
  for (double dt : {0.0, 1e-7, 1e-3, 1.0, 1e5}) {
    auto za = z0, zb = z0;
    const auto coeffs = chain.step_coefficients(dt);
    const double fa = chain.step(u0, u1, dt, za.data());
    const double fb = chain.step(u0, u1, coeffs, zb.data());
    CHECK(fa == Approx(fb).epsilon(1e-13));
    for (int j = 0; j < m; ++j) CHECK(za[j] == Approx(zb[j]).epsilon(1e-13).margin(1e-22));
    // The returned force is the ODE-form force of the new state.
    CHECK(chain.force(u1, za.data()) == Approx(fa).epsilon(1e-9));
    // Affine in u1 with slope step_stiffness(dt).
    CHECK(coeffs.stiffness == Approx(chain.step_stiffness(dt)).epsilon(1e-14));
    auto zc = z0;
    const double fc = chain.step(u0, u1 + 1e-8, dt, zc.data());
    CHECK((fc - fa) / 1e-8 == Approx(coeffs.stiffness).epsilon(1e-6));
  }
  // dt = 0 is the purely elastic response.
  auto z = z0;
  CHECK(chain.step(u0, u1, 0.0, z.data()) == Approx(chain.force(u1, z0.data())).epsilon(1e-14));
}

TEST_CASE("GKChain: bad input gives an Error naming the field", "[contact][gk_chain]") {
  using Catch::Contains;
  REQUIRE_THROWS_AS(GKChain(GKModel::kelvin_voigt(1e4, 1e2)), Error);
  REQUIRE_THROWS_WITH(GKChain(GKModel::kelvin_voigt(1e4, 1e2)), Contains("free spring"));
  const GKModel macro = vedem::testing::gk9_macro();
  REQUIRE_THROWS_WITH(GKChain::from_macro(macro, -1e-8, 1e-4, 1.9), Contains("area_m2"));
  REQUIRE_THROWS_WITH(GKChain::from_macro(macro, 1e-8, 0.0, 1.9), Contains("length_m"));
  REQUIRE_THROWS_WITH(GKChain::from_macro(macro, 1e-8, 1e-4, std::nan("")), Contains("delta"));
  const GKChain chain = gk9_chain();
  std::vector<double> z(chain.internal_count(), 0.0);
  REQUIRE_THROWS_WITH(chain.step(0.0, 1e-6, -1e-3, z.data()), Contains("dt"));
  REQUIRE_THROWS_WITH(chain.step_coefficients(INFINITY), Contains("dt"));
  REQUIRE_THROWS_WITH(chain.scaled(0.0), Contains("factor"));
  REQUIRE_THROWS_WITH(chain.stiffness(-1.0), Contains("omega_rad_s"));
}
