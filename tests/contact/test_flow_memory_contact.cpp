// Tests of flow memory in the contact laws (gk_chain.hpp, contact_law.hpp): the state layout, the
// rates (one shared tangential rate, invariant to the choice of tangent axes), the analytic
// Jacobian with the memory states against central differences (with and without friction, broken
// and open, Model I), the limit u_c -> infinity (the linear chain), the laws on which the memory
// does not act, and the second order of the Strang-split incremental step against an RK4 solution
// of the ODE form (a first-order, unsplit transfer measured beside it to show that the test can
// fail).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "laws_for_tests.hpp"
#include "vedem/contact/contact_law.hpp"
#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/jacobian_check.hpp"

using namespace vedem;
using vedem::testing::burgers_chain;
using vedem::testing::gk9_chain;

namespace {

// u_c = 1e-7 m (gamma_c = 2.7e-4 on L = 3.75e-4 m): with elongations ~1e-6 m the memory rate
// r = |f| / (c_m u_c) ~ 10 / tau_m ~ 1e3 1/s, of the order of the mid Kelvin rates 1/tau_i, so
// the memory terms are a large part of the Jacobian rows they enter.
constexpr double kUc = 1e-7;

// A state with every internal displacement of order 1e-7 m, alternating in sign.
std::vector<double> memory_state(const ContactLaw& law, double scale = 1e-7) {
  std::vector<double> z(law.internal_count());
  for (std::size_t j = 0; j < z.size(); ++j)
    z[j] = scale * (0.3 + 0.11 * (j % 7)) * (j % 3 == 1 ? -1.0 : 1.0);
  if (law.has_friction()) z[law.slip_offset()] = z[law.slip_offset() + 1] = 0.0;
  return z;
}

ContactOptions friction(double mu) {
  ContactOptions o;
  o.friction_mu = mu;
  return o;
}

// The analytic entry of (force; rates) by (u; z), as test_contact_law.cpp lays them out.
struct Blocks {
  ContactJacobian J, P;
  int m = 0;
  double at(const ContactJacobian& B, std::int64_t row, std::int64_t col) const {
    if (row < 3) return col < 3 ? B.df_du[3 * row + col] : B.df_dz[row * m + col - 3];
    const std::int64_t r = row - 3;
    return col < 3 ? B.dz_du[r * 3 + col] : B.dz_dz[r * m + col - 3];
  }
};

// Central differences of force() and rates() over every u and z entry vs jacobian(), and every
// nonzero inside jacobian_pattern(). Variables are displacements of order 1e-7..1e-6 m; the step
// is h = 1e-5 x 1e-6 m = 1e-11 m. The memory terms are smooth where every force's elongation
// |f_d| / k_m is >= 5e-7 m (REQUIREd), so their truncation is ~ (h / 5e-7 m)^2 = 4e-10 of the
// row; round-off is eps x (sum of the row's term magnitudes, ~ S_i x 1e-5 m) / h ~ 2e-10 of the
// row (test_contact_law.cpp). The bound 1e-8 leaves a factor 25 over both.
// Returns the largest share of a memory term (r on the q_i diagonal, q_i dr/df_g df_g/du in the u
// columns) in its row: an error in the memory part of that size would fail the check.
double check_memory_jacobian(const ContactLaw& law, const Vec3& u, const std::vector<double>& z,
                             bool broken) {
  Blocks b;
  b.m = law.internal_count();
  law.jacobian(u, z.data(), broken, b.J);
  law.jacobian_pattern(b.P);
  const Vec3 f = law.force(u, z.data(), broken);
  for (int d = 0; d < 3; ++d) {
    const GKChain& ch = d == 0 ? law.normal() : law.tangential();
    if (d == 0 && broken && f[0] == 0.0) continue;  // open: no force to be smooth in
    INFO("direction " << d << " elongation " << std::abs(f[d]) / ch.k_m());
    REQUIRE(std::abs(f[d]) / ch.k_m() >= 5e-7);
  }
  std::vector<double> x(u.begin(), u.end());
  x.insert(x.end(), z.begin(), z.end());
  const JacobianFunction fn = [&](const std::vector<double>& xs, std::vector<double>& y) {
    const Vec3 us{xs[0], xs[1], xs[2]};
    const Vec3 force = law.force(us, xs.data() + 3, broken);
    std::copy(force.begin(), force.end(), y.begin());
    law.rates(us, xs.data() + 3, broken, y.data() + 3);
  };
  JacobianCheckOptions o;
  o.scale = 1e-6;
  o.relative_step = 1e-5;
  o.tolerance = 1e-8;
  const int n = 3 + b.m;
  const JacobianCheckResult r = check_jacobian(
      fn, x, n, [&](std::int64_t i, std::int64_t j) { return b.at(b.J, i, j); }, o);
  INFO(r.text());
  CHECK(r.passed());
  int outside = 0;
  for (int row = 0; row < n; ++row)
    for (int col = 0; col < n; ++col)
      if (b.at(b.J, row, col) != 0.0 && b.at(b.P, row, col) == 0.0) {
        ++outside;
        UNSCOPED_INFO("row " << row << " col " << col << " is nonzero but not in the pattern");
      }
  CHECK(outside == 0);
  // Share of the memory terms in their rows.
  double share = 0.0;
  for (int d = 0; d < 3; ++d) {
    const GKChain& ch = d == 0 ? law.normal() : law.tangential();
    if (!ch.has_memory()) continue;
    const double rate = d == 0 ? law.normal_memory_rate(f) : law.tangential_memory_rate(f);
    const double cu = ch.c_m() * ch.memory_displacement_m();
    for (int i = 0; i < ch.kelvin_count(); ++i) {
      const int row = 3 + law.offset(d) + i;
      double S = 0.0;
      for (int col = 0; col < n; ++col) S = std::max(S, std::abs(b.at(b.J, row, col)));
      const double q = z[law.offset(d) + i];
      share = std::max(share, rate / S);
      for (int g = (d == 0 ? 0 : 1); g <= (d == 0 ? 0 : 2); ++g)
        share = std::max(share, std::abs(q * f[g] / (cu * cu * rate) * ch.k_m()) / S);
    }
  }
  return share;
}

}  // namespace

TEST_CASE("flow memory: state layout, and the laws on which it does not act",
          "[contact][flow_memory]") {
  const GKChain gk = gk9_chain().with_memory(kUc);
  CHECK(gk.has_memory());
  CHECK(gk.memory_displacement_m() == kUc);
  CHECK(gk.internal_count() == 9 + 1 + 9);
  CHECK(gk.memory_offset() == 10);
  const GKChain bg = burgers_chain().with_memory(kUc);
  CHECK(bg.internal_count() == 3);
  // u_c = gamma_c L from the macroscopic law.
  const GKChain fm = GKChain::from_macro(vedem::testing::gk9_macro(), vedem::testing::kArea,
                                         vedem::testing::kLength, vedem::testing::kDelta, 0.02);
  CHECK(fm.memory_displacement_m() == Approx(0.02 * vedem::testing::kLength).epsilon(1e-15));
  CHECK(GKChain::from_macro(vedem::testing::gk9_macro(), vedem::testing::kArea,
                            vedem::testing::kLength, vedem::testing::kDelta, std::nullopt)
            .internal_count() == 10);
  // Model II: the tangential chain is alpha x the normal one with the same u_c.
  const ContactLaw law = ContactLaw::model_II(gk, 0.5, friction(0.3));
  CHECK(law.has_memory());
  CHECK(law.tangential().memory_displacement_m() == kUc);
  CHECK(law.offset(1) == 19);
  CHECK(law.offset(2) == 38);
  CHECK(law.slip_offset() == 57);
  CHECK(law.internal_count() == 59);
  // No free dashpot (a solid) or no Kelvin element (Maxwell): nothing to forget or nothing that
  // flows, so the chain stays the linear one, states and all.
  for (const GKModel& m : {GKModel::solid(2e4, {{1e4, 1e2}}), GKModel::maxwell(2e4, 1e2),
                           GKModel(2e4, std::nullopt, {})}) {
    const GKChain lin(m);
    const GKChain mem = lin.with_memory(kUc);
    CHECK_FALSE(mem.has_memory());
    CHECK(mem.memory_displacement_m() == 0.0);
    CHECK(mem.internal_count() == lin.internal_count());
    CHECK(mem.memory_rate(1.0) == 0.0);
  }
  using Catch::Contains;
  REQUIRE_THROWS_WITH(gk9_chain().with_memory(0.0), Contains("memory_displacement_m"));
  REQUIRE_THROWS_WITH(gk9_chain().with_memory(NAN), Contains("positive and finite"));
  REQUIRE_THROWS_WITH(GKChain::from_macro(vedem::testing::gk9_macro(), 1e-8, 1e-4, 1.9, -1.0),
                      Contains("memory_strain = -1") && Contains("positive and finite"));
  // The constant Jacobian of the linear chain does not exist for a chain with memory.
  std::vector<double> du(gk.internal_count()), dz(gk.internal_count() * gk.internal_count());
  REQUIRE_THROWS_WITH(gk.rate_jacobian(du.data(), dz.data()),
                      Contains("flow memory") && Contains("ContactLaw::jacobian"));
}

TEST_CASE("flow memory: the rates, one tangential rate from |f_t|, invariant to the tangent axes",
          "[contact][flow_memory]") {
  const ContactLaw law = ContactLaw::model_II(gk9_chain().with_memory(kUc), 0.6);
  const GKChain &cn = law.normal(), &ct = law.tangential();
  const int m = law.internal_count();
  const auto z = memory_state(law);
  const Vec3 u{-2e-6, 1.5e-6, -1e-6};
  const Vec3 f = law.force(u, z.data());
  std::vector<double> dz(m);
  law.rates(u, z.data(), false, dz.data());
  // The formulas of the header, evaluated here on their own.
  const double ft = std::hypot(f[1], f[2]);
  const double rn = std::abs(f[0]) / (cn.c_m() * kUc), rt = ft / (ct.c_m() * kUc);
  CHECK(law.normal_memory_rate(f) == Approx(rn).epsilon(1e-15));
  CHECK(law.tangential_memory_rate(f) == Approx(rt).epsilon(1e-15));
  for (int d = 0; d < 3; ++d) {
    const GKChain& ch = d == 0 ? cn : ct;
    const double r = d == 0 ? rn : rt;
    const int o = law.offset(d), n = ch.kelvin_count();
    double sum = 0.0;
    for (int j = 0; j < ch.internal_count(); ++j) sum += z[o + j];
    CHECK(f[d] == Approx(ch.k_m() * (u[d] - sum)).epsilon(1e-12));
    for (int i = 0; i < n; ++i) {
      const double q = z[o + i];
      CHECK(dz[o + i] == Approx((f[d] - ch.k()[i] * q) / ch.c()[i] - r * q).epsilon(1e-12));
      CHECK(dz[o + ch.memory_offset() + i] == Approx(r * q).epsilon(1e-14));
    }
    CHECK(dz[o + n] == Approx(f[d] / ch.c_m()).epsilon(1e-14));
  }
  // The normal chain on its own gives the normal rates.
  std::vector<double> dzn(cn.internal_count());
  cn.rates(u[0], z.data(), dzn.data());
  for (int j = 0; j < cn.internal_count(); ++j) CHECK(dzn[j] == dz[j]);

  // Rotating the tangent axes by phi rotates u_t, every pair of tangential states and their rates
  // alike (one rate from |f_t|; a rate per axis, |f_t1| and |f_t2|, would not do that).
  const double phi = 0.7, c = std::cos(phi), s = std::sin(phi);
  const Vec3 ur{u[0], c * u[1] + s * u[2], -s * u[1] + c * u[2]};
  auto zr = z;
  const int o1 = law.offset(1), o2 = law.offset(2);
  for (int j = 0; j < ct.internal_count(); ++j) {
    zr[o1 + j] = c * z[o1 + j] + s * z[o2 + j];
    zr[o2 + j] = -s * z[o1 + j] + c * z[o2 + j];
  }
  std::vector<double> dzr(m);
  law.rates(ur, zr.data(), false, dzr.data());
  double worst = 0.0, scale = 0.0;
  for (int j = 0; j < ct.internal_count(); ++j) {
    scale = std::max({scale, std::abs(dz[o1 + j]), std::abs(dz[o2 + j])});
    worst = std::max(worst, std::abs(dzr[o1 + j] - (c * dz[o1 + j] + s * dz[o2 + j])));
    worst = std::max(worst, std::abs(dzr[o2 + j] - (-s * dz[o1 + j] + c * dz[o2 + j])));
  }
  INFO("max rotated-rate mismatch " << worst << " of " << scale);
  CHECK(worst <= 1e-12 * scale);  // round-off of the rotation only
  CHECK(law.tangential_memory_rate(law.force(ur, zr.data())) == Approx(rt).epsilon(1e-13));
}

TEST_CASE("flow memory: analytic Jacobian blocks match central differences",
          "[contact][flow_memory]") {
  const GKChain gk = gk9_chain().with_memory(kUc);
  SECTION("Model II, no friction") {
    const ContactLaw law = ContactLaw::model_II(gk, 0.6);
    const double share =
        check_memory_jacobian(law, Vec3{-2e-6, 1.5e-6, -1e-6}, memory_state(law), false);
    INFO("largest memory-term share of a row " << share);
    CHECK(share > 1e-2);  // the memory terms are large enough for the check to see an error
  }
  SECTION("Model I (GK9 normal, Burgers tangential with its own u_c)") {
    const ContactLaw law = ContactLaw::model_I(gk, burgers_chain().with_memory(3 * kUc));
    CHECK(check_memory_jacobian(law, Vec3{2e-6, -1.5e-6, 2e-6}, memory_state(law), false) > 1e-2);
  }
  SECTION("tangential memory only (normal chain a solid)") {
    const ContactLaw law = ContactLaw::model_I(GKChain(GKModel::solid(5e4, {{2e4, 2.0}})), gk);
    CHECK_FALSE(law.normal().has_memory());
    CHECK(check_memory_jacobian(law, Vec3{2e-6, -1.5e-6, 2e-6}, memory_state(law), false) > 1e-2);
  }
  SECTION("with friction, sliding under compression") {
    const ContactLaw law = ContactLaw::model_II(gk, 0.6, friction(0.2));
    const Vec3 u{-3e-6, 3e-6, -2e-6};
    const auto z = memory_state(law);
    const Vec3 f = law.force(u, z.data());
    REQUIRE(std::hypot(f[1], f[2]) > 1.5 * 0.2 * -f[0]);  // sliding, away from the switch
    CHECK(check_memory_jacobian(law, u, z, false) > 1e-2);
  }
  SECTION("broken bond, open (f_n = 0: the normal rate at its floor) and closed") {
    ContactOptions o = friction(0.3);
    o.tensile_strength_N = 0.01;
    const ContactLaw law = ContactLaw::model_II(gk, 1.0, o);
    const auto z = memory_state(law);
    CHECK(check_memory_jacobian(law, Vec3{3e-6, 1.5e-6, -1e-6}, z, true) > 1e-2);
    CHECK(check_memory_jacobian(law, Vec3{-3e-6, 1.5e-6, -1e-6}, z, true) > 1e-2);
  }
}

TEST_CASE("flow memory: at zero force the rate is at its floor and the Jacobian is finite",
          "[contact][flow_memory]") {
  // |f| is smoothed as sqrt(f^2 + f_eps^2), f_eps = 1e-12 k_m u_c: at f = 0 the rate is
  // 1e-12 / tau_m and dr/df = 0, so the Jacobian there is the linear chain's plus -r on the q_i
  // diagonals (and +r at (p_i, q_i)).
  const ContactLaw law = ContactLaw::model_II(gk9_chain().with_memory(kUc), 0.6);
  const GKChain& cn = law.normal();
  auto z = memory_state(law);
  Vec3 u{0, 0, 0};
  for (int d = 0; d < 3; ++d) {  // u_d = the sum of the chain's states: f_d = 0 exactly
    const GKChain& ch = d == 0 ? cn : law.tangential();
    for (int j = 0; j < ch.internal_count(); ++j) u[d] += z[law.offset(d) + j];
  }
  const Vec3 f = law.force(u, z.data());
  REQUIRE(std::abs(f[0]) < 1e-20);
  const double floor = kMemoryForceEpsilon * cn.k_m() / cn.c_m();
  CHECK(law.normal_memory_rate(f) == Approx(floor).epsilon(1e-6));
  ContactJacobian J;
  law.jacobian(u, z.data(), false, J);
  const int m = law.internal_count();
  for (double v : J.dz_dz) CHECK(std::isfinite(v));
  for (int i = 0; i < cn.kelvin_count(); ++i) {
    CHECK(J.dz_du[static_cast<std::size_t>(i) * 3] == Approx(cn.k_m() / cn.c()[i]).epsilon(1e-14));
    CHECK(J.dz_du[static_cast<std::size_t>(cn.memory_offset() + i) * 3] == 0.0);
    CHECK(J.dz_dz[static_cast<std::size_t>(cn.memory_offset() + i) * m + i] ==
          Approx(floor).epsilon(1e-6));
  }
}

TEST_CASE("flow memory: as u_c grows the law tends to the linear chain (gamma_c -> infinity)",
          "[contact][flow_memory]") {
  // The memory terms are r q_i with r = |f| / (c_m u_c): every rate differs from the linear
  // chain's by exactly a term proportional to 1 / u_c, so (rate - linear rate) x u_c must be the
  // same for every u_c, and the difference itself falls to round-off.
  const GKChain lin = gk9_chain();
  const ContactLaw linear = ContactLaw::model_II(lin, 0.6);
  const Vec3 u{-2e-6, 1.5e-6, -1e-6};
  const auto zl = memory_state(linear);
  std::vector<double> dl(linear.internal_count());
  linear.rates(u, zl.data(), false, dl.data());
  std::vector<double> scaled_diff;
  for (double uc : {1e-3, 1.0, 1e3}) {
    const ContactLaw mem = ContactLaw::model_II(lin.with_memory(uc), 0.6);
    // The linear state with the permanent offsets at zero.
    std::vector<double> z(mem.internal_count(), 0.0);
    for (int d = 0; d < 3; ++d)
      for (int j = 0; j < lin.internal_count(); ++j)
        z[mem.offset(d) + j] = zl[linear.offset(d) + j];
    const Vec3 fm = mem.force(u, z.data()), fl = linear.force(u, zl.data());
    for (int d = 0; d < 3; ++d) CHECK(fm[d] == fl[d]);
    std::vector<double> dm(mem.internal_count());
    mem.rates(u, z.data(), false, dm.data());
    double worst = 0.0, scale = 0.0;
    for (int d = 0; d < 3; ++d)
      for (int j = 0; j < lin.internal_count(); ++j) {
        const double a = dm[mem.offset(d) + j], b = dl[linear.offset(d) + j];
        scale = std::max(scale, std::abs(b));
        worst = std::max(worst, std::abs(a - b));
      }
    scaled_diff.push_back(worst * uc);
    INFO("u_c " << uc << ": max |rate - linear rate| " << worst << " of " << scale);
    CHECK(worst <= 1e-2 * scale / uc);  // measured ~3e-6 scale / u_c [m]
  }
  CHECK(scaled_diff[1] == Approx(scaled_diff[0]).epsilon(1e-6));
  CHECK(scaled_diff[2] == Approx(scaled_diff[0]).epsilon(1e-3));  // round-off of a tiny term

  // The incremental form: with u_c = 1e9 m the memory transfer over a step is ~1e-19 of q, and
  // the step gives the linear chain's force to round-off. The force is a difference
  // k_m (u - sum z) ~ 1/300 of k_m |u| here, so a last-bit change of the states is ~1e-13 of it
  // per step, over 200 steps (measured 4e-12).
  const ContactLaw far = ContactLaw::model_II(lin.with_memory(1e9), 0.6);
  ContactState sm = far.initial_state(), sl = linear.initial_state();
  Vec3 u0{0, 0, 0};
  double worst = 0.0, fmax = 0.0;
  for (int n = 1; n <= 200; ++n) {
    const double t = n * 1e-3;
    const Vec3 u1{1e-6 * std::sin(30 * t), 2e-6 * std::sin(10 * t), -1e-6 * t};
    const Vec3 a = far.step(u0, u1, 1e-3, sm), b = linear.step(u0, u1, 1e-3, sl);
    for (int d = 0; d < 3; ++d) {
      worst = std::max(worst, std::abs(a[d] - b[d]));
      fmax = std::max(fmax, std::abs(b[d]));
    }
    u0 = u1;
  }
  INFO("u_c = 1e9 m: max |f - f_linear| " << worst << " of " << fmax);
  CHECK(worst <= 1e-10 * fmax);
}

namespace {

// A drive from rest that keeps the memory busy without a kink in the rates: compression at a
// constant rate (f_n tends to -c_m V, never crossing zero after t = 0), shear at a constant rate
// along t1 with a 1 Hz wobble slower than V (so f_t1 > 0 after t = 0), and a 1.5 Hz oscillation
// along t2 (|f_t| never vanishes, so the shared rate is smooth).
Vec3 drive(double t) {
  const double V = 2e-6;  // m/s
  return {-V * t, V * t + 0.2e-6 * std::sin(2 * kPi * t), 0.5e-6 * std::sin(3 * kPi * t)};
}

// The contact force at t = k T / n for k = 1..n by the incremental step; `lagged` replaces the
// Strang splitting by the transfer of the whole step after the linear chains at the rates of the
// start force (a rate that lags the force by a step: first order). (The transfer of the whole
// step BEFORE the linear chains at the start force's rates would not do: the rate at the start
// of a step is the one at the end of the previous, so that sequence is Strang's with its halves
// regrouped, and gives the same forces.)
std::vector<Vec3> step_history(const ContactLaw& law, double T, int n, bool lagged,
                               std::vector<double>* z_end) {
  ContactState s = law.initial_state();
  const double dt = T / n;
  const auto coeffs = law.step_coefficients(dt);
  std::vector<Vec3> out;
  Vec3 u0 = drive(0.0);
  for (int k = 1; k <= n; ++k) {
    const Vec3 u1 = drive(k * dt);
    if (lagged) {
      const Vec3 f0 = law.force(u0, s.z.data());
      Vec3 f1;
      for (int d = 0; d < 3; ++d) {
        const GKChain& ch = d == 0 ? law.normal() : law.tangential();
        const auto& c = d == 0 ? coeffs.normal : coeffs.tangential;
        double* zd = s.z.data() + law.offset(d);
        f1[d] = ch.trial_force(f0[d], u1[d], c, zd);
        ch.advance(f0[d], f1[d], c, zd);
      }
      law.normal().transfer_memory(law.normal_memory_rate(f0), dt, s.z.data());
      for (int d = 1; d <= 2; ++d)
        law.tangential().transfer_memory(law.tangential_memory_rate(f0), dt,
                                         s.z.data() + law.offset(d));
      out.push_back(f1);
    } else {
      out.push_back(law.step(u0, u1, coeffs, s));
    }
    u0 = u1;
  }
  if (z_end) *z_end = s.z;
  return out;
}

// RK4 on the ODE form (rates()) with n steps, the force sampled every n / samples steps.
std::vector<Vec3> rk4_history(const ContactLaw& law, double T, int n, int samples) {
  const int m = law.internal_count();
  std::vector<double> z(m, 0.0), k1(m), k2(m), k3(m), k4(m), w(m);
  const double h = T / n;
  std::vector<Vec3> out;
  for (int k = 0; k < n; ++k) {
    const double t = k * h;
    law.rates(drive(t), z.data(), false, k1.data());
    for (int j = 0; j < m; ++j) w[j] = z[j] + 0.5 * h * k1[j];
    law.rates(drive(t + 0.5 * h), w.data(), false, k2.data());
    for (int j = 0; j < m; ++j) w[j] = z[j] + 0.5 * h * k2[j];
    law.rates(drive(t + 0.5 * h), w.data(), false, k3.data());
    for (int j = 0; j < m; ++j) w[j] = z[j] + h * k3[j];
    law.rates(drive(t + h), w.data(), false, k4.data());
    for (int j = 0; j < m; ++j) z[j] += h / 6.0 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    if ((k + 1) % (n / samples) == 0) out.push_back(law.force(drive(t + h), z.data()));
  }
  return out;
}

double history_error(const std::vector<Vec3>& a, const std::vector<Vec3>& ref, int stride) {
  double err = 0.0, fmax = 0.0;
  for (std::size_t k = 0; k < ref.size(); ++k)
    for (int d = 0; d < 3; ++d) {
      fmax = std::max(fmax, std::abs(ref[k][d]));
      err = std::max(err, std::abs(a[(k + 1) * stride - 1][d] - ref[k][d]));
    }
  return err / fmax;
}

}  // namespace

TEST_CASE("flow memory: the incremental step is second order (Strang), the unsplit one first",
          "[contact][flow_memory]") {
  // Burgers chains (tau_m = 0.034 s, tau_1 = 1 s) with u_c = 4e-7 m: the memory rate, |flow
  // rate| / u_c, reaches ~V / u_c = 5 1/s, so over T = 2 s most of what the Kelvin elements store
  // becomes permanent (checked), and the steady force is about half the linear chain's.
  // Reference: RK4 on the ODE form with 2^17 steps (h = 1.5e-5 s; the fastest rate of the law,
  // ~(k_m + k_1)/c_1 + 1/tau_m + r ~ 75 1/s, gives an RK4 error ~ (75 h)^4 ~ 1e-12, and 2^14
  // steps give the same forces to 1e-10: far below the step errors measured, 1.7e-3..6.8e-6).
  // Steps of T/256 .. T/4096 (dt <= tau_m / 4: coarser steps do not resolve the start-up layer
  // of the elastic response, tau_m, and converge faster than second order there): log2 of
  // successive error ratios must be 2 for the Strang step (measured 1.96-2.00), and the lagged
  // transfer is first order (measured 1.75, 1.05, 1.03, 0.99 over the same steps).
  const ContactLaw law = ContactLaw::model_II(burgers_chain().with_memory(4e-7), 0.5);
  const double T = 2.0;
  const int samples = 32;
  const auto ref = rk4_history(law, T, 1 << 17, samples);
  std::vector<double> strang, lagged;
  for (int n = 256; n <= 4096; n *= 2) {
    strang.push_back(history_error(step_history(law, T, n, false, nullptr), ref, n / samples));
    lagged.push_back(history_error(step_history(law, T, n, true, nullptr), ref, n / samples));
  }
  for (std::size_t k = 1; k < strang.size(); ++k) {
    const double p = std::log2(strang[k - 1] / strang[k]), q = std::log2(lagged[k - 1] / lagged[k]);
    INFO("steps " << (256 << k) << ": Strang error " << strang[k] << " order " << p
                  << "; lagged error " << lagged[k] << " order " << q);
    CHECK(p == Approx(2.0).margin(0.1));
    if (k + 1 == strang.size()) CHECK(q == Approx(1.0).margin(0.2));
  }
  CHECK(strang.back() < 2e-5);
  CHECK(lagged.back() > 5 * strang.back());
  // The memory did work: at the end the permanent offsets hold most of the Kelvin displacement.
  std::vector<double> z;
  step_history(law, T, 512, false, &z);
  const GKChain& cn = law.normal();
  const double q = z[0], p = z[cn.memory_offset()];
  INFO("normal chain at T: q " << q << ", p " << p);
  CHECK(std::abs(p) > 0.5 * std::abs(q + p));

  // The contact's normal direction is the chain's own step with memory.
  const GKChain chain = cn;
  std::vector<double> zc(chain.internal_count(), 0.0);
  ContactState s = law.initial_state();
  Vec3 u0 = drive(0.0);
  for (int k = 1; k <= 64; ++k) {
    const Vec3 u1 = drive(k * T / 64);
    const Vec3 f = law.step(u0, u1, T / 64, s);
    CHECK(f[0] == Approx(chain.step(u0[0], u1[0], T / 64, zc.data())).epsilon(1e-12));
    u0 = u1;
  }
  for (int j = 0; j < chain.internal_count(); ++j)
    CHECK(zc[j] == Approx(s.z[j]).epsilon(1e-10).margin(1e-22));
  // Both of the chain's step forms agree.
  std::vector<double> za(chain.internal_count(), 1e-7), zb = za;
  const auto coeffs = chain.step_coefficients(0.05);
  CHECK(chain.step(1e-7, 4e-7, 0.05, za.data()) ==
        Approx(chain.step(1e-7, 4e-7, coeffs, zb.data())).epsilon(1e-13));
  for (int j = 0; j < chain.internal_count(); ++j) CHECK(za[j] == Approx(zb[j]).epsilon(1e-13));
}
