// The assembled system: analytic Jacobian vs finite differences, rigid-body motions, momentum.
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

std::vector<double> random_state(const DemSystem& sys, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<double> y(sys.state_size());
  for (auto& v : y) v = 1e-7 * U(rng);
  return y;
}

// The constant Jacobian against central differences of the rhs at a random state
// (core/jacobian_check.hpp: the error of an entry relative to the largest |J| in its row, S_i). The
// system is linear, so the difference quotient has no truncation error and a large step only
// shrinks round-off: h = 10 x the state's size 1e-7 = 1e-6. Round-off is eps x (the magnitudes of
// the row's terms) / h. In most rows those sum to about S_i sum |y_j| over the row's nonzeros
// (~100 x 1e-7 = 1e-5): eps x 1e-5 / 1e-6 ~ 2e-15 of the row. The row of a loaded torsion plate
// also holds the load, 0.3 N m over the plate's inertia (~3e-16 kg m^2), ~1e15 rad/s^2, which is
// 0.04 (rigid plate bonds) to 0.3 (elastic) times S_i in rad: eps x 0.3 / 1e-6 ~ 7e-11 of the row.
// The bound 1e-9 leaves a factor 15 over that worst row.
JacobianCheckResult jacobian_fd_check(const DemSystem& sys, double plate_input) {
  const auto& J = sys.jacobian();
  const JacobianFunction rhs = [&](const std::vector<double>& x, std::vector<double>& ydot) {
    sys.rhs(x.data(), plate_input, ydot.data());
  };
  JacobianCheckOptions o;
  o.scale = 1e-7;
  o.relative_step = 10.0;
  o.tolerance = 1e-9;
  return check_jacobian_csc(rhs, random_state(sys, 3), sys.state_size(), J.col_ptr, J.row_ind,
                            J.values, o);
}

}  // namespace

TEST_CASE("analytic Jacobian equals finite differences for every plate option") {
  const Specimen s = small_specimen(3, 3, 4, true);
  const auto mats = two_phase_materials();
  for (const SystemOptions& o : all_plate_options()) {
    const PlateMode mode = o.mode;
    const PlateDrive drive = o.drive;
    const PlateBonding bonding = o.plates;
    const DemSystem sys(s, mats, o);
    // Every diagonal entry is in the pattern.
    const auto& J = sys.jacobian();
    for (std::int64_t c = 0; c < J.cols; ++c) {
      bool diag = false;
      for (auto k = J.col_ptr[c]; k < J.col_ptr[c + 1]; ++k) diag |= J.row_ind[k] == c;
      REQUIRE(diag);
    }
    const JacobianCheckResult r = jacobian_fd_check(sys, drive == PlateDrive::loaded ? 0.3 : 2e-7);
    INFO("mode " << int(mode) << " drive " << int(drive) << " bonding " << int(bonding));
    INFO(r.text());
    CHECK(r.passed());
  }
}

TEST_CASE("rigid translation and small rigid rotation create no contact force") {
  const Specimen s = small_specimen(3, 3, 3, false);
  const DemSystem sys(s, two_phase_materials(), SystemOptions{});
  REQUIRE(sys.free_particles() == static_cast<int>(s.particles.size()));
  const Vec3 t{1e-7, -2e-7, 3e-7}, th{2e-6, -1e-6, 3e-6};
  std::vector<double> y(sys.state_size(), 0.0), yd(sys.state_size());
  for (std::size_t p = 0; p < s.particles.size(); ++p) {
    const auto& x = s.particles[p].x_m;
    double* q = y.data() + 6 * p;
    q[0] = t[0] + th[1] * x[2] - th[2] * x[1];
    q[1] = t[1] + th[2] * x[0] - th[0] * x[2];
    q[2] = t[2] + th[0] * x[1] - th[1] * x[0];
    q[3] = th[0];
    q[4] = th[1];
    q[5] = th[2];
  }
  sys.rhs(y.data(), 0.0, yd.data());
  double scale = 0.0;
  // Scale: the force a single unit displacement of 1e-7 m would produce on the stiffest contact.
  for (const auto& law : sys.laws()) scale = std::max(scale, law.normal.k_m() * 1e-7);
  for (std::size_t c = 0; c < sys.contacts().size(); ++c) {
    const auto f = sys.contact_force(static_cast<int>(c), y.data(), 0.0);
    for (double v : f) CHECK(std::abs(v) <= 1e-12 * scale);
  }
  double zmax = 0.0;
  for (std::int64_t k = 2 * sys.dof(); k < sys.state_size(); ++k)
    zmax = std::max(zmax, std::abs(yd[k]));
  CHECK(zmax <= 1e-12 * 1e-7 * 1e5);  // fastest chain rate ~ k/c ~ 1e5 1/s times 1e-7 m
}

TEST_CASE("with the plates free, contact forces conserve linear and angular momentum") {
  const Specimen s = small_specimen(3, 3, 3, false);
  const DemSystem sys(s, two_phase_materials(), SystemOptions{});
  const auto y = random_state(sys, 11);
  std::vector<double> yd(sys.state_size());
  sys.rhs(y.data(), 0.0, yd.data());
  Vec3 P{0, 0, 0}, L{0, 0, 0};
  double fscale = 0.0;
  for (std::size_t c = 0; c < sys.contacts().size(); ++c)
    for (double v : sys.contact_force(static_cast<int>(c), y.data(), 0.0))
      fscale = std::max(fscale, std::abs(v));
  for (std::size_t p = 0; p < s.particles.size(); ++p) {
    const auto M = sys.mass_block(static_cast<int>(p));
    const double* a = yd.data() + sys.dof() + 6 * p;
    double F[6] = {0, 0, 0, 0, 0, 0};
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) F[r] += M[r * 6 + c] * a[c];
    const auto& x = s.particles[p].x_m;
    for (int k = 0; k < 3; ++k) P[k] += F[k];
    L[0] += x[1] * F[2] - x[2] * F[1] + F[3];
    L[1] += x[2] * F[0] - x[0] * F[2] + F[4];
    L[2] += x[0] * F[1] - x[1] * F[0] + F[5];
  }
  // Round-off: sums of O(contacts) forces of size fscale, moments with arms of the specimen size.
  for (int k = 0; k < 3; ++k) {
    CHECK(std::abs(P[k]) <= 1e-12 * fscale * sys.contacts().size());
    CHECK(std::abs(L[k]) <= 1e-12 * fscale * 3e-4 * sys.contacts().size());
  }
}

TEST_CASE("layout counts and bad input") {
  const Specimen s = small_specimen(3, 3, 4, true);
  const DemSystem sys(s, two_phase_materials(), SystemOptions{});
  const auto& l = sys.layout();
  CHECK(l.free_particles + l.fixed_particles + l.plate_particles ==
        static_cast<int>(s.particles.size()));
  CHECK(l.fixed_particles == 9);
  CHECK(l.plate_particles == 9);
  CHECK(l.dof == 6 * l.free_particles);
  CHECK(l.active_contacts + l.inactive_contacts == static_cast<int>(s.bonds.size()));
  CHECK(l.state == 2 * l.dof + l.internal);
  BondMaterials only_mastic(std::nullopt);
  only_mastic.set(0, 0, BondMaterial{test_gk9(), std::nullopt, 1.0, 1.0});
  CHECK_THROWS_WITH(DemSystem(s, only_mastic, SystemOptions{}),
                    Catch::Contains("no bond law is set for the pair"));
  SystemOptions bad;
  bad.mass_scale = -1;
  CHECK_THROWS_WITH(DemSystem(s, two_phase_materials(), bad),
                    "mass_scale = -1 must be positive and finite");
  CHECK_THROWS_AS(BondMaterial({GKModel::kelvin_voigt(1, 1), std::nullopt, 1, 1}).validate(),
                  Error);
}
