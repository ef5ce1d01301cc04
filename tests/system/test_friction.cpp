// Bonds with Coulomb friction in the assembled system: the state-dependent Jacobian against finite
// differences in every regime (stick, slip under compression, slip in tension), its fixed pattern,
// the layout with slips, and that a system without friction is the linear one it always was.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "small_specimen.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/jacobian_check.hpp"
#include "vedem/system/dem_system.hpp"

using namespace vedem;
using namespace vedem::testing;

namespace {

// The two-phase materials of the other system tests with friction on two of the three pairs:
// mastic-mastic (GK9, mu 0.4, default slip time) and mastic-aggregate (Maxwell, mu 0.8, slip time
// 1e-5 s); aggregate-aggregate (Burgers / Model I) stays frictionless, so the system mixes both.
BondMaterials frictional_materials(double mu_scale = 1.0) {
  BondMaterial mastic{test_gk9(), std::nullopt, 1.9, 0.6};
  mastic.friction_mu = 0.4 * mu_scale;
  BondMaterial agg{GKModel::burgers(1e9, 1e8, 5e8, 1e6), GKModel::solid(4e8, {{2e8, 2e3}}), 1.5,
                   1.0};
  BondMaterial mixed{GKModel::maxwell(5e8, 1e7), std::nullopt, 1.2, 0.3};
  mixed.friction_mu = 0.8 * mu_scale;
  mixed.slip_time_s = 1e-5;
  BondMaterials m(mastic);
  m.set(1, 1, agg);
  m.set(0, 1, mixed);
  return m;
}

enum class Regime { stick, slip, tension };

struct StateCounts {
  int stick = 0, slip = 0, tension = 0;
};

// A random state (entries ~1e-7) in which every frictional contact is put into a regime, in turn
// stick, slip, tension, by shifting its first normal internal state and its slips so that
//   stick:   f_n = -F, |f_t| = 0.5 mu F        (well inside the cone)
//   slip:    f_n = -F, |f_t| = 2 mu F + 0.2 F  (well outside)
//   tension: f_n = +F, |f_t| = 0.5 F           (no tangential capacity: slipping)
// with F = k_m,n x 1e-7 m x (0.5..1.5). Far from the cone's surface and from f_n = 0, so a
// difference step of 1e-11 (1e-4 of the state's size) never crosses a kink.
std::vector<double> regime_state(const DemSystem& sys, double plate_input, unsigned seed,
                                 bool only_stick, StateCounts* counts) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<double> y(sys.state_size());
  for (auto& v : y) v = 1e-7 * U(rng);
  int k = 0;
  for (std::size_t ci = 0; ci < sys.contacts().size(); ++ci) {
    const auto& c = sys.contacts()[ci];
    const auto& law = sys.laws()[c.law];
    if (!law.frictional) continue;
    const ContactLaw& cl = *law.frictional;
    const Regime r = only_stick ? Regime::stick : static_cast<Regime>(k++ % 3);
    const double mu = *cl.options().friction_mu;
    const double F = cl.normal().k_m() * 1e-7 * (1.0 + 0.5 * U(rng));
    const double fn = r == Regime::tension ? F : -F;
    const double ft =
        r == Regime::stick ? 0.5 * mu * F : (r == Regime::slip ? (2.0 * mu + 0.2) * F : 0.5 * F);
    const double phi = 3.14159 * U(rng);
    const Vec3 target{fn, ft * std::cos(phi), ft * std::sin(phi)};
    double* z = y.data() + 2 * sys.dof() + c.z_offset;
    const Vec3 f = sys.contact_force(static_cast<int>(ci), y.data(), plate_input);
    z[cl.offset(0)] += (f[0] - target[0]) / cl.normal().k_m();
    for (int d = 1; d <= 2; ++d)
      z[cl.slip_offset() + d - 1] += (f[d] - target[d]) / cl.tangential().k_m();
    if (counts)
      (r == Regime::stick ? counts->stick : (r == Regime::slip ? counts->slip : counts->tension))++;
  }
  return y;
}

}  // namespace

TEST_CASE(
    "frictional Jacobian at sliding and sticking states equals finite differences, same pattern") {
  const Specimen s = small_specimen(3, 2, 4, true);
  const auto mats = frictional_materials();
  for (const SystemOptions& o : all_plate_options()) {
    INFO("mode " << int(o.mode) << " drive " << int(o.drive) << " bonding " << int(o.plates));
    const DemSystem sys(s, mats, o);
    REQUIRE_FALSE(sys.is_linear());
    REQUIRE(sys.layout().frictional_contacts > 0);
    REQUIRE(sys.layout().frictional_contacts < sys.layout().active_contacts);  // mixed on purpose
    // A plate load of the size of the contacts' own torques and forces: a far larger one (the
    // linear test's 0.3) makes the plate row's round-off, eps x load / h, dominate a step of 1e-11.
    const double input = o.drive == PlateDrive::loaded ? 1e-6 : 2e-7;
    StateCounts counts;
    const auto y_mixed = regime_state(sys, input, 5, false, &counts);
    const auto y_stick = regime_state(sys, input, 6, true, nullptr);
    CHECK(counts.stick > 0);
    CHECK(counts.slip > 0);
    CHECK(counts.tension > 0);
    CscMatrix Jm, Js;
    sys.assemble_jacobian(y_mixed.data(), input, Jm);
    sys.assemble_jacobian(y_stick.data(), input, Js);
    CHECK(same_pattern(Jm, sys.jacobian()));
    CHECK(same_pattern(Js, sys.jacobian()));
    CHECK(Jm.values != Js.values);  // the slip rows do depend on the state
    const JacobianCheckResult rm = jacobian_fd_check(sys, y_mixed, input, Jm);
    const JacobianCheckResult rs = jacobian_fd_check(sys, y_stick, input, Js);
    INFO("mixed regimes: " << rm.text() << "\nall sticking: " << rs.text());
    CHECK(rm.passed());
    CHECK(rs.passed());
  }
}

TEST_CASE("the slip rates vanish inside the friction cone and follow the excess outside it") {
  const Specimen s = small_specimen(3, 3, 4, true);
  const DemSystem sys(s, frictional_materials(), SystemOptions{});
  const double input = 2e-7;
  StateCounts counts;
  const auto y = regime_state(sys, input, 9, false, &counts);
  std::vector<double> yd(sys.state_size());
  sys.rhs(y.data(), input, yd.data());
  int k = 0;
  for (std::size_t ci = 0; ci < sys.contacts().size(); ++ci) {
    const auto& c = sys.contacts()[ci];
    const auto& law = sys.laws()[c.law];
    if (!law.frictional) continue;
    const Regime r = static_cast<Regime>(k++ % 3);
    const ContactLaw& cl = *law.frictional;
    const Vec3 f = sys.contact_force(static_cast<int>(ci), y.data(), input);
    const double* ds = yd.data() + 2 * sys.dof() + c.z_offset + cl.slip_offset();
    const double ft = std::hypot(f[1], f[2]);
    const double excess = ft - *cl.options().friction_mu * std::max(0.0, -f[0]);
    if (r == Regime::stick) {
      CHECK(ds[0] == 0.0);
      CHECK(ds[1] == 0.0);
    } else {
      // ds/dt = excess / eta along f_t (the law's own formula, evaluated independently here).
      REQUIRE(excess > 0.0);
      for (int d = 0; d < 2; ++d)
        CHECK(ds[d] == Approx(excess / cl.eta_slip() * f[1 + d] / ft).epsilon(1e-12));
    }
  }
  // eta_slip = k_m,t x slip time: 1e-6 s by default, 1e-5 s for the mastic-aggregate pair.
  for (const auto& law : sys.laws())
    if (law.frictional) {
      const double t_slip = law.frictional->eta_slip() / law.tangential.k_m();
      CHECK((std::abs(t_slip / 1e-6 - 1.0) < 1e-12 || std::abs(t_slip / 1e-5 - 1.0) < 1e-12));
    }
}

TEST_CASE("friction off: the linear system, its layout and its constant Jacobian are unchanged") {
  const Specimen s = small_specimen(3, 3, 4, true);
  const DemSystem lin(s, two_phase_materials(), SystemOptions{});
  const DemSystem fri(s, frictional_materials(), SystemOptions{});
  REQUIRE(lin.is_linear());
  CHECK(lin.layout().frictional_contacts == 0);
  CHECK_NOTHROW(lin.require_linear("a linear solver"));
  // Layout: no slips without friction, two per frictional contact with it; z offsets contiguous.
  std::int64_t z = 0, zf = 0;
  for (std::size_t ci = 0; ci < lin.contacts().size(); ++ci) {
    const auto& a = lin.contacts()[ci];
    const auto& la = lin.laws()[a.law];
    CHECK(a.z_offset == z);
    CHECK_FALSE(la.frictional);
    z += la.normal.internal_count() + 2 * la.tangential.internal_count();
    const auto& b = fri.contacts()[ci];
    CHECK(b.z_offset == zf);
    zf += la.normal.internal_count() + 2 * la.tangential.internal_count() +
          fri.laws()[b.law].slip_count();
  }
  CHECK(lin.layout().internal == z);
  CHECK(lin.state_size() == 2 * lin.dof() + z);
  CHECK(fri.layout().internal == zf);
  CHECK(zf - z == 2 * fri.layout().frictional_contacts);
  // The Jacobian of a linear system at any state is its constant Jacobian, entry for entry.
  const auto y = regime_state(lin, 2e-7, 3, false, nullptr);
  CscMatrix J;
  lin.assemble_jacobian(y.data(), 2e-7, J);
  CHECK(same_pattern(J, lin.jacobian()));
  CHECK(J.values == lin.jacobian().values);
}

TEST_CASE("inside the cone a frictional system moves like the bonded one") {
  // With mu large enough that every contact sticks and the slips at zero, the frictional path
  // (ContactLaw) must give the bonded GK chains' rhs; they differ only by round-off, the two
  // evaluate the same sums in different orders (bound: 1e-12 of each block's scale).
  const Specimen s = small_specimen(3, 3, 4, true);
  const DemSystem lin(s, two_phase_materials(), SystemOptions{});
  const DemSystem fri(s, frictional_materials(1e6), SystemOptions{});
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<double> y(lin.state_size());
  for (auto& v : y) v = 1e-7 * U(rng);
  // The same state in the frictional layout, slips zero.
  std::vector<double> yf(fri.state_size(), 0.0);
  const std::int64_t nd = lin.dof();
  std::copy(y.begin(), y.begin() + 2 * nd, yf.begin());
  for (std::size_t ci = 0; ci < lin.contacts().size(); ++ci) {
    const auto& la = lin.laws()[lin.contacts()[ci].law];
    const int m = la.normal.internal_count() + 2 * la.tangential.internal_count();
    std::copy_n(y.begin() + 2 * nd + lin.contacts()[ci].z_offset, m,
                yf.begin() + 2 * nd + fri.contacts()[ci].z_offset);
  }
  std::vector<double> a(lin.state_size()), b(fri.state_size());
  lin.rhs(y.data(), 2e-7, a.data());
  fri.rhs(yf.data(), 2e-7, b.data());
  double vmax = 0.0, zmax = 0.0;
  for (std::int64_t k = nd; k < 2 * nd; ++k) vmax = std::max(vmax, std::abs(a[k]));
  for (std::int64_t k = 2 * nd; k < lin.state_size(); ++k) zmax = std::max(zmax, std::abs(a[k]));
  for (std::int64_t k = 0; k < 2 * nd; ++k) CHECK(std::abs(a[k] - b[k]) <= 1e-12 * vmax);
  for (std::size_t ci = 0; ci < lin.contacts().size(); ++ci) {
    const auto& lc = lin.contacts()[ci];
    const auto& la = lin.laws()[lc.law];
    const int m = la.normal.internal_count() + 2 * la.tangential.internal_count();
    for (int i = 0; i < m; ++i)
      CHECK(std::abs(a[2 * nd + lc.z_offset + i] - b[2 * nd + fri.contacts()[ci].z_offset + i]) <=
            1e-12 * zmax);
    // Slip rates: zero inside the cone (a random state puts about half the contacts in tension,
    // where even this mu gives no tangential capacity: those slip).
    const auto& lf = fri.laws()[fri.contacts()[ci].law];
    if (!lf.frictional) continue;
    const Vec3 f = fri.contact_force(static_cast<int>(ci), yf.data(), 2e-7);
    const bool inside =
        std::hypot(f[1], f[2]) < *lf.frictional->options().friction_mu * std::max(0.0, -f[0]);
    for (int i = 0; i < lf.slip_count(); ++i) {
      const double ds = b[2 * nd + fri.contacts()[ci].z_offset + m + i];
      if (inside)
        CHECK(ds == 0.0);
      else
        CHECK(f[0] >= 0.0);  // outside a cone this wide only in tension
    }
  }
}

TEST_CASE("frictional systems are refused by linear-only solvers, bad friction input is named") {
  const Specimen s = small_specimen(3, 3, 4, true);
  const DemSystem fri(s, frictional_materials(), SystemOptions{});
  try {
    fri.require_linear("the condensed linear solver");
    FAIL("require_linear accepted a frictional system");
  } catch (const Error& e) {
    const std::string m = e.what();
    CHECK(m.find("the condensed linear solver") != std::string::npos);
    CHECK(m.find("frictional contacts") != std::string::npos);
    CHECK(m.find("klu") != std::string::npos);
    CHECK(m.find("explicit") != std::string::npos);
  }
  BondMaterial b{test_gk9(), std::nullopt, 1.0, 1.0};
  b.friction_mu = -0.1;
  CHECK_THROWS_WITH(b.validate(), Catch::Contains("friction_mu"));
  b.friction_mu = std::nullopt;
  b.slip_time_s = 1e-6;
  CHECK_THROWS_WITH(b.validate(), Catch::Contains("friction_mu is not"));
  b.friction_mu = 0.5;
  b.slip_time_s = 0.0;
  CHECK_THROWS_WITH(b.validate(), Catch::Contains("slip_time_s"));
  b.slip_time_s = 1e-6;
  CHECK_NOTHROW(b.validate());
}
