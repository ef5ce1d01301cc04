// Bonds with flow memory (BondMaterial::memory_strain) in the assembled system: the chains get
// u_c = gamma_c L, the layout gains the permanent offsets, the state-dependent Jacobian equals
// finite differences of the rhs (with friction too) with one fixed pattern, memory on laws that do
// not flow (or store nothing) leaves the linear system bit for bit, and the input checks and the
// linear-solver refusal name memory_strain.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "small_specimen.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/jacobian_check.hpp"
#include "vedem/system/dem_system.hpp"

using namespace vedem;
using namespace vedem::testing;
using Catch::Matchers::Contains;

namespace {

// gamma_c = 1e-3: u_c = 1e-3 L ~ 1e-7 m on the 1e-4 m bonds, the size of the elongations of the
// test states below, so the memory rates are ~ 1 / tau_m and their terms a large part of the rows.
constexpr double kGammaC = 1e-3;

// The two-phase materials of the other system tests with memory on the mastic (GK9) and the
// aggregate (Burgers normal, a solid tangential law: Model I, memory in the normal chain only)
// pairs; the mixed pair (Maxwell) has memory_strain set too, but a Maxwell law stores nothing.
// with_friction: friction on the mastic pair as well (mu 0.4).
BondMaterials memory_materials(bool with_friction) {
  BondMaterial mastic{test_gk9(), std::nullopt, 1.9, 0.6};
  mastic.memory_strain = kGammaC;
  if (with_friction) mastic.friction_mu = 0.4;
  BondMaterial agg{GKModel::burgers(1e9, 1e8, 5e8, 1e6), GKModel::solid(4e8, {{2e8, 2e3}}), 1.5,
                   1.0};
  agg.memory_strain = 3 * kGammaC;
  BondMaterial mixed{GKModel::maxwell(5e8, 1e7), std::nullopt, 1.2, 0.3};
  mixed.memory_strain = kGammaC;
  BondMaterials m(mastic);
  m.set(1, 1, agg);
  m.set(0, 1, mixed);
  return m;
}

// A random state (entries ~1e-7) in which every contact's force has an elongation |f_d| / k_m of
// 0.5..1.5e-7 m in each direction (set through the first internal state of each chain; a chain
// without states keeps its force), far from f = 0 where the smoothed |f| of the memory rate bends
// on the scale f_eps, so a difference step of 1e-11 m (1e-4 of the elongations) stays smooth.
std::vector<double> memory_state(const DemSystem& sys, double plate_input, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<double> y(sys.state_size());
  for (auto& v : y) v = 1e-7 * U(rng);
  for (std::size_t ci = 0; ci < sys.contacts().size(); ++ci) {
    const auto& c = sys.contacts()[ci];
    const auto& law = sys.laws()[c.law];
    double* z = y.data() + 2 * sys.dof() + c.z_offset;
    const int nn = law.normal.internal_count(), nt = law.tangential.internal_count();
    const int off[3] = {0, nn, nn + nt};
    const Vec3 f = sys.contact_force(static_cast<int>(ci), y.data(), plate_input);
    for (int d = 0; d < 3; ++d) {
      const GKChain& ch = d == 0 ? law.normal : law.tangential;
      if (ch.internal_count() == 0) continue;
      const double e = 1e-7 * (1.0 + 0.5 * U(rng)) * (U(rng) < 0 ? -1.0 : 1.0);
      z[off[d]] += (f[d] - ch.k_m() * e) / ch.k_m();
    }
  }
  return y;
}

}  // namespace

TEST_CASE("memory bonds: chains with u_c = gamma_c L, the layout with the permanent offsets") {
  const Specimen s = small_specimen(3, 3, 4, true);
  const DemSystem lin(s, two_phase_materials(), SystemOptions{});
  const DemSystem mem(s, memory_materials(false), SystemOptions{});
  REQUIRE(lin.is_linear());
  REQUIRE_FALSE(mem.is_linear());
  REQUIRE(lin.contacts().size() == mem.contacts().size());
  int with_memory = 0;
  std::int64_t z = 0;
  for (std::size_t ci = 0; ci < mem.contacts().size(); ++ci) {
    const auto& c = mem.contacts()[ci];
    const auto& la = lin.laws()[lin.contacts()[ci].law];
    const auto& lm = mem.laws()[c.law];
    CHECK(c.z_offset == z);
    for (int t = 0; t < 2; ++t) {
      const GKChain& a = t == 0 ? la.normal : la.tangential;
      const GKChain& b = t == 0 ? lm.normal : lm.tangential;
      // The same chain parameters, plus N permanent offsets where the memory acts.
      CHECK(b.k_m() == a.k_m());
      CHECK(b.internal_count() == a.internal_count() + (b.has_memory() ? a.kelvin_count() : 0));
      CHECK(b.has_memory() == (a.has_dashpot() && a.kelvin_count() > 0));
    }
    const bool acts = lm.normal.has_memory() || lm.tangential.has_memory();
    CHECK((lm.contact_law() != nullptr) == acts);
    CHECK_FALSE(lm.frictional);
    if (acts) ++with_memory;
    z += lm.normal.internal_count() + 2 * lm.tangential.internal_count();
  }
  CHECK(mem.layout().memory_contacts == with_memory);
  CHECK(with_memory > 0);
  CHECK(with_memory < mem.layout().active_contacts);  // the Maxwell pair stays linear
  CHECK(mem.layout().internal == z);
  // u_c = gamma_c x the bond's own length.
  int checked = 0;
  for (const auto& c : mem.contacts()) {
    const auto& lm = mem.laws()[c.law];
    if (!lm.normal.has_memory()) continue;
    double L = 0.0;
    for (const Bond& bd : s.bonds)
      if (bd.i == c.i && bd.j == c.j) L = bd.length_m;
    REQUIRE(L > 0.0);
    const int pa = s.particles[c.i].phase, pb = s.particles[c.j].phase;
    const double gamma = (pa == 1 && pb == 1) ? 3 * kGammaC : kGammaC;
    CHECK(lm.normal.memory_displacement_m() == Approx(gamma * L).epsilon(1e-15));
    CHECK(lm.tangential.memory_displacement_m() ==
          (lm.tangential.has_memory() ? Approx(gamma * L).epsilon(1e-15) : Approx(0.0)));
    ++checked;
  }
  CHECK(checked > 0);
}

TEST_CASE("memory bonds: the Jacobian at the state equals finite differences, one pattern") {
  const Specimen s = small_specimen(3, 2, 4, true);
  for (bool friction : {false, true}) {
    const auto mats = memory_materials(friction);
    for (const SystemOptions& o : all_plate_options()) {
      INFO("friction " << friction << " mode " << int(o.mode) << " drive " << int(o.drive)
                       << " bonding " << int(o.plates));
      const DemSystem sys(s, mats, o);
      REQUIRE_FALSE(sys.is_linear());
      REQUIRE(sys.layout().memory_contacts > 0);
      CHECK((sys.layout().frictional_contacts > 0) == friction);
      // A plate load of the size of the contacts' own forces (test_friction.cpp).
      const double input = o.drive == PlateDrive::loaded ? 1e-6 : 2e-7;
      const auto y1 = memory_state(sys, input, 5), y2 = memory_state(sys, input, 6);
      CscMatrix J1, J2;
      sys.assemble_jacobian(y1.data(), input, J1);
      sys.assemble_jacobian(y2.data(), input, J2);
      CHECK(same_pattern(J1, sys.jacobian()));
      CHECK(same_pattern(J2, sys.jacobian()));
      CHECK(J1.values != J2.values);  // the memory rows depend on the state
      const JacobianCheckResult r1 = jacobian_fd_check(sys, y1, input, J1);
      const JacobianCheckResult r2 = jacobian_fd_check(sys, y2, input, J2);
      INFO("state 1: " << r1.text() << "\nstate 2: " << r2.text());
      CHECK(r1.passed());
      CHECK(r2.passed());
    }
  }
}

TEST_CASE("memory on laws that do not flow or store nothing: the linear system, bit for bit") {
  // A solid (no free dashpot) and a Maxwell law (no Kelvin element) have no flow memory to lose:
  // with memory_strain set the system is the linear one, the same states, Jacobian and rates.
  const Specimen s = small_specimen(3, 3, 4, true);
  BondMaterial solid{GKModel::solid(4e8, {{2e8, 2e3}, {1e8, 1e4}}), std::nullopt, 1.5, 0.5};
  BondMaterial maxwell{GKModel::maxwell(5e8, 1e7), std::nullopt, 1.2, 0.3};
  BondMaterials plain(solid), with(solid);
  plain.set(0, 1, maxwell);
  solid.memory_strain = 1e-3;
  maxwell.memory_strain = 1e-3;
  with = BondMaterials(solid);
  with.set(0, 1, maxwell);
  for (const SystemOptions& o : all_plate_options()) {
    const DemSystem a(s, plain, o), b(s, with, o);
    REQUIRE(b.is_linear());
    CHECK(b.layout().memory_contacts == 0);
    REQUIRE(a.state_size() == b.state_size());
    CHECK(a.jacobian().values == b.jacobian().values);
    CHECK(same_pattern(a.jacobian(), b.jacobian()));
    const auto y = memory_state(a, 2e-7, 8);
    std::vector<double> ya(a.state_size()), yb(b.state_size());
    a.rhs(y.data(), 2e-7, ya.data());
    b.rhs(y.data(), 2e-7, yb.data());
    CHECK(ya == yb);
    CHECK_NOTHROW(b.require_linear("a linear solver"));
  }
}

TEST_CASE("memory bonds: linear-only solvers are refused, bad memory_strain is named") {
  const DemSystem sys(small_specimen(2, 2, 3, true), memory_materials(false), SystemOptions{});
  try {
    sys.require_linear("the frequency-domain solver");
    FAIL("require_linear accepted a system with memory");
  } catch (const Error& e) {
    const std::string m = e.what();
    INFO(m);
    CHECK(m.find("the frequency-domain solver needs a linear system") != std::string::npos);
    CHECK(m.find("memory_strain") != std::string::npos);
    CHECK(m.find("nonlinear") != std::string::npos);
    CHECK(m.find("kind = \"cvode\" with linear_solver = \"klu\"") != std::string::npos);
  }
  for (double bad : {0.0, -1e-3, std::nan(""), HUGE_VAL}) {
    BondMaterial m{test_gk9(), std::nullopt, 1.9, 0.6};
    m.memory_strain = bad;
    CHECK_THROWS_WITH(m.validate(),
                      Contains("memory_strain = ") && Contains("must be positive and finite"));
    CHECK_THROWS_WITH(BondMaterials(m), Contains("memory_strain"));
  }
}
