// Tests of vedem::ContactLaw and vedem::PhaseLawTable: analytic Jacobian blocks of a whole
// contact vs central finite differences (sliding with friction, sticking, broken and open, Model
// I), the incremental friction return mapping and tension cut-off, agreement of the incremental
// form with the chains' own step, the linear elastic wall law, and input checks.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "laws_for_tests.hpp"
#include "vedem/contact/contact_law.hpp"
#include "vedem/contact/phase_law_table.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/jacobian_check.hpp"

using namespace vedem;
using vedem::testing::burgers_chain;
using vedem::testing::gk9_chain;

namespace {

// A state vector with every internal displacement of order 1e-7 m, alternating in sign.
std::vector<double> some_state(const ContactLaw& law) {
  std::vector<double> z(law.internal_count());
  for (std::size_t j = 0; j < z.size(); ++j)
    z[j] = 1e-8 * (1.0 + 0.37 * j) * (j % 3 == 1 ? -1.0 : 1.0);
  return z;
}

// Central differences of force() and rates() over every u and z entry vs jacobian()
// (core/jacobian_check.hpp: the error of an entry relative to the largest analytic entry of its
// row), and every nonzero entry inside jacobian_pattern(). Every variable is a displacement of
// order 1e-6 m (|u| <= 4e-6, |z| ~ 1e-8..1e-7), so one step h = 1e-5 x 1e-6 m = 1e-11 m serves
// all. Truncation of the smooth friction terms (the others are linear) is ~ (h / 1e-6 m)^2 = 1e-10
// of the row S_i; round-off is eps x (the magnitudes of the row's terms, which sum to at most
// S_i sum |x_j| ~ S_i 1e-5 m) / h ~ 2.2e-16 x 1e-5 / 1e-11 = 2e-10 of the row. Both are well
// inside the 1e-8 asked.
void check_law_jacobian(const ContactLaw& law, const Vec3& u, const std::vector<double>& z,
                        bool broken) {
  const int m = law.internal_count();
  ContactJacobian J, P;
  law.jacobian(u, z.data(), broken, J);
  law.jacobian_pattern(P);
  // Columns: 0..2 are u, 3.. are z. Rows: 0..2 are forces, 3.. are rates.
  auto analytic = [&](std::int64_t row, std::int64_t col) {
    if (row < 3) return col < 3 ? J.df_du[3 * row + col] : J.df_dz[row * m + col - 3];
    const std::int64_t r = row - 3;
    return col < 3 ? J.dz_du[r * 3 + col] : J.dz_dz[r * m + col - 3];
  };
  auto pattern = [&](int row, int col) {
    if (row < 3) return col < 3 ? P.df_du[3 * row + col] : P.df_dz[row * m + col - 3];
    const int r = row - 3;
    return col < 3 ? P.dz_du[r * 3 + col] : P.dz_dz[r * m + col - 3];
  };
  std::vector<double> x(u.begin(), u.end());
  x.insert(x.end(), z.begin(), z.end());
  const JacobianFunction f = [&](const std::vector<double>& xs, std::vector<double>& y) {
    const Vec3 us{xs[0], xs[1], xs[2]};
    const Vec3 force = law.force(us, xs.data() + 3, broken);
    std::copy(force.begin(), force.end(), y.begin());
    law.rates(us, xs.data() + 3, broken, y.data() + 3);
  };
  JacobianCheckOptions o;
  o.scale = 1e-6;
  o.relative_step = 1e-5;
  o.tolerance = 1e-8;
  const JacobianCheckResult r = check_jacobian(f, x, 3 + m, analytic, o);
  INFO(r.text());
  CHECK(r.passed());
  int outside = 0;
  for (int row = 0; row < 3 + m; ++row)
    for (int col = 0; col < 3 + m; ++col)
      if (analytic(row, col) != 0.0 && pattern(row, col) == 0.0) {
        ++outside;
        UNSCOPED_INFO("row " << row << " col " << col << " is nonzero but not in the pattern");
      }
  CHECK(outside == 0);
}

ContactOptions friction(double mu) {
  ContactOptions o;
  o.friction_mu = mu;
  return o;
}

}  // namespace

TEST_CASE("ContactLaw: state layout", "[contact][contact_law]") {
  const ContactLaw law = ContactLaw::model_II(gk9_chain(), 0.5, friction(0.4));
  CHECK(law.internal_count() == 10 + 10 + 10 + 2);
  CHECK(law.offset(0) == 0);
  CHECK(law.offset(1) == 10);
  CHECK(law.offset(2) == 20);
  CHECK(law.slip_offset() == 30);
  const ContactLaw mixed = ContactLaw::model_I(gk9_chain(), burgers_chain());
  CHECK(mixed.internal_count() == 10 + 2 + 2);
  CHECK(mixed.offset(2) == 12);
  CHECK(law.tangential().k_m() == Approx(0.5 * law.normal().k_m()).epsilon(1e-15));
}

TEST_CASE("ContactLaw: analytic Jacobian blocks match central differences",
          "[contact][contact_law]") {
  const GKChain gk = gk9_chain();  // k_m,n = 5.2e4 N/m
  SECTION("friction on, sliding under compression (f_t not along an axis)") {
    const ContactLaw law = ContactLaw::model_II(gk, 0.6, friction(0.5));
    const Vec3 u{-2e-6, 3e-6, -2e-6};
    const auto z = some_state(law);
    const Vec3 f = law.force(u, z.data());
    const double ft = std::hypot(f[1], f[2]), cap = 0.5 * std::max(0.0, -f[0]);
    INFO("f = " << f[0] << ", " << f[1] << ", " << f[2]);
    REQUIRE(f[0] < 0.0);
    REQUIRE(ft > 1.5 * cap);  // sliding, well away from the stick/slip switch
    std::vector<double> dz(law.internal_count());
    law.rates(u, z.data(), false, dz.data());
    REQUIRE(std::hypot(dz[law.slip_offset()], dz[law.slip_offset() + 1]) > 0.0);
    check_law_jacobian(law, u, z, false);
  }
  SECTION("friction on, sticking") {
    const ContactLaw law = ContactLaw::model_II(gk, 0.6, friction(0.5));
    const Vec3 u{-4e-6, 3e-7, 2e-7};
    const auto z = some_state(law);
    const Vec3 f = law.force(u, z.data());
    REQUIRE(std::hypot(f[1], f[2]) < 0.5 * 0.5 * -f[0]);
    check_law_jacobian(law, u, z, false);
  }
  SECTION("friction on, sliding in tension (cap zero)") {
    const ContactLaw law = ContactLaw::model_II(gk, 0.6, friction(0.5));
    const Vec3 u{3e-6, 1e-6, 2e-6};
    check_law_jacobian(law, u, some_state(law), false);
  }
  SECTION("broken bond, open and closed") {
    ContactOptions o = friction(0.3);
    o.tensile_strength_N = 0.01;
    const ContactLaw law = ContactLaw::model_II(gk, 1.0, o);
    const auto z = some_state(law);
    check_law_jacobian(law, Vec3{3e-6, 1e-6, -1e-6}, z, true);   // open: f_n = 0
    check_law_jacobian(law, Vec3{-3e-6, 1e-6, -1e-6}, z, true);  // closed
    CHECK(law.force(Vec3{3e-6, 0, 0}, z.data(), true)[0] == 0.0);
  }
  SECTION("Model I without friction") {
    const ContactLaw law = ContactLaw::model_I(gk, burgers_chain());
    check_law_jacobian(law, Vec3{1e-6, -2e-6, 5e-7}, some_state(law), false);
  }
}

TEST_CASE(
    "ContactLaw: regularised slip rate is the excess over the Coulomb cap over eta_slip along f_t",
    "[contact][contact_law]") {
  ContactOptions o = friction(0.5);
  o.slip_viscosity_N_s_m = 3.0;
  const ContactLaw law = ContactLaw::linear_elastic(1e5, 4e4, o);
  REQUIRE(law.internal_count() == 2);
  std::vector<double> z{1e-7, -2e-7}, dz(2);
  const Vec3 u{-1e-6, 2e-6, 1e-6};
  const Vec3 f = law.force(u, z.data());
  CHECK(f[0] == Approx(-0.1).epsilon(1e-14));
  CHECK(f[1] == Approx(4e4 * (2e-6 - 1e-7)).epsilon(1e-14));
  CHECK(f[2] == Approx(4e4 * (1e-6 + 2e-7)).epsilon(1e-14));
  law.rates(u, z.data(), false, dz.data());
  const double ft = std::hypot(f[1], f[2]), excess = ft - 0.5 * 0.1;
  CHECK(dz[0] == Approx(excess / 3.0 * f[1] / ft).epsilon(1e-14));
  CHECK(dz[1] == Approx(excess / 3.0 * f[2] / ft).epsilon(1e-14));
  // Default eta_slip = k_m,t x 1e-6 s.
  CHECK(ContactLaw::linear_elastic(1e5, 4e4, friction(0.5)).eta_slip() == Approx(4e4 * 1e-6));
}

TEST_CASE("ContactLaw: incremental form equals the chains' own step without options",
          "[contact][contact_law]") {
  const ContactLaw law = ContactLaw::model_I(gk9_chain(), burgers_chain());
  ContactState s = law.initial_state();
  const GKChain &cn = law.normal(), &ct = law.tangential();
  std::vector<double> zn(cn.internal_count()), zt1(ct.internal_count()), zt2(ct.internal_count());
  Vec3 u0{0, 0, 0};
  const double dt = 1e-3;
  for (int n = 1; n <= 200; ++n) {
    const double t = n * dt;
    const Vec3 u1{1e-6 * std::sin(30 * t), 2e-6 * std::sin(10 * t), -1e-6 * t};
    const Vec3 f = law.step(u0, u1, dt, s);
    CHECK(f[0] == Approx(cn.step(u0[0], u1[0], dt, zn.data())).epsilon(1e-12).margin(1e-14));
    CHECK(f[1] == Approx(ct.step(u0[1], u1[1], dt, zt1.data())).epsilon(1e-12).margin(1e-14));
    CHECK(f[2] == Approx(ct.step(u0[2], u1[2], dt, zt2.data())).epsilon(1e-12).margin(1e-14));
    u0 = u1;
  }
}

TEST_CASE("ContactLaw: incremental Coulomb return mapping caps |f_t| at mu |f_n| and slips",
          "[contact][contact_law]") {
  const double mu = 0.4;
  const ContactLaw law = ContactLaw::model_II(gk9_chain(), 0.5, friction(mu));
  ContactState s = law.initial_state();
  const double dir[2] = {std::cos(0.5), std::sin(0.5)};
  Vec3 u0{0, 0, 0};
  const double dt = 1e-4;
  double last_slip = 0.0;
  int sliding_steps = 0;
  for (int n = 1; n <= 2000; ++n) {
    const double ut = 1e-8 * n;  // shear ramp, 20 um in total, under a fixed closure
    const Vec3 u1{-2e-6, ut * dir[0], ut * dir[1]};
    const Vec3 f = law.step(u0, u1, dt, s);
    const double ft = std::hypot(f[1], f[2]), cap = mu * std::max(0.0, -f[0]);
    REQUIRE(f[0] < 0.0);
    CHECK(ft <= cap * (1.0 + 1e-12));
    const Vec3 fo = law.force(u1, s.z.data(), s.broken);  // the state reproduces the force
    for (int k = 0; k < 3; ++k) CHECK(fo[k] == Approx(f[k]).epsilon(1e-9).margin(1e-15));
    const double slip = std::hypot(s.z[law.slip_offset()], s.z[law.slip_offset() + 1]);
    CHECK(slip >= last_slip - 1e-20);  // monotone loading: slip only grows
    if (slip > last_slip) {
      ++sliding_steps;
      CHECK(ft == Approx(cap).epsilon(1e-12));
      CHECK(f[1] * dir[1] - f[2] * dir[0] == Approx(0.0).margin(1e-12 * ft));  // along the loading
    }
    last_slip = slip;
    u0 = u1;
  }
  CHECK(sliding_steps > 1000);
  CHECK(last_slip > 5e-6);
}

TEST_CASE(
    "ContactLaw: tension cut-off breaks the bond irreversibly and then carries compression only",
    "[contact][contact_law]") {
  ContactOptions o;
  o.tensile_strength_N = 0.005;
  const ContactLaw law = ContactLaw::model_II(gk9_chain(), 0.5, o);
  ContactState s = law.initial_state();
  const double dt = 1e-4;
  Vec3 u0{0, 0, 0};
  auto go = [&](double un) {
    const Vec3 u1{un, 0.0, 0.0};
    const Vec3 f = law.step(u0, u1, dt, s);
    const Vec3 fo = law.force(u1, s.z.data(), s.broken);
    CHECK(fo[0] == Approx(f[0]).epsilon(1e-9).margin(1e-15));
    u0 = u1;
    return f[0];
  };
  double f = go(1e-7);
  CHECK(f > 0.0);  // bonded: carries tension
  CHECK_FALSE(s.broken);
  CHECK(law.bond_margin(u0, s.z.data(), s.broken) > 0.0);
  for (int n = 2; n <= 100 && !s.broken; ++n) f = go(1e-7 * n);
  REQUIRE(s.broken);
  CHECK(f == 0.0);
  CHECK(go(2e-5) == 0.0);     // still open: no tension
  CHECK(go(-3e-5) < -0.005);  // closed again: compression is carried
  CHECK(go(2e-5) == 0.0);     // and never tension again
  CHECK(s.broken);
  CHECK(law.bond_margin(u0, s.z.data(), s.broken) == 1.0);

  // ODE form: the bond breaks when the chain force exceeds the strength.
  std::vector<double> z(law.internal_count(), 0.0);
  bool broken = false;
  CHECK_FALSE(law.break_if_exceeded(Vec3{5e-8, 0, 0}, z.data(), broken));
  CHECK(law.bond_margin(Vec3{1e-6, 0, 0}, z.data(), broken) < 0.0);
  CHECK(law.break_if_exceeded(Vec3{1e-6, 0, 0}, z.data(), broken));
  CHECK(broken);
  CHECK(law.force(Vec3{1e-6, 0, 0}, z.data(), broken)[0] == 0.0);
  CHECK(law.force(Vec3{-1e-6, 0, 0}, z.data(), broken)[0] == Approx(-law.normal().k_m() * 1e-6));
}

TEST_CASE("ContactLaw: linear elastic wall law", "[contact][contact_law]") {
  const ContactLaw wall = ContactLaw::linear_elastic(2e5, 8e4);
  CHECK(wall.internal_count() == 0);
  ContactState s = wall.initial_state();
  const Vec3 u{-1e-6, 2e-6, 3e-6};
  const Vec3 f = wall.step(Vec3{0, 0, 0}, u, 1e-3, s);
  CHECK(f[0] == Approx(-0.2));
  CHECK(f[1] == Approx(0.16));
  CHECK(f[2] == Approx(0.24));
  const Vec3 g = wall.force(u, nullptr);
  for (int k = 0; k < 3; ++k) CHECK(g[k] == Approx(f[k]));
  CHECK(std::abs(wall.normal_stiffness(10.0) - 2e5) < 1e-9);
}

TEST_CASE("ContactLaw and PhaseLawTable: bad input gives an Error naming the field",
          "[contact][contact_law]") {
  using Catch::Contains;
  const GKChain gk = gk9_chain();
  REQUIRE_THROWS_WITH(ContactLaw::model_II(gk, 0.0), Contains("alpha"));
  REQUIRE_THROWS_WITH(ContactLaw::model_II(gk, -1.0), Contains("alpha"));
  REQUIRE_THROWS_WITH(ContactLaw::model_II(gk, 1.0, friction(-0.1)), Contains("friction_mu"));
  ContactOptions o = friction(0.3);
  o.slip_viscosity_N_s_m = 0.0;
  REQUIRE_THROWS_WITH(ContactLaw::model_II(gk, 1.0, o), Contains("slip_viscosity_N_s_m"));
  ContactOptions o2;
  o2.slip_viscosity_N_s_m = 1.0;  // without friction
  REQUIRE_THROWS_WITH(ContactLaw::model_II(gk, 1.0, o2), Contains("friction_mu"));
  ContactOptions o3;
  o3.tensile_strength_N = -1.0;
  REQUIRE_THROWS_WITH(ContactLaw::model_I(gk, gk, o3), Contains("tensile_strength_N"));
  REQUIRE_THROWS_WITH(ContactLaw::linear_elastic(0.0, 1e4), Contains("k_n_N_m"));
  REQUIRE_THROWS_WITH(ContactLaw::linear_elastic(1e4, NAN), Contains("k_s_N_m"));
  // An empty chain cannot be made: no elements at all, or no free spring.
  REQUIRE_THROWS_AS(GKModel(std::nullopt, std::nullopt, {}), Error);
  REQUIRE_THROWS_WITH(ContactLaw::model_II(GKChain(GKModel::kelvin_voigt(1e4, 1.0)), 1.0),
                      Contains("free spring"));
  ContactState wrong;
  wrong.z.resize(3);
  REQUIRE_THROWS_WITH(ContactLaw::model_II(gk, 1.0).step(Vec3{}, Vec3{}, 1e-3, wrong),
                      Contains("internal_count"));
  REQUIRE_THROWS_WITH(ContactLaw::model_II(gk, 1.0).step(Vec3{}, Vec3{}, -1.0, wrong),
                      Contains("dt"));

  PhaseLawTable table({"mastic", "aggregate", "wall"});
  table.set(0, 0, ContactLaw::model_II(gk, 1.0));
  table.set(2, 0, ContactLaw::linear_elastic(1e5, 1e5));
  CHECK(table.contains(0, 2));
  CHECK(table.at(0, 2).internal_count() == 0);  // unordered pair
  CHECK(table.at(0, 0).internal_count() == 30);
  REQUIRE_THROWS_WITH(table.at(1, 0),
                      Contains("phase 1 (aggregate)") && Contains("phase 0 (mastic)"));
  REQUIRE_THROWS_WITH(table.at(1, 7), Contains("phase 7"));
  REQUIRE_THROWS_WITH(table.set(-1, 0, ContactLaw::model_II(gk, 1.0)), Contains("-1"));
}
