// Creep and recovery of a cubic array with flow-memory bonds (BondMaterial::memory_strain), CVODE
// with KLU and the analytic Jacobian re-assembled at the state: at a tiny stress the response is
// the linear bonds' to the integrator's tolerance; at a large stress less is recovered; and,
// because the axial cubic array maps every vertical bond onto the macroscopic law exactly (below),
// the DEM history equals the exact constant-stress solution of rheology/flow_memory_law.hpp.
//
// The exact mapping. small_cubic(1.2e-3, 2e-3): 5 columns (the axis and its four lattice
// neighbours) of n_z = 5 spheres of r = 0.2 mm, bonds L = 2r, A = pi r^2, rigidly bonded plates,
// axial load. By symmetry every column carries F / 5 through its n_z - 1 vertical bonds in series
// and every horizontal bond connects particles that move alike (zero force). In the stress
// s = f / (A delta) and strain e = u / L of a bond, the contact chain is the macroscopic law
// itself: k = E A delta / L, c = C A delta / L, u_c = gamma_c L give s = E (e - sum z / L),
// d(q/L)/dt = (s - E_i q/L) / C_i - r q/L and r = |f| / (c_m u_c) = |s| / (C_m gamma_c). So with
// the nominal stress sigma = F / (pi R^2) (R = D/2), each vertical bond sees
//   s(t) = beta sigma(t),  beta = pi R^2 / (5 pi r^2 delta),
// and the plate strain (h = 2 r n_z) is eps = (n_z - 1) L e / h = (n_z - 1) / n_z e(t), e(t) the
// macroscopic law's strain under s(t). Quasi-statically, that is: inertia only rings after the
// 1 ms ramps, at ~(w ramp)^-4 ~ 1e-7 of the response (verify_creep.cpp). For linear bonds this is
// the geometric constant c = n_z / ((n_z - 1) beta), checked against the frequency-domain solver.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "vedem/experiment/plate_tests.hpp"
#include "vedem/experiment/reference_cases.hpp"
#include "vedem/integrate/cvode_integrator.hpp"
#include "vedem/rheology/flow_memory_law.hpp"

using namespace vedem;

namespace {

// A Burgers law of the size a fit to a mastic near 30 C gives (verify_creep.cpp): glassy 3e8 Pa,
// Maxwell time 0.033 s, retardation time 1 s; delta 1.9, alpha 0.5.
GKModel mastic_burgers() { return GKModel::burgers(3e8, 1e7, 1e6, 1e6); }
constexpr double kDelta = 1.9, kAlpha = 0.5;
// gamma_c = 2e-3: at 1e4 Pa held 10 s the flow strain, sigma t / C_m ~ 1e-2, is 5 gamma_c (a strong
// loss of memory); at 1e-3 Pa it is 1e-9 = 5e-7 gamma_c, so the memory changes the response by
// ~5e-7 of itself, below CVODE's rtol.
constexpr double kGammaC = 2e-3;
constexpr double kRamp_s = 1e-3, kUnload_s = 10.0;

Specimen specimen() { return small_cubic(1.2e-3, 2e-3); }

BondMaterials bonds(bool memory) {
  BondMaterial m{mastic_burgers(), std::nullopt, kDelta, kAlpha};
  if (memory) m.memory_strain = kGammaC;
  return BondMaterials(m);
}

std::vector<double> output_times() {
  std::vector<double> t;
  for (int k = 0; k <= 8; ++k) t.push_back(1e-3 * std::pow(10.0, 0.5 * k));  // 1e-3 .. 10 s
  for (int k = 0; k <= 8; ++k) t.push_back(kUnload_s + 2e-3 * std::pow(10.0, 0.5 * k));  // .. 20 s
  t.push_back(kUnload_s + 100.0);
  return t;
}

struct Run {
  std::vector<HistoryPoint> h;
  IntegratorSummary summary;
};

// CVODE (KLU) at rtol 1e-6, BDF order <= 2 (the lightly damped inertial modes, verify_creep.cpp),
// tolerance scales from the elastic strain of the load.
Run creep(const DemSystem& sys, double stress_Pa) {
  CreepOptions opt;
  opt.stress_Pa = stress_Pa;
  opt.ramp_s = kRamp_s;
  opt.unload_at_s = kUnload_s;
  opt.output_times_s = output_times();
  CvodeOptions base;
  base.rtol = 1e-6;
  base.max_order = 2;
  const CvodeOptions o =
      scales_for_plate_test(sys, stress_Pa / mastic_burgers().glassy_modulus_Pa(), base);
  Run r;
  r.h = creep_test(
      sys, opt,
      [o](const DemSystem& s, PlateInput in) {
        return std::make_unique<CvodeIntegrator>(s, std::move(in), o);
      },
      &r.summary);
  REQUIRE(r.h.size() == opt.output_times_s.size());
  return r;
}

// The strain left at the end over the strain just before unloading.
double unrecovered(const std::vector<HistoryPoint>& h) {
  double before = 0.0;
  for (const auto& p : h)
    if (p.t_s <= kUnload_s) before = p.strain;
  return h.back().strain / before;
}

// The expected plate strain per nominal stress at the output times: (n_z - 1) / n_z x the
// macroscopic flow-memory law's strain under s(t) = beta sigma level(t) over sigma. The ramps by
// advance_stress_history (exponential midpoint, second order; 4000 substeps of 2.5e-7 s, whose
// error ~ (2.5e-7 s / tau_m)^2 ~ 1e-10 is far below the DEM's), the holds by the exact
// advance_constant_stress.
std::vector<double> macro_expected(const GKModel& law, std::optional<double> gamma_c,
                                   double stress_Pa, double beta, double column_factor) {
  FlowMemoryLaw fm;
  fm.model = law;
  fm.memory_strain = gamma_c;
  fm.validate();
  FlowMemoryState s = FlowMemoryState::at_rest(fm);
  const auto level = [](double t) {
    return smooth_ramp(t, kRamp_s) - smooth_ramp(t - kUnload_s, kRamp_s);
  };
  const auto sigma = [&](double t) { return beta * stress_Pa * level(t); };
  std::vector<double> out;
  double t = 0.0;
  const auto go = [&](double t1) {  // from t to t1, ramps by substeps
    while (t < t1) {
      double stop = t1;
      if (t < kRamp_s)
        stop = std::min(t1, kRamp_s);
      else if (t < kUnload_s)
        stop = std::min(t1, kUnload_s);
      else if (t < kUnload_s + kRamp_s)
        stop = std::min(t1, kUnload_s + kRamp_s);
      const bool ramp = t < kRamp_s || (t >= kUnload_s && t < kUnload_s + kRamp_s);
      if (ramp)
        advance_stress_history(fm, s, sigma, t, stop,
                               std::max(1, static_cast<int>(4000 * (stop - t) / kRamp_s)));
      else
        advance_constant_stress(fm, s, sigma(t), stop - t);
      t = stop;
    }
  };
  for (double to : output_times()) {
    go(to);
    out.push_back(column_factor * flow_memory_strain(fm, s, sigma(to)) / stress_Pa);
  }
  return out;
}

}  // namespace

TEST_CASE(
    "memory bonds in creep and recovery: linear at a tiny stress, less recovery at a large "
    "one, the exact macroscopic law on the cubic array") {
  const Specimen sp = specimen();
  SystemOptions lo;
  lo.mode = PlateMode::axial;
  lo.drive = PlateDrive::loaded;
  const DemSystem mem(sp, bonds(true), lo), lin(sp, bonds(false), lo);
  REQUIRE_FALSE(mem.is_linear());
  REQUIRE(lin.is_linear());
  REQUIRE(mem.free_particles() == 15);

  // The mapping, on the linear bonds: the frequency-domain modulus (prescribed plate, inertia
  // off) over the macroscopic one is c = n_z / ((n_z - 1) beta) at every frequency.
  int columns = 0;
  for (const auto& pc : sp.plate_contacts) columns += pc.plate == Plate::bottom ? 1 : 0;
  REQUIRE(columns == 5);
  const double r = 2e-4, R = 0.6e-3, nz = 5.0;
  const double beta = R * R / (columns * r * r * kDelta), column_factor = (nz - 1.0) / nz;
  {
    SystemOptions po;
    po.mode = PlateMode::axial;
    const DemSystem prescribed(sp, bonds(false), po);
    for (double f : {1e-3, 1.0, 1e3}) {
      const auto p = frequency_point_exact(prescribed, f, false);
      const double c = p.modulus_Pa / mastic_burgers().modulus_abs_Pa(omega_from_hz(f));
      // Both sides are closed forms to round-off (a sparse solve of a 15-particle system).
      CHECK(c == Approx(1.0 / (beta * column_factor)).epsilon(1e-10));
    }
  }

  // (a) A tiny stress: memory bonds give the linear response. Both runs carry CVODE's error,
  // rtol 1e-6 on the contact forces (measured against the exact law below: 3.2e-6); the memory
  // itself changes the response by ~5e-7 (header; checked below). Bound 2e-5 (measured 1.0e-6).
  const double tiny = 1e-3, large = 1e4;
  const Run a_mem = creep(mem, tiny), a_lin = creep(lin, tiny);
  double worst_a = 0.0;
  for (std::size_t k = 0; k < a_mem.h.size(); ++k)
    worst_a = std::max(worst_a, std::abs(a_mem.h[k].value / a_lin.h[k].value - 1.0));
  INFO("tiny stress: max |J_memory / J_linear - 1| = " << worst_a);
  CHECK(worst_a <= 2e-5);

  // (b) A large stress: less recovery. Linear: the unrecovered fraction is the same at every
  // stress (the free dashpot's share, here ~0.5); with memory the Kelvin element's stored strain
  // has largely become permanent (measured 0.854 vs 0.499).
  const Run b_mem = creep(mem, large), b_lin = creep(lin, large);
  const double u_mem = unrecovered(b_mem.h), u_lin = unrecovered(b_lin.h),
               u_tiny = unrecovered(a_mem.h);
  INFO("unrecovered fraction at " << large << " Pa: memory " << u_mem << ", linear " << u_lin
                                  << "; memory at " << tiny << " Pa " << u_tiny);
  CHECK(u_mem > u_lin + 0.2);
  CHECK(u_tiny == Approx(u_lin).epsilon(1e-4));

  // CVODE with the analytic Jacobian converges: the Jacobian re-evaluated (nonlinear system),
  // few Newton convergence failures, no more than a few times the linear run's steps (measured:
  // 7956 steps, 140 Jacobians, 8 convergence failures; the linear run 9222 steps, 1 Jacobian).
  INFO("memory run: " << b_mem.summary.one_line() << "\nlinear run: " << b_lin.summary.one_line());
  CHECK(b_mem.summary.jac_evals >= 2);
  CHECK(b_mem.summary.newton_conv_fails <= b_mem.summary.steps / 100);
  CHECK(b_mem.summary.steps <= 3 * b_lin.summary.steps);

  // The DEM history against the macroscopic law's exact solution, both stresses; and the linear
  // run against the same law without memory (the check can fail: memory vs no memory differ by
  // far more than the bound at the large stress).
  const auto e_mem = macro_expected(mastic_burgers(), kGammaC, large, beta, column_factor);
  const auto e_lin = macro_expected(mastic_burgers(), std::nullopt, large, beta, column_factor);
  const auto e_tiny = macro_expected(mastic_burgers(), kGammaC, tiny, beta, column_factor);
  double worst_mem = 0.0, worst_lin = 0.0, worst_tiny = 0.0, t_worst = 0.0, apart = 0.0;
  for (std::size_t k = 0; k < e_mem.size(); ++k) {
    const double err = std::abs(b_mem.h[k].value / e_mem[k] - 1.0);
    if (err > worst_mem) {
      worst_mem = err;
      t_worst = b_mem.h[k].t_s;
    }
    worst_lin = std::max(worst_lin, std::abs(b_lin.h[k].value / e_lin[k] - 1.0));
    worst_tiny = std::max(worst_tiny, std::abs(a_mem.h[k].value / e_tiny[k] - 1.0));
    apart = std::max(apart, std::abs(e_lin[k] / e_mem[k] - 1.0));
  }
  INFO("DEM vs macroscopic exact: memory " << worst_mem << " at " << t_worst << " s, linear "
                                           << worst_lin << ", tiny " << worst_tiny
                                           << "; memory vs no memory apart by " << apart);
  // Tolerance: CVODE rtol 1e-6 on the contact forces, its global error a few rtol over ~8e3
  // steps of BDF1-2 (verify_creep.cpp measures 6.6e-6 for a linear assembly), plus the ringing
  // ~1e-7 after the ramps: bound 3e-5. Measured 3.2e-6 in all three runs, largest at the end of
  // the load ramp (t = 1 ms, the smallest strain).
  CHECK(worst_mem <= 3e-5);
  CHECK(worst_lin <= 3e-5);
  CHECK(worst_tiny <= 3e-5);
  CHECK(apart > 0.1);
  // The law itself at the tiny stress: memory and no memory apart by ~5e-7 (measured 4.3e-7), so
  // (a) compares the integrator's errors, not a difference of laws.
  double apart_tiny = 0.0;
  for (std::size_t k = 0; k < e_mem.size(); ++k)
    apart_tiny = std::max(apart_tiny, std::abs(e_tiny[k] / e_lin[k] - 1.0));
  INFO("macroscopic law at " << tiny << " Pa: memory vs none " << apart_tiny);
  CHECK(apart_tiny < 2e-6);
}
