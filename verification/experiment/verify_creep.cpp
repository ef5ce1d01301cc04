// Verification: creep and relaxation of the bonded assembly against the closed-form laws.
// Every contact carries the same Burgers law (E_m 3e8 Pa, C_m 1e7 Pa s, Kelvin 1e6 Pa / 1e6 Pa s),
// the plates are rigidly bonded, so by the identity (docs/DESIGN.md section 1) the quasi-static
// assembly is the macroscopic law times one real geometric constant c = |G*|_DEM / |G*|_macro (read
// from the frequency-domain solution with inertia off, and checked to be frequency independent).
// Then
//   creep (loaded top plate, stress tau0 r(t)):     J_DEM(t) = J_ramp(t) / c,
//   relaxation (prescribed plate, strain e0 r(t)):  G_DEM(t) = c G_ramp(t),
// with the smooth load ramp r(t) of plate_tests.hpp taken into account exactly:
// X_ramp(t) = int_0^T_r X(t - s) r'(s) ds for t >= T_r, r'(s) = 140 x^3 (1 - x)^3 / T_r, x = s /
// T_r, by 24-point Gauss-Legendre quadrature (exact for the polynomial and linear parts, < 1e-14
// for the exponentials). J is the closed form of gk_model.hpp, G the exact Prony interconversion
// (prony.hpp). Set-up choices, measured on this case:
//  - T_r = 1e-3 s, so the outputs 1e-3 .. 1e4 s all follow the ramp. The loaded plate (the top
//  layer
//    on the specimen's torsional spring) rings near 44 kHz with a loss tangent ~1e-4; a ramp of
//    1e-4 s (4 periods) leaves ringing well above rtol, which CVODE then resolves (1e4 steps of
//    5e-8 s by t = 1 ms, minutes per run); over 1e-3 s the residual is ~840 / (w T_r)^4 ~ 1e-7.
//  - BDF order <= 2 (A-stable). With order 5 the steps collapse right after the ramp (17,000 steps
//    of 4e-8 s by 2 ms, stability limit detection on): the lightly damped inertial modes sit in the
//    unstable region of BDF3-5 near the imaginary axis (docs/DESIGN.md section 2). rtol 1e-6.
//  - A 2.4 mm wide five-layer cubic specimen (105 particles, 63 free, 1838 states), a quarter of
//    small_cubic()'s states; the identity does not care about the size.
//   expected: |J_DEM / (J_ramp / c) - 1| <= 5e-3 at 29 log-spaced times 1e-3 .. 1e4 s, torsion and
//   axial (the bound; J grows 2000-fold over the range); relaxation within 5e-3 wherever
//   G(t) >= 1e-3 G(0) (17 of the times, to 0.03 s), and within 1e-6 G(0) absolutely after that; c
//   constant to 1e-7 over 1e-3 .. 1e3 Hz. Ignoring the ramp (J(t) for J_ramp(t)) or a 1 % error in
//   c must break the bound.
//   Measured: creep max error 6.6e-6 (torsion, c = 0.2215) and 5.7e-6 (axial, c = 1.385), ~2000
//   steps, 1.6 s each; without the ramp correction 0.12; relaxation max 2.4e-4 (torsion) and
//   3.3e-4 (axial) at 0.018 s, where G has fallen to ~2e-3 G(0), tail |error| <= 6e-9 G(0), 1.2-1.5
//   s each; c constant to 2e-15 and the phase to 4e-14 deg. Creep and recovery (load held 10 s,
//   then removed with the same ramp; torsion): expected [J_ramp(t) - J_ramp(t - 10 s)] / c within
//   5e-3, ending at the permanent set 10 s / (c C_m). Measured: max error 6.6e-6, final value equal
//   to the permanent set to 1e-6; 7638 steps.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "cases.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/experiment/ramp_convolution.hpp"
#include "vedem/integrate/cvode_integrator.hpp"
#include "vedem/rheology/prony.hpp"

using namespace vedem;
using namespace vedem::verification;

namespace {

// A Burgers set of the size a fit to a mastic near 30 C gives (glassy 3e8 Pa, Maxwell time 0.033 s,
// retardation time 1 s).
GKModel mastic_burgers() { return GKModel::burgers(3e8, 1e7, 1e6, 1e6); }

// int_0^T X(t - s) r'(s) ds for t >= T, r the ramp of plate_tests.hpp
// (experiment/ramp_convolution.hpp).
template <class F>
double ramped(const F& X, double t, double T) {
  return ramp_convolution(X, t, T);
}

// Five layers as small_cubic() but 2.4 mm across (105 particles, 63 free): a quarter of the states.
Specimen specimen() { return small_cubic(2.4e-3, 2e-3); }

std::vector<double> log_times(double t0, double t1, int per_decade) {
  std::vector<double> t;
  const int n = static_cast<int>(std::lround(std::log10(t1 / t0) * per_decade));
  for (int k = 0; k <= n; ++k)
    t.push_back(t0 * std::pow(10.0, static_cast<double>(k) / per_decade));
  return t;
}

// The geometric constant of a prescribed-plate system, and how much it moves over 1e-3 .. 1e3 Hz.
double geometric_constant(const DemSystem& sys, const GKModel& law, double* spread,
                          double* phase_diff) {
  double c0 = 0.0;
  *spread = 0.0;
  *phase_diff = 0.0;
  for (double lf = -3.0; lf <= 3.0001; lf += 1.0) {
    const double f = std::pow(10.0, lf), w = omega_from_hz(f);
    const auto p = frequency_point_exact(sys, f, /*inertia=*/false);
    const double c = p.modulus_Pa / law.modulus_abs_Pa(w);
    if (c0 == 0.0) c0 = c;
    *spread = std::max(*spread, std::abs(c / c0 - 1.0));
    *phase_diff = std::max(*phase_diff, std::abs(p.phase_deg - law.phase_deg(w)));
  }
  return c0;
}

// Creep of the loaded system with CVODE (rtol 1e-6, BDF order <= 2, see above), tolerance scales
// from the elastic strain tau0 / (c E_m).
std::vector<HistoryPoint> run_creep(const DemSystem& loaded, const GKModel& law, double c,
                                    const CreepOptions& opt, IntegratorSummary* sum) {
  CvodeOptions base;
  base.rtol = 1e-6;
  base.max_order = 2;
  const CvodeOptions o =
      scales_for_plate_test(loaded, opt.stress_Pa / (c * law.glassy_modulus_Pa()), base);
  auto h = creep_test(loaded, opt, cvode_factory(o), sum);
  REQUIRE(h.size() == opt.output_times_s.size());
  return h;
}

}  // namespace

TEST_CASE("the ramp convolution quadrature is exact for the closed-form parts") {
  // int_0^T r'(s) ds = 1 and int_0^T (t - s) r'(s) ds = t - T / 2 (the ramp's mean delay is T / 2).
  const double T = 1e-4, t = 3e-4;
  CHECK(ramped([](double) { return 1.0; }, t, T) == Approx(1.0).epsilon(1e-14));
  CHECK(ramped([](double s) { return s; }, t, T) == Approx(t - 0.5 * T).epsilon(1e-14));
  // exp(-s/tau) against the closed form of int_0^1 140 u^3 (1-u)^3 exp(a u) du by a fine midpoint
  // sum.
  const double tau = 2e-5;
  double ref = 0.0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const double u = (k + 0.5) / n;
    ref += 140.0 * u * u * u * (1 - u) * (1 - u) * (1 - u) * std::exp(-(t - u * T) / tau) / n;
  }
  CHECK(ramped([&](double s) { return std::exp(-s / tau); }, t, T) == Approx(ref).epsilon(1e-8));
}

TEST_CASE(
    "creep of the Burgers assembly equals the closed-form creep over the geometric constant") {
  const GKModel law = mastic_burgers();
  const double Tr = 1e-3, tau0 = 1e3;
  const auto times = log_times(1e-3, 1e4, 4);
  for (auto mode : {PlateMode::torsion, PlateMode::axial}) {
    const char* name = mode == PlateMode::torsion ? "torsion" : "axial";
    SystemOptions po;
    po.mode = mode;
    const DemSystem prescribed(specimen(), uniform(law), po);
    double spread = 0.0, dphase = 0.0;
    const double c = geometric_constant(prescribed, law, &spread, &dphase);
    INFO(name << ": geometric constant " << c << ", spread " << spread << ", phase difference "
              << dphase);
    CHECK(spread <= 1e-7);
    CHECK(dphase <= 1e-5);

    SystemOptions lo = po;
    lo.drive = PlateDrive::loaded;
    const DemSystem loaded(specimen(), uniform(law), lo);
    CreepOptions opt;
    opt.stress_Pa = tau0;
    opt.ramp_s = Tr;
    opt.output_times_s = times;
    IntegratorSummary sum;
    const auto h = run_creep(loaded, law, c, opt, &sum);
    double worst = 0.0, t_worst = 0.0;
    for (const auto& p : h) {
      const double expected =
          ramped([&](double s) { return law.creep_compliance(s); }, p.t_s, Tr) / c;
      const double e = std::abs(p.value / expected - 1.0);
      if (e > worst) {
        worst = e;
        t_worst = p.t_s;
      }
    }
    INFO(name << " creep: max relative error " << worst << " at t = " << t_worst << " s; "
              << sum.one_line());
    CHECK(worst <= 5e-3);
    // The check can fail: the same history against J without the ramp correction, or with a 1 %
    // different constant, is off by more than the bound somewhere.
    double worst_c = 0.0, worst_noramp = 0.0;
    for (const auto& p : h) {
      const double expected =
          ramped([&](double s) { return law.creep_compliance(s); }, p.t_s, Tr) / (1.01 * c);
      worst_c = std::max(worst_c, std::abs(p.value / expected - 1.0));
      worst_noramp =
          std::max(worst_noramp, std::abs(p.value / (law.creep_compliance(p.t_s) / c) - 1.0));
    }
    INFO("with c 1 % off: " << worst_c << "; without the ramp correction: " << worst_noramp);
    CHECK(worst_c > 5e-3);
    CHECK(worst_noramp > 5e-3);
    WARN(name << " creep: c = " << c << ", max |J_DEM / J_expected - 1| = " << worst << " at "
              << t_worst << " s (without the ramp correction " << worst_noramp << "); "
              << sum.one_line());
  }
}

TEST_CASE(
    "creep and recovery of the Burgers assembly: strain after unloading equals the closed form") {
  // Load held from 0 to t_u = 10 s, then removed with the same ramp. Expected strain per held
  // stress: [J_ramp(t) - J_ramp(t - t_u)] / c; long after unloading it tends to the permanent set
  // t_u / (c C_m) of the free dashpot (the Kelvin part recovers with its retardation time, 1 s).
  const GKModel law = mastic_burgers();
  const double Tr = 1e-3, tau0 = 1e3, tu = 10.0;
  std::vector<double> times = log_times(1e-3, 1.0, 2);
  for (double dt : log_times(2e-3, 1e3, 4)) times.push_back(tu + dt);
  SystemOptions po;
  const DemSystem prescribed(specimen(), uniform(law), po);
  double spread = 0.0, dphase = 0.0;
  const double c = geometric_constant(prescribed, law, &spread, &dphase);
  SystemOptions lo = po;
  lo.drive = PlateDrive::loaded;
  const DemSystem loaded(specimen(), uniform(law), lo);
  CreepOptions opt;
  opt.stress_Pa = tau0;
  opt.ramp_s = Tr;
  opt.unload_at_s = tu;
  opt.output_times_s = times;
  IntegratorSummary sum;
  const auto h = run_creep(loaded, law, c, opt, &sum);
  const auto J = [&](double s) { return s > 0.0 ? law.creep_compliance(s) : 0.0; };
  double worst = 0.0, t_worst = 0.0;
  for (const auto& p : h) {
    double expected = ramped(J, p.t_s, Tr);
    if (p.t_s > tu) expected -= ramped(J, p.t_s - tu, Tr);
    expected /= c;
    const double e = std::abs(p.value / expected - 1.0);
    if (e > worst) {
      worst = e;
      t_worst = p.t_s;
    }
  }
  // After unloading the stress is zero and the strain falls to the permanent set.
  CHECK(h.back().stress_Pa == 0.0);
  const double permanent = tu / (c * *law.free_dashpot());
  CHECK(h.back().value == Approx(permanent).epsilon(5e-3));
  INFO("recovery: max relative error " << worst << " at t = " << t_worst << " s; "
                                       << sum.one_line());
  CHECK(worst <= 5e-3);
  WARN("creep and recovery: max |strain / expected - 1| = "
       << worst << " at " << t_worst << " s, final " << h.back().value << " vs permanent set "
       << permanent << "; " << sum.one_line());
}

TEST_CASE(
    "relaxation of the Burgers assembly equals the exact relaxation modulus times the constant") {
  const GKModel law = mastic_burgers();
  const PronySeries G = to_prony(law);
  const double Tr = 1e-3, strain = 5e-5;
  const auto times = log_times(1e-3, 1e4, 4);
  for (auto mode : {PlateMode::torsion, PlateMode::axial}) {
    const char* name = mode == PlateMode::torsion ? "torsion" : "axial";
    SystemOptions po;
    po.mode = mode;
    const DemSystem sys(specimen(), uniform(law), po);
    double spread = 0.0, dphase = 0.0;
    const double c = geometric_constant(sys, law, &spread, &dphase);
    RelaxationOptions opt;
    opt.strain = strain;
    opt.ramp_s = Tr;
    opt.output_times_s = times;
    CvodeOptions base;
    base.rtol = 1e-6;
    base.max_order = 2;
    const CvodeOptions o = scales_for_plate_test(sys, strain, base);
    IntegratorSummary sum;
    const auto h = relaxation_test(sys, opt, cvode_factory(o), &sum);
    REQUIRE(h.size() == times.size());
    const double G0 = c * G.glassy_modulus_Pa();
    double worst_rel = 0.0, worst_abs = 0.0, t_rel = 0.0;
    int compared = 0;
    for (const auto& p : h) {
      const double expected =
          c * ramped([&](double s) { return G.relaxation_modulus_Pa(s); }, p.t_s, Tr);
      if (expected >= 1e-3 * G0) {
        ++compared;
        const double e = std::abs(p.value / expected - 1.0);
        if (e > worst_rel) {
          worst_rel = e;
          t_rel = p.t_s;
        }
      } else {
        worst_abs = std::max(worst_abs, std::abs(p.value - expected) / G0);
      }
    }
    INFO(name << " relaxation: c = " << c << ", " << compared
              << " points with G >= 1e-3 G(0): max relative error " << worst_rel << " at " << t_rel
              << " s; later max |error| / G(0) " << worst_abs << "; " << sum.one_line());
    CHECK(compared >= 12);
    CHECK(worst_rel <= 5e-3);
    CHECK(worst_abs <= 1e-6);
    WARN(name << " relaxation: c = " << c << ", " << compared << " points, max rel error "
              << worst_rel << " at " << t_rel << " s, tail |error|/G(0) " << worst_abs << "; "
              << sum.one_line());
  }
}
