// Tests of the MSCR protocol (AASHTO T 350 evaluation) and of the macroscopic predictions: the
// linear superposition and the flow-memory law's exact cycle-by-cycle solution.
#include <catch2/catch.hpp>
#include <cmath>

#include "vedem/core/error.hpp"
#include "vedem/rheology/mscr.hpp"

using namespace vedem;

namespace {

// A binder-like Burgers law at 64 C: flow per 1 s at 100 Pa ~ 2 % strain.
constexpr double kEm = 2e5, kCm = 5e3, kE1 = 1.5e4, kC1 = 6e3;

// The closed-form Burgers creep compliance, written out here independently of GKModel.
double burgers_J(double t) {
  if (t <= 0.0) return 0.0;
  return 1.0 / kEm + t / kCm + (1.0 - std::exp(-t * kE1 / kC1)) / kE1;
}

// T 350 by hand from the closed form: strains as sums of the pulses (left limits).
double hand_strain(const MscrProtocol& p, double t) {
  double g = 0.0;
  for (int k = 0; k < p.total_cycles(); ++k) {
    const double tk = k * (p.creep_s + p.recovery_s);
    if (t <= tk) break;
    const double s = p.cycle_stress_Pa(k);
    g += s * burgers_J(t - tk);
    if (t > tk + p.creep_s) g -= s * burgers_J(t - tk - p.creep_s);
  }
  return g;
}

FlowMemoryLaw burgers_law(std::optional<double> gamma_c = std::nullopt) {
  return FlowMemoryLaw{GKModel::burgers(kEm, kCm, kE1, kC1), gamma_c, std::nullopt};
}

}  // namespace

TEST_CASE("MSCR evaluation follows T 350 on hand-made cycle strains") {
  MscrProtocol p;
  p.stresses_Pa = {100.0, 3200.0};
  p.cycles = 2;
  p.conditioning_cycles = 1;
  REQUIRE(p.total_cycles() == 5);
  CHECK(p.cycle_stress_index(0) == -1);
  CHECK(p.cycle_stress_index(1) == 0);
  CHECK(p.cycle_stress_index(3) == 1);
  CHECK(p.cycle_stress_Pa(0) == 100.0);
  // e1 = ec - e0, e10 = er - e0.
  std::vector<MscrCycle> c = {{0, 100, -1, 0.0, 9.0, 9.0},  // conditioning: not counted
                              {1, 100, 0, 0.0, 0.04, 0.03},
                              {2, 100, 0, 0.03, 0.08, 0.06},
                              {3, 3200, 1, 0.06, 1.06, 0.86},
                              {4, 3200, 1, 0.86, 2.06, 1.76}};
  const MscrResult r = evaluate_mscr(p, c);
  // R: (0.04 - 0.03) / 0.04 = 0.25, (0.05 - 0.03) / 0.05 = 0.4 -> 0.325.
  CHECK(r.at(100).R_fraction == Approx(0.325).epsilon(1e-14));
  // Jnr: 0.03 / 100 and 0.03 / 100.
  CHECK(r.at(100).Jnr_1_Pa == Approx(3e-4).epsilon(1e-14));
  CHECK(r.at(100).Jnr_1_kPa() == Approx(0.3).epsilon(1e-14));
  // 3200 Pa: R = 0.2 and 0.25; Jnr = 0.8 / 3200 and 0.9 / 3200.
  CHECK(r.at(3200).R_fraction == Approx(0.225).epsilon(1e-14));
  CHECK(r.at(3200).Jnr_1_Pa == Approx(0.85 / 3200).epsilon(1e-14));
  CHECK(r.R_diff_fraction == Approx((0.325 - 0.225) / 0.325).epsilon(1e-14));
  CHECK(r.Jnr_diff_fraction == Approx((0.85 / 3200 - 3e-4) / 3e-4).epsilon(1e-13));
  CHECK_THROWS_WITH(r.at(1600), Catch::Contains("1600"));
  c.pop_back();
  CHECK_THROWS_WITH(evaluate_mscr(p, c), Catch::Contains("4 cycles given, the protocol has 5"));
}

TEST_CASE("MSCR protocol validation names the field and the rule") {
  MscrProtocol p;
  p.stresses_Pa = {100.0, -3.0};
  CHECK_THROWS_WITH(p.validate(), Catch::Contains("stresses_Pa[1] = -3"));
  p = MscrProtocol{};
  p.cycles = 0;
  CHECK_THROWS_WITH(p.validate(), Catch::Contains("cycles = 0 must be >= 1"));
  p = MscrProtocol{};
  p.creep_s = 0.0;
  CHECK_THROWS_WITH(p.validate(), Catch::Contains("creep_s"));
  p = MscrProtocol{};
  p.conditioning_cycles = -1;
  CHECK_THROWS_WITH(p.validate(), Catch::Contains("conditioning_cycles = -1"));
  FlowMemoryLaw law = burgers_law(-2.0);
  CHECK_THROWS_WITH(law.validate(), Catch::Contains("memory_strain = -2"));
}

TEST_CASE("Linear MSCR prediction equals the closed-form Burgers superposition") {
  // Both sides are exact formulas evaluated in double precision: they differ by round-off in
  // sums of at most 2 x 30 terms of size ~ the accumulated strain, i.e. ~1e-14 relative; 1e-10
  // leaves room and would still catch any wrong term (one missing pulse changes e10 by ~1 %).
  MscrProtocol p;
  p.conditioning_cycles = 10;  // T 350-14: 10 + 10 + 10 cycles
  const MscrResult r = predict_mscr(burgers_law(), p);
  REQUIRE(r.cycles.size() == 30u);
  double R[2] = {0, 0}, J[2] = {0, 0};
  for (int k = 10; k < 30; ++k) {
    const double tk = 10.0 * k, s = k < 20 ? 100.0 : 3200.0;
    const double e0 = hand_strain(p, tk), ec = hand_strain(p, tk + 1.0),
                 er = hand_strain(p, tk + 10.0);
    CHECK(r.cycles[k].e0 == Approx(e0).epsilon(1e-10).margin(1e-300));
    CHECK(r.cycles[k].ec == Approx(ec).epsilon(1e-10));
    CHECK(r.cycles[k].er == Approx(er).epsilon(1e-10));
    R[k >= 20] += ((ec - e0) - (er - e0)) / (ec - e0) / 10.0;
    J[k >= 20] += (er - e0) / s / 10.0;
  }
  CHECK(r.at(100).R_fraction == Approx(R[0]).epsilon(1e-10));
  CHECK(r.at(3200).R_fraction == Approx(R[1]).epsilon(1e-10));
  CHECK(r.at(100).Jnr_1_Pa == Approx(J[0]).epsilon(1e-10));
  CHECK(r.at(3200).Jnr_1_Pa == Approx(J[1]).epsilon(1e-10));
  // A linear law: no stress dependence beyond the history of the earlier cycles (the Kelvin
  // element recovers within 9 s to e^{-9 E1/C1} = 1.7e-10, so the cycles are alike to ~1e-9).
  CHECK(r.Jnr_diff_fraction == Approx(0.0).margin(1e-8));
  CHECK(r.R_diff_fraction == Approx(0.0).margin(1e-8));
  // Jnr of a Burgers law with full recovery of the Kelvin element: creep_s / C_m.
  CHECK(r.at(100).Jnr_1_Pa == Approx(1.0 / kCm).epsilon(1e-8));
}

TEST_CASE("The flow-memory law's state path reproduces the linear superposition") {
  // gamma_c = 1e12: the memory rate is 1e-12 of the flow rate, so the state path is the linear
  // law to ~1e-11 relative; this checks the exact element advance against the closed form J(t)
  // on a 9-element GK law spanning tau = 1e-4..1e4 s, at every cycle strain and on a curve.
  std::vector<KelvinElement> k;
  for (int i = 0; i < 9; ++i) {
    const double tau = std::pow(10.0, -4.0 + i), E = 1e6 * std::pow(10.0, -0.5 * i);
    k.push_back({E, E * tau});
  }
  const GKModel gk = GKModel::generalized_kelvin(1e8, 4e3, k);
  MscrProtocol p;
  const MscrResult lin = predict_mscr(FlowMemoryLaw{gk, std::nullopt, std::nullopt}, p);
  const MscrResult state = predict_mscr(FlowMemoryLaw{gk, 1e12, std::nullopt}, p);
  for (std::size_t c = 0; c < lin.cycles.size(); ++c) {
    CHECK(state.cycles[c].ec == Approx(lin.cycles[c].ec).epsilon(1e-9));
    CHECK(state.cycles[c].er == Approx(lin.cycles[c].er).epsilon(1e-9));
  }
  std::vector<double> t;
  for (double x = 0.0; x <= 200.0; x += 0.25) t.push_back(x);
  const auto a = mscr_strain_curve(FlowMemoryLaw{gk, std::nullopt, std::nullopt}, p, t);
  const auto b = mscr_strain_curve(FlowMemoryLaw{gk, 1e12, std::nullopt}, p, t);
  CHECK(a.front() == 0.0);
  CHECK(b.front() == 0.0);
  for (std::size_t i = 1; i < t.size(); ++i) CHECK(b[i] == Approx(a[i]).epsilon(1e-9));
  // Left limits at the end of creep: the curve at t = 1 s equals the cycle's ec.
  CHECK(a[4] == Approx(lin.cycles[0].ec).epsilon(1e-14));
  CHECK_THROWS_WITH(mscr_strain_curve(FlowMemoryLaw{gk, std::nullopt, std::nullopt}, p, {1.0, 0.5}),
                    Catch::Contains("must increase"));
}

TEST_CASE("The flow-memory law is linear at small stress and loses recovery at large stress") {
  const FlowMemoryLaw law = burgers_law(2.0);
  MscrProtocol p;
  const MscrResult r = predict_mscr(law, p);
  const MscrResult lin = predict_mscr(burgers_law(), p);
  // Flow strain per 3200 Pa cycle: 3200 / 5e3 = 0.64 of gamma_c = 2: a clear loss of recovery,
  // turned into non-recoverable strain.
  CHECK(r.at(3200).R_fraction < 0.9 * lin.at(3200).R_fraction);
  CHECK(r.at(3200).Jnr_1_Pa > 1.02 * lin.at(3200).Jnr_1_Pa);
  CHECK(r.Jnr_diff_fraction > 0.02);
  CHECK(r.R_diff_fraction > 0.05);
  // The departure from the linear law is of first order in the stress (rate r ~ stress): at
  // stresses s and 2 s (both small) the R departures differ by a factor 2 to O(s).
  MscrProtocol one;
  one.stresses_Pa = {10.0};
  MscrProtocol two = one;
  two.stresses_Pa = {20.0};
  const double d1 = predict_mscr(burgers_law(), one).per_stress[0].R_fraction -
                    predict_mscr(law, one).per_stress[0].R_fraction;
  const double d2 = predict_mscr(burgers_law(), two).per_stress[0].R_fraction -
                    predict_mscr(law, two).per_stress[0].R_fraction;
  REQUIRE(d1 > 0.0);
  CHECK(d2 / d1 == Approx(2.0).epsilon(0.02));
}

TEST_CASE("Sub-stepped stress history converges to the exact solution at second order") {
  // A load pulse raised linearly over 0.1 s, held to 1 s: the exponential midpoint rule against
  // the exact piecewise solution of a very fine sub-stepping (the law has no closed form under a
  // moving stress). Order measured from the errors at n, 2n, 4n steps.
  const FlowMemoryLaw law = burgers_law(0.5);
  const auto sigma = [](double t) { return 3200.0 * std::min(1.0, t / 0.1); };
  const auto run = [&](int n) {
    FlowMemoryState s = FlowMemoryState::at_rest(law);
    advance_stress_history(law, s, sigma, 0.0, 0.1, n);
    advance_constant_stress(law, s, 3200.0, 0.9);
    return flow_memory_strain(law, s, 3200.0);
  };
  const double ref = run(20000);
  const double e1 = std::abs(run(20) - ref), e2 = std::abs(run(40) - ref),
               e3 = std::abs(run(80) - ref);
  const double order1 = std::log2(e1 / e2), order2 = std::log2(e2 / e3);
  CHECK(order1 == Approx(2.0).margin(0.2));
  CHECK(order2 == Approx(2.0).margin(0.2));
}

TEST_CASE("The creep-recovery flow viscosity is what one cycle leaves unrecovered") {
  const double tc = 1.0, tr = 9.0;
  // Maxwell: everything but the spring stays, eta_cr = C_m (the sum is one term: exact).
  CHECK(creep_recovery_flow_viscosity(GKModel::maxwell(kEm, kCm), tc, tr) ==
        Approx(kCm).epsilon(1e-14));
  // Burgers: tc / (J(tc + tr) - J(tr)) from the hand-written closed form; the difference of two
  // compliances of size J(10) loses J(10) / (J(10) - J(9)) ~ 10 ulps, hence 1e-13.
  const double hand = tc / (burgers_J(tc + tr) - burgers_J(tr));
  CHECK(creep_recovery_flow_viscosity(GKModel::burgers(kEm, kCm, kE1, kC1), tc, tr) ==
        Approx(hand).epsilon(1e-13));
  // A solid flows only by what its slow elements do not give back: finite and above a Burgers
  // with the same elements and a dashpot.
  const GKModel solid = GKModel::solid(kEm, {{kE1, kC1}, {1e3, 1e7}});
  const double solid_eta = creep_recovery_flow_viscosity(solid, tc, tr);
  CHECK(std::isfinite(solid_eta));
  CHECK(solid_eta > 0.0);
  CHECK_FALSE(memory_strain_from_cycle_constant(solid, 2.0, tc, tr).has_value());
  CHECK_THROWS_WITH(creep_recovery_flow_viscosity(solid, 0.0, tr),
                    Catch::Contains("creep_s = 0") && Catch::Contains("positive"));
  CHECK_THROWS_WITH(memory_strain_from_cycle_constant(solid, -1.0, tc, tr),
                    Catch::Contains("gamma_cr = -1"));
}

TEST_CASE("Memory loss counted in creep-recovery flow does not depend on which element flows") {
  // Law A flows through its free dashpot C_f. Law B carries the same flow in a Kelvin element
  // far slower than the test (tau 1e5 s, C = C_f; creep at sigma / C_f within 1e-3 over the
  // 200 s of the protocol) and has a free dashpot 1e3 times stiffer: fitted to data that end
  // within tau, both look alike. With gamma_c from the cycle constant the two lose memory at
  // the same rate; with the constant taken as gamma_c itself, B hardly loses any.
  const double Cf = kCm, gamma_cr = 1.5;
  const GKModel A = GKModel::burgers(kEm, Cf, kE1, kC1);
  const GKModel B(kEm, 1e3 * Cf, {{kE1, kC1}, {Cf / 1e5, Cf}});
  const MscrProtocol p;
  const auto with = [&](const GKModel& m, double g) { return FlowMemoryLaw{m, g, {}}; };
  const MscrResult a =
      predict_mscr(with(A, *memory_strain_from_cycle_constant(A, gamma_cr, 1.0, 9.0)), p);
  const MscrResult b =
      predict_mscr(with(B, *memory_strain_from_cycle_constant(B, gamma_cr, 1.0, 9.0)), p);
  const MscrResult b_raw = predict_mscr(with(B, gamma_cr), p);
  REQUIRE(a.Jnr_diff_fraction > 0.05);  // the memory acts at 3.2 kPa
  INFO("A: Jnr_diff " << a.Jnr_diff_fraction << " R_diff " << a.R_diff_fraction
                      << "; B: " << b.Jnr_diff_fraction << ", " << b.R_diff_fraction << "; B raw "
                      << b_raw.Jnr_diff_fraction);
  // The laws differ by the slow element's spring and the stiff dashpot (2e-3 and 1e-3 of the
  // flow over the protocol) and by the slow element losing its memory too (its stored strain is
  // the flow, so its "recovery" becomes permanent): measured 0.4 % and 0.6 %, bound 2 %.
  CHECK(b.Jnr_diff_fraction == Approx(a.Jnr_diff_fraction).epsilon(0.02));
  CHECK(b.R_diff_fraction == Approx(a.R_diff_fraction).epsilon(0.02));
  CHECK(b_raw.Jnr_diff_fraction < 0.01 * a.Jnr_diff_fraction);
}
