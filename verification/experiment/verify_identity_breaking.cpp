// Verification: cases where the identity of docs/DESIGN.md section 1 must break, and breaks by the
// amount the physics predicts (frequency domain, inertia off, 1e-3 .. 1e3 Hz; M-0 at 30 C law with
// delta 1.9, alpha 0.5; a five-layer cubic specimen 2.4 mm across, 105 particles).
//
// Both cases mix the viscoelastic mastic contacts (every chain the same time function, complex
// modulus g(w) = G*_macro(w)) with linear elastic contacts of one real modulus E. By linearity and
// homogeneity the plate modulus is then exactly
//     G*_DEM(w) = g F(u),   u = g / E,
// where F(u) is the plate modulus of the same specimen with *elastic* contacts everywhere: modulus
// 1 on the mastic contacts and 1/u on the elastic ones (a static, real computation). As long as the
// elastic contacts do not connect the plates by themselves, F is analytic at u = 0 with real
// Taylor coefficients (F(0) is the assembly with rigid elastic contacts, for which the identity
// holds again), so F at the complex u = g / E follows from real elastic solves by analytic
// continuation: F is interpolated on 8 Chebyshev nodes of [0, U], U = E_m / E >= |u|, and the
// polynomial evaluated at the complex u. The predicted phase drop
//     drop_pred(w) = phase_macro(w) - arg(g F(u))
// is independent of the complex viscoelastic solve it is compared with. Its error: continuation
// truncation, estimated by leaving out the node nearest 0 (asserted <= 1e-3 of the drop + 1e-6
// deg), and round-off in the DEM phase, which grows with the stiffness ratio E / |g| (a few 1e-7
// deg at 1e-3 Hz). Tolerance: 2e-3 of the drop + 2e-6 deg.
//
// (a) Elastic wall contacts, E_wall = 3 E_m (the wall's delta/alpha those of the mastic):
//   expected: the phase is lower than the macro phase at every frequency, torsion and axial, by
//   drop_pred within the tolerance; the drop falls like 1 / E_wall: drop(30 E_m) / drop(300 E_m) in
//   [9, 11], drop(3 E_m) / drop(30 E_m) in [7, 11] (second-order terms at 3 E_m), at 0.1 .. 1e3 Hz.
//   Axial: the plate layers translate rigidly, so the walls are exactly a spring in series,
//   1 / G* = 1 / (c g) + kappa / E_wall, c the rigid-plate constant, kappa from one elastic solve:
//   checked to 1e-5 of the drop. (In torsion that series model misses by up to 8 times the drop: a
//   particle on a point wall contact can roll about x and y, which a rigidly bonded plate layer
//   cannot, so the bulk is softer than c g. The continuation makes no such assumption.)
// (b) An aggregate phase: a set of particles of the middle layer carries an elastic law
//   (E_agg = 3 E_m) on aggregate-aggregate and aggregate-mastic bonds. Middle layer, so that the
//   elastic bonds never connect the plates: drawn at random through the height, the elastic bonds
//   around the aggregate particles span the five layers already at a few % (two aggregate particles
//   stacked in layers 2 and 4 suffice), the assembly becomes a solid (measured on small_cubic()
//   with 20 % drawn at random, E_agg = 3 E_m: phase 0.37 deg at 1e-3 Hz, a drop of 86.5 deg), F
//   has a pole at u = 0 and the continuation does not apply.
//   expected: with the aggregate law equal to the mastic law, modulus and phase equal the uniform
//   specimen's to 1e-9; with the elastic aggregate the phase is lower at every frequency, by
//   drop_pred within the tolerance; the drop grows with the aggregate fraction (nested sets of 25,
//   50, 100 % of the middle layer); above the mastic's glassy modulus it *falls* as the aggregate
//   stiffens, like 1 / E_agg (drop(3 E_m) / drop(30 E_m) in [7, 11], drop(30 E_m) / drop(300 E_m)
//   in [9, 11]): rigid aggregates store nothing, the compliance left is all the mastic's and the
//   identity holds again with the stiff-limit constant F(0): |G*_DEM(300 E_m)| / (F(0) |g|) within
//   1e-2 of 1. So the drop is not monotonic in the aggregate stiffness over all stiffnesses; it
//   vanishes for E_agg -> infinity.
// The comparisons can fail: a prediction with E 10 % off misses the largest drop by 7-9 %.
// Measured (1 s for both cases):
//   walls, torsion: drop 1.2e-4 (1e-3 Hz) .. 0.60 deg, prediction error <= 1.5e-7 deg (1.3e-3 of
//     the drop at 1e-3 Hz, round-off; continuation estimate 3e-6); drop ratios 3/30 E_m 9.14-10.0,
//     30/300 E_m 9.89-10.01; the series model with the rigid-plate c is off by up to 8x the drop.
//   walls, axial: drop 2.4e-4 .. 1.24 deg, prediction error <= 2e-6 of the drop (5e-10 deg); the
//     series model likewise 2e-6; ratios 9.39-10.0 and 9.93-10.0.
//   aggregate: law = mastic law: modulus and phase bit-identical to the uniform specimen (0
//   change);
//     half the middle layer at 3 E_m: drop 5.1e-4 .. 2.20 deg, prediction error <= 8.7e-6 of the
//     drop (6e-6 deg); 25 % 2.6e-4 .. 1.16 deg, 100 % 7.1e-4 .. 3.15 deg; ratios 3/30 E_m 8.0-10.0,
//     30/300 E_m 9.75-10.0; F(0) = 0.3219 vs the uniform c 0.2215, |G*(300 E_m)| / (F(0) |g|) - 1
//     <= 1.5e-3.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <functional>
#include <random>
#include <vector>

#include "cases.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/integrate/frequency_solver.hpp"

using namespace vedem;
using namespace vedem::verification;
using cd = std::complex<double>;

namespace {

Specimen specimen() { return small_cubic(2.4e-3, 2e-3); }
GKModel spring(double E) { return GKModel(E, std::nullopt, {}); }
BondMaterial bond(const GKModel& law) { return BondMaterial{law, std::nullopt, 1.9, 0.5}; }

std::vector<double> decades(double lo, double hi) {
  std::vector<double> f;
  for (double l = std::log10(lo); l <= std::log10(hi) + 1e-9; l += 1.0)
    f.push_back(std::pow(10.0, l));
  return f;
}
const std::vector<double> kAll = decades(1e-3, 1e3);   // every check of "at every frequency"
const std::vector<double> kHigh = decades(1e-1, 1e3);  // ratios: drops well above round-off

// G*_DEM at the frequencies (quasi-static), and the static modulus of an elastic system.
std::vector<cd> sweep(const DemSystem& s, const std::vector<double>& f) {
  FrequencySolver solver(s, false);
  std::vector<cd> G;
  for (double x : f)
    G.push_back(solver.solve(omega_from_hz(x)).plate_stiffness * modulus_factor(s));
  return G;
}
double static_modulus(const DemSystem& s) { return std::real(sweep(s, {1.0})[0]); }

std::vector<double> drops(const GKModel& law, const std::vector<double>& f,
                          const std::vector<cd>& G) {
  std::vector<double> d;
  for (std::size_t k = 0; k < f.size(); ++k)
    d.push_back(law.phase_deg(omega_from_hz(f[k])) - std::arg(G[k]) * kDegPerRad);
  return d;
}

// F(u) on Chebyshev nodes of [0, U]; Lagrange evaluation at complex u with the first n nodes (the
// last node is the one nearest 0).
struct Continuation {
  std::vector<double> u, F;
  Continuation(const std::function<double(double)>& elastic, double U, int n = 8) {
    for (int j = 0; j < n; ++j) {
      u.push_back(0.5 * U * (1.0 + std::cos(kPi * (j + 0.5) / n)));
      F.push_back(elastic(u.back()));
    }
  }
  cd operator()(cd z, int n = -1) const {
    if (n < 0) n = static_cast<int>(u.size());
    cd s = 0.0;
    for (int j = 0; j < n; ++j) {
      cd L = 1.0;
      for (int k = 0; k < n; ++k)
        if (k != j) L *= (z - u[k]) / (u[j] - u[k]);
      s += L * F[j];
    }
    return s;
  }
};

struct PredictionCheck {
  double worst_error = 0.0, worst_abs_error = 0.0, worst_estimate = 0.0, min_drop = 1e300,
         max_drop = 0.0;
  double off10 =
      0.0;  // error of a prediction with the elastic modulus 10 % off, at the largest drop
};
// Compares the measured drops with the continuation's, frequency by frequency.
PredictionCheck check_prediction(const GKModel& law, double E, const Continuation& F,
                                 const std::vector<double>& f, const std::vector<double>& drop,
                                 const char* what) {
  PredictionCheck r;
  for (std::size_t k = 0; k < f.size(); ++k) {
    const double w = omega_from_hz(f[k]);
    const cd g = law.modulus(w), u = g / E;
    const double macro = law.phase_deg(w);
    const double pred = macro - std::arg(g * F(u)) * kDegPerRad;
    const double pred_less =
        macro - std::arg(g * F(u, static_cast<int>(F.u.size()) - 1)) * kDegPerRad;
    const double err = std::abs(pred - drop[k]), est = std::abs(pred_less - pred);
    INFO(what << " at " << f[k] << " Hz: macro phase " << macro << " deg, drop " << drop[k]
              << ", predicted " << pred << " (estimate of its error " << est << ")");
    CHECK(drop[k] > 0.0);
    CHECK(est <= 1e-3 * drop[k] + 1e-6);
    CHECK(err <= 2e-3 * drop[k] + 2e-6);
    r.worst_error = std::max(r.worst_error, err / drop[k]);
    r.worst_abs_error = std::max(r.worst_abs_error, err);
    if (drop[k] > r.max_drop)
      r.off10 = std::abs(macro - std::arg(g * F(u / 1.1)) * kDegPerRad - drop[k]) / drop[k];
    r.worst_estimate = std::max(r.worst_estimate, est / drop[k]);
    r.min_drop = std::min(r.min_drop, drop[k]);
    r.max_drop = std::max(r.max_drop, drop[k]);
  }
  // The comparison can fail: the same prediction with E 10 % too high misses the largest drop.
  INFO(what << ": prediction with E x 1.1 off by " << r.off10 << " of the largest drop");
  CHECK(r.off10 > 2e-2);
  return r;
}

void check_ratio(const std::vector<double>& a, const std::vector<double>& b, double lo, double hi,
                 double* rmin, double* rmax, const char* what) {
  *rmin = 1e300;
  *rmax = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const double r = a[k] / b[k];
    INFO(what << " at " << kHigh[k] << " Hz: " << a[k] << " / " << b[k] << " = " << r);
    CHECK(r >= lo);
    CHECK(r <= hi);
    *rmin = std::min(*rmin, r);
    *rmax = std::max(*rmax, r);
  }
}

}  // namespace

TEST_CASE("identity breaking: elastic wall contacts lower the phase by the predicted amount") {
  const GKModel law = m0_30C();
  const double Em = law.Em_Pa();
  const Specimen spec = specimen();
  for (auto mode : {PlateMode::torsion, PlateMode::axial}) {
    const char* name = mode == PlateMode::torsion ? "torsion" : "axial";
    SystemOptions rigid;
    rigid.mode = mode;
    auto walls = [&](double E) {
      SystemOptions o = rigid;
      o.plates = PlateBonding::elastic;
      o.wall = WallLaw{E, 1.9, 0.5};
      return o;
    };
    const double E3 = 3.0 * Em;
    const auto d3 = drops(law, kAll, sweep(DemSystem(spec, uniform(law), walls(E3)), kAll));
    const Continuation F(
        [&](double u) {
          return static_modulus(DemSystem(spec, uniform(spring(1.0)), walls(1.0 / u)));
        },
        Em / E3);
    const auto pc = check_prediction(law, E3, F, kAll, d3, name);

    // 1 / E_wall scaling.
    std::vector<double> d3h(d3.end() - static_cast<long>(kHigh.size()), d3.end());
    const auto d30 =
        drops(law, kHigh, sweep(DemSystem(spec, uniform(law), walls(30.0 * Em)), kHigh));
    const auto d300 =
        drops(law, kHigh, sweep(DemSystem(spec, uniform(law), walls(300.0 * Em)), kHigh));
    double r1lo, r1hi, r2lo, r2hi;
    check_ratio(d3h, d30, 7.0, 11.0, &r1lo, &r1hi, "drop(3 Em) / drop(30 Em)");
    check_ratio(d30, d300, 9.0, 11.0, &r2lo, &r2hi, "drop(30 Em) / drop(300 Em)");

    // The naive series model 1 / G* = 1 / (c g) + kappa / E_wall: exact in axial, not in torsion.
    const double c = static_modulus(DemSystem(spec, uniform(spring(1.0)), rigid));
    const double kappa = (1.0 / F.F[0] - 1.0 / c) / F.u[0];  // one elastic solve (a node of F)
    double series_worst = 0.0;
    for (std::size_t k = 0; k < kAll.size(); ++k) {
      const double w = omega_from_hz(kAll[k]);
      const cd g = law.modulus(w);
      const double pred =
          law.phase_deg(w) - std::arg(1.0 / (1.0 / (c * g) + kappa / E3)) * kDegPerRad;
      series_worst = std::max(series_worst, std::abs(pred - d3[k]) / d3[k]);
      if (mode == PlateMode::axial) {
        INFO("axial series model at " << kAll[k] << " Hz: drop " << d3[k] << ", series " << pred);
        CHECK(std::abs(pred - d3[k]) <= 1e-5 * d3[k] + 2e-6);
      }
    }
    WARN(name << " walls at 3 Em: drop " << pc.min_drop << " .. " << pc.max_drop
              << " deg, prediction error <= " << pc.worst_error << " of the drop, "
              << pc.worst_abs_error << " deg (estimate " << pc.worst_estimate
              << "; with E_wall 10 % off: " << pc.off10 << "); drop ratios 3/30 Em " << r1lo
              << " .. " << r1hi << ", 30/300 Em " << r2lo << " .. " << r2hi
              << "; series model (rigid-plate c " << c << ") off by up to " << series_worst
              << " of the drop");
  }
}

TEST_CASE(
    "identity breaking: an elastic aggregate phase lowers the phase by the predicted amount") {
  const GKModel law = m0_30C();
  const double Em = law.Em_Pa();
  const Specimen base = specimen();
  // Middle-layer particles in a fixed random order: the aggregate sets are nested prefixes.
  std::vector<int> mid;
  for (int i = 0; i < static_cast<int>(base.particles.size()); ++i)
    if (std::abs(base.particles[i].x_m[2] - 0.5 * base.height_m) < 1e-9) mid.push_back(i);
  REQUIRE(mid.size() == 21);
  std::mt19937 rng(5);
  std::shuffle(mid.begin(), mid.end(), rng);
  auto with_aggregate = [&](double fraction) {
    Specimen s = base;
    s.phase_names = {"mastic", "aggregate"};
    const int n = static_cast<int>(std::lround(fraction * mid.size()));
    for (int k = 0; k < n; ++k) s.particles[mid[k]].phase = 1;
    return s;
  };
  auto materials = [&](const GKModel& mastic, const GKModel& aggregate) {
    BondMaterials b(bond(mastic));
    b.set(0, 1, bond(aggregate));
    b.set(1, 1, bond(aggregate));
    return b;
  };
  const SystemOptions o;
  const Specimen half = with_aggregate(0.5);

  // Aggregate law = mastic law: the identity is untouched, to round-off.
  {
    const auto G0 = sweep(DemSystem(base, uniform(law), o), kAll);
    const auto G1 = sweep(DemSystem(half, materials(law, law), o), kAll);
    double dm = 0.0, dp = 0.0;
    for (std::size_t k = 0; k < kAll.size(); ++k) {
      dm = std::max(dm, std::abs(std::abs(G1[k]) / std::abs(G0[k]) - 1.0));
      dp = std::max(dp, std::abs(std::arg(G1[k]) - std::arg(G0[k])) * kDegPerRad);
    }
    INFO("aggregate law = mastic law: modulus change " << dm << ", phase change " << dp << " deg");
    CHECK(dm <= 1e-9);
    CHECK(dp <= 1e-9);
    WARN("aggregate law = mastic law: modulus change " << dm << ", phase change " << dp << " deg");
  }

  // Elastic aggregate at 3 Em, half the middle layer: lowered everywhere, by the predicted amount.
  const double E3 = 3.0 * Em;
  const auto d50 = drops(law, kAll, sweep(DemSystem(half, materials(law, spring(E3)), o), kAll));
  const Continuation F(
      [&](double u) {
        return static_modulus(DemSystem(half, materials(spring(1.0), spring(1.0 / u)), o));
      },
      Em / E3);
  const auto pc =
      check_prediction(law, E3, F, kAll, d50, "aggregate 50 % of the middle layer, 3 Em");

  // More aggregate, more drop (nested sets).
  const auto d25 =
      drops(law, kAll, sweep(DemSystem(with_aggregate(0.25), materials(law, spring(E3)), o), kAll));
  const auto d100 =
      drops(law, kAll, sweep(DemSystem(with_aggregate(1.0), materials(law, spring(E3)), o), kAll));
  for (std::size_t k = 0; k < kAll.size(); ++k) {
    INFO(kAll[k] << " Hz: drop 25 % " << d25[k] << ", 50 % " << d50[k] << ", 100 % " << d100[k]);
    CHECK(d25[k] > 0.0);
    CHECK(d25[k] < d50[k]);
    CHECK(d50[k] < d100[k]);
  }

  // Stiffer aggregate, less drop, like 1 / E_agg; the stiff limit is the identity with F(0).
  std::vector<double> d50h(d50.end() - static_cast<long>(kHigh.size()), d50.end());
  const auto G300 = sweep(DemSystem(half, materials(law, spring(300.0 * Em)), o), kHigh);
  const auto d30 =
      drops(law, kHigh, sweep(DemSystem(half, materials(law, spring(30.0 * Em)), o), kHigh));
  const auto d300 = drops(law, kHigh, G300);
  double rlo, rhi, r3lo, r3hi;
  check_ratio(d50h, d30, 7.0, 11.0, &r3lo, &r3hi, "drop(3 Em) / drop(30 Em)");
  check_ratio(d30, d300, 9.0, 11.0, &rlo, &rhi, "drop(30 Em) / drop(300 Em)");
  const double F0 = std::real(F(0.0));
  const double c_uniform = std::abs(sweep(DemSystem(base, uniform(law), o), {1.0})[0]) /
                           law.modulus_abs_Pa(omega_from_hz(1.0));
  double lim = 0.0;
  for (std::size_t k = 0; k < kHigh.size(); ++k)
    lim = std::max(
        lim,
        std::abs(std::abs(G300[k]) / (F0 * law.modulus_abs_Pa(omega_from_hz(kHigh[k]))) - 1.0));
  INFO("stiff-limit constant F(0) " << F0 << " (uniform " << c_uniform
                                    << "); |G*(300 Em)| / (F(0) |g|) - 1 <= " << lim);
  CHECK(lim <= 1e-2);
  CHECK(F0 > 1.01 * c_uniform);
  WARN("aggregate (half the middle layer, 3 Em): drop "
       << pc.min_drop << " .. " << pc.max_drop << " deg, prediction error <= " << pc.worst_error
       << " of the drop, " << pc.worst_abs_error << " deg (estimate " << pc.worst_estimate
       << "; with E_agg 10 % off: " << pc.off10 << "); 25 % " << d25.front() << " .. "
       << *std::max_element(d25.begin(), d25.end()) << ", 100 % " << d100.front() << " .. "
       << *std::max_element(d100.begin(), d100.end()) << " deg; drop ratio 3/30 Em " << r3lo
       << " .. " << r3hi << ", 30/300 Em " << rlo << " .. " << rhi << "; F(0) " << F0
       << " vs uniform c " << c_uniform << ", |G*(300 Em)| / (F(0)|g|) - 1 <= " << lim);
}
