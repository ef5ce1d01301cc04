// A small irregular specimen for system tests: a jittered lattice of particles in a cylinder-like
// block, bonds between near neighbours with off-centre contact points, random areas and two phases.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "vedem/core/jacobian_check.hpp"
#include "vedem/specimen/specimen.hpp"
#include "vedem/system/bond_material.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem::testing {

inline Specimen small_specimen(int nx, int ny, int nz, bool with_plates, unsigned seed = 7) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const double a = 1e-4;  // lattice spacing [m]
  Specimen s;
  s.kind = "test";
  s.diameter_m = nx * a;
  s.height_m = nz * a;
  s.phase_names = {"mastic", "aggregate"};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        Particle p;
        p.x_m = {(i - 0.5 * (nx - 1)) * a + 0.1 * a * U(rng),
                 (j - 0.5 * (ny - 1)) * a + 0.1 * a * U(rng),
                 (k + 0.5) * a + (with_plates && (k == 0 || k == nz - 1) ? 0.0 : 0.1 * a * U(rng))};
        p.radius_m = 0.5 * a;
        p.mass_kg = 2000.0 * a * a * a * (1.0 + 0.2 * U(rng));
        const double I = p.mass_kg * a * a / 6.0;
        p.inertia_kg_m2 = {I * (1 + 0.1 * U(rng)), I * (1 + 0.1 * U(rng)), I * (1 + 0.1 * U(rng)),
                           0.05 * I * U(rng),      0.05 * I * U(rng),      0.05 * I * U(rng)};
        p.phase = (U(rng) > 0.5) ? 1 : 0;
        s.particles.push_back(p);
      }
  const int n = static_cast<int>(s.particles.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const auto& xi = s.particles[i].x_m;
      const auto& xj = s.particles[j].x_m;
      const Vec3 d{xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]};
      const double L = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (L > 1.5 * a) continue;
      Bond b;
      b.i = i;
      b.j = j;
      b.length_m = L;
      // A facet normal that is not exactly the centre line, and an off-centre contact point.
      Vec3 nrm{d[0] / L + 0.1 * U(rng), d[1] / L + 0.1 * U(rng), d[2] / L + 0.1 * U(rng)};
      const double ln = std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
      b.normal = {nrm[0] / ln, nrm[1] / ln, nrm[2] / ln};
      b.point_m = {0.5 * (xi[0] + xj[0]) + 0.1 * a * U(rng),
                   0.5 * (xi[1] + xj[1]) + 0.1 * a * U(rng),
                   0.5 * (xi[2] + xj[2]) + 0.1 * a * U(rng)};
      b.area_m2 = a * a * (0.5 + 0.4 * U(rng));
      s.bonds.push_back(b);
    }
  if (with_plates) {
    for (int i = 0; i < n; ++i) {
      const auto& x = s.particles[i].x_m;
      const bool bottom = x[2]<0.6 * a, top = x[2]>(nz - 0.6) * a;
      if (!bottom && !top) continue;
      PlateContact pc;
      pc.particle = i;
      pc.plate = bottom ? Plate::bottom : Plate::top;
      pc.point_m = {x[0], x[1], bottom ? 0.0 : s.height_m};
      pc.area_m2 = a * a;
      pc.length_m = 0.5 * a;
      s.plate_contacts.push_back(pc);
    }
  }
  return s;
}

// M-0-like 9-element GK law (SI) and a Burgers law for the second phase.
inline GKModel test_gk9() {
  std::vector<KelvinElement> k;
  for (int i = 0; i < 9; ++i) {
    const double tau = std::pow(10.0, -5.0 + i);
    const double E = 2e8 / std::pow(2.0, i);
    k.push_back({E, E * tau});
  }
  return GKModel::generalized_kelvin(3e8, 3e6, k);
}

inline BondMaterials two_phase_materials() {
  BondMaterial mastic{test_gk9(), std::nullopt, 1.9, 0.6};
  BondMaterial agg{GKModel::burgers(1e9, 1e8, 5e8, 1e6), GKModel::solid(4e8, {{2e8, 2e3}}), 1.5,
                   1.0};
  BondMaterials m(mastic);
  m.set(1, 1, agg);
  m.set(0, 1, BondMaterial{GKModel::maxwell(5e8, 1e7), std::nullopt, 1.2, 0.3});
  return m;
}

// Every combination of plate mode, drive and bonding (elastic walls of 1e8 Pa, delta 1, alpha 0.5).
inline std::vector<SystemOptions> all_plate_options() {
  std::vector<SystemOptions> all;
  for (auto mode : {PlateMode::torsion, PlateMode::axial})
    for (auto drive : {PlateDrive::prescribed, PlateDrive::loaded})
      for (auto bonding : {PlateBonding::rigid, PlateBonding::elastic}) {
        SystemOptions o;
        o.mode = mode;
        o.drive = drive;
        o.plates = bonding;
        o.wall = {1e8, 1.0, 0.5};
        all.push_back(o);
      }
  return all;
}

// The assembled Jacobian J at state y against central differences of the rhs
// (core/jacobian_check.hpp: the error of an entry relative to the largest |J| in its row). Rows,
// not columns: a column of a normal-chain state holds the particles' accelerations (~1e13) beside
// the slip or memory rates (~1e6), so a column scale would hide an error in those rows. Step
// h = 1e-4 of the state's size 1e-7 = 1e-11. Where the rhs is smooth around the state (no regime
// change within h) the error is the truncation O((h / |y|)^2) ~ 1e-8 (for the memory terms
// ~ (h / elongation)^2 = 4e-8 at the smallest elongations) plus round-off: the magnitudes of a
// row's terms sum to about S_i sum |y_j| over its nonzeros (~100 x 1e-7 = 1e-5), giving
// eps x 1e-5 / h ~ 2e-10 of the row. The bound 1e-6 leaves a factor 25-100 over the truncation.
inline JacobianCheckResult jacobian_fd_check(const DemSystem& sys, const std::vector<double>& y,
                                             double plate_input, const CscMatrix& J) {
  const JacobianFunction rhs = [&](const std::vector<double>& x, std::vector<double>& ydot) {
    sys.rhs(x.data(), plate_input, ydot.data());
  };
  JacobianCheckOptions o;
  o.scale = 1e-7;
  o.relative_step = 1e-4;
  o.tolerance = 1e-6;
  return check_jacobian_csc(rhs, y, sys.state_size(), J.col_ptr, J.row_ind, J.values, o);
}

// Two sparse matrices with the same sparsity pattern.
inline bool same_pattern(const CscMatrix& a, const CscMatrix& b) {
  return a.rows == b.rows && a.cols == b.cols && a.col_ptr == b.col_ptr && a.row_ind == b.row_ind;
}

}  // namespace vedem::testing
