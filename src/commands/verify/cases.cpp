// The physics checks of `vedem verify` (cases.hpp).
#include "commands/verify/cases.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "vedem/contact/gk_chain.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/jacobian_check.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/experiment/ramp_convolution.hpp"
#include "vedem/experiment/reference_cases.hpp"
#include "vedem/integrate/cvode_integrator.hpp"
#include "vedem/integrate/explicit_integrator.hpp"
#include "vedem/rheology/prony.hpp"
#include "vedem/run/integrator_factory.hpp"

namespace vedem::verify_cases {

namespace {

std::vector<double> log_grid(double lo, double hi, int per_decade) {
  std::vector<double> v;
  const int n = static_cast<int>(std::lround(std::log10(hi / lo) * per_decade));
  for (int k = 0; k <= n; ++k)
    v.push_back(lo * std::pow(10.0, static_cast<double>(k) / per_decade));
  return v;
}

// A Burgers set of the size a fit to a mastic near 30 C gives (glassy 3e8 Pa, Maxwell time 0.033 s,
// retardation time 1 s): the creep case's law.
GKModel mastic_burgers() { return GKModel::burgers(3e8, 1e7, 1e6, 1e6); }

}  // namespace

double prony_case() {
  const GKModel m = m0_30C();
  const PronySeries p = to_prony(m);
  double worst = 0.0;
  for (double w : log_grid(1e-6, 1e6, 4))
    worst = std::max(worst, std::abs(p.modulus(w) / m.modulus(w) - 1.0));
  return worst;
}

double contact_creep_case() {
  const GKChain chain = GKChain::from_macro(m0_30C(), 1e-8, 4e-4, 1.9);
  const GKModel law = chain.as_model();  // contact level: J in m/N
  const double F = 1e-3;                 // N
  std::vector<double> z(chain.internal_count(), 0.0);
  double t = 0.0, worst = 0.0;
  for (double tk : log_grid(1e-4, 1e4, 10)) {
    chain.advance(F, F, chain.step_coefficients(tk - t), z.data());
    t = tk;
    const double u = chain.displacement(F, z.data());
    worst = std::max(worst, std::abs(u / (F * law.creep_compliance(t)) - 1.0));
  }
  return worst;
}

double jacobian_case() {
  const DemSystem sys(small_cubic(1.2e-3, 1.2e-3), uniform_bonds(m0_30C()), SystemOptions{});
  const std::int64_t n = sys.state_size();
  std::vector<double> y(n);
  for (std::int64_t i = 0; i < n; ++i) y[i] = 1e-7 * std::sin(0.7 * static_cast<double>(i) + 0.3);
  const CscMatrix& J = sys.jacobian();
  // The one checker (core/jacobian_check.hpp): each entry's error relative to its row's largest
  // analytic entry. The RHS is linear, so the step only sets the round-off: h = 1e-9 on states of
  // size 1e-7.
  JacobianCheckOptions o;
  o.scale = 1e-7;
  o.relative_step = 1e-2;
  const JacobianFunction f = [&sys](const std::vector<double>& x, std::vector<double>& out) {
    sys.rhs(x.data(), 0.0, out.data());
  };
  return check_jacobian_csc(f, y, n, J.col_ptr, J.row_ind, J.values, o).max_error;
}

// Identity: worst phase difference [deg]; the worst modulus-ratio change goes to *ratio_change.
double identity_case(double* ratio_change) {
  const GKModel law = m0_30C();
  const DemSystem sys(small_cubic(), uniform_bonds(law), SystemOptions{});
  double r0 = 0.0, worst_phase = 0.0;
  *ratio_change = 0.0;
  for (double f : log_grid(1e-4, 1e4, 1)) {
    const FrequencyPoint p = frequency_point_exact(sys, f, /*inertia=*/false);
    const double w = omega_from_hz(f), r = p.modulus_Pa / law.modulus_abs_Pa(w);
    if (r0 == 0.0) r0 = r;
    *ratio_change = std::max(*ratio_change, std::abs(r / r0 - 1.0));
    worst_phase = std::max(worst_phase, std::abs(p.phase_deg - law.phase_deg(w)));
  }
  return worst_phase;
}

// CVODE DSR point: phase error [deg]; the |G*| relative error goes to *modulus_error.
double cvode_dsr_case(double* modulus_error) {
  SystemOptions so;
  so.mass_scale = 1e4;  // inertial modes 100x above the drive: the stiff regime, at small cost
  const DemSystem sys(small_cubic(2.4e-3, 1.2e-3), uniform_bonds(m0_30C()), so);
  const double f = 10.0;
  DynamicTestOptions opt;
  CvodeOptions base;
  base.rtol = 1e-6;
  base.linear_solver = LinearSolver::condensed;
  const FrequencyPoint exact = frequency_point_exact(sys, f, true);
  const FrequencyPoint p = frequency_point_time(
      sys, f, opt, cvode_factory(scales_for_plate_test(sys, opt.strain, base)));
  *modulus_error = std::abs(p.modulus_Pa / exact.modulus_Pa - 1.0);
  return std::abs(p.phase_deg - exact.phase_deg);
}

double creep_case() {
  const GKModel law = mastic_burgers();
  const Specimen spec = small_cubic(2.4e-3, 2e-3);
  const DemSystem prescribed(spec, uniform_bonds(law), SystemOptions{});
  const double c = frequency_point_exact(prescribed, 1.0, false).modulus_Pa /
                   law.modulus_abs_Pa(omega_from_hz(1.0));
  SystemOptions lo;
  lo.drive = PlateDrive::loaded;
  const DemSystem loaded(spec, uniform_bonds(law), lo);
  CreepOptions opt;
  opt.stress_Pa = 1e3;
  opt.ramp_s = 1e-3;
  opt.output_times_s = log_grid(1e-3, 1e4, 2);
  CvodeOptions base;
  base.rtol = 1e-6;
  base.max_order = 2;  // A-stable: the lightly damped plate mode sits near the imaginary axis
  const auto h = creep_test(loaded, opt,
                            cvode_factory(scales_for_plate_test(
                                loaded, opt.stress_Pa / (c * law.glassy_modulus_Pa()), base)));
  double worst = 0.0;
  for (const auto& p : h) {
    const double expected =
        ramp_convolution([&](double s) { return law.creep_compliance(s); }, p.t_s, opt.ramp_s) / c;
    worst = std::max(worst, std::abs(p.value / expected - 1.0));
  }
  return worst;
}

// CVODE relaxation of the Burgers assembly (prescribed plate) vs c G_ramp(t), G the exact Prony
// relaxation modulus: max relative error where G(t) >= 1e-3 G(0) (below that the absolute error,
// ~1e-8 G(0), dominates the relative one).
double relaxation_case() {
  const GKModel law = mastic_burgers();
  const DemSystem sys(small_cubic(2.4e-3, 2e-3), uniform_bonds(law), SystemOptions{});
  const double c =
      frequency_point_exact(sys, 1.0, false).modulus_Pa / law.modulus_abs_Pa(omega_from_hz(1.0));
  const PronySeries G = to_prony(law);
  RelaxationOptions opt;
  opt.ramp_s = 1e-3;
  opt.output_times_s = log_grid(1e-3, 1e2, 4);
  CvodeOptions base;
  base.rtol = 1e-6;
  base.max_order = 2;
  const auto h =
      relaxation_test(sys, opt, cvode_factory(scales_for_plate_test(sys, opt.strain, base)));
  double worst = 0.0;
  for (const auto& p : h) {
    const double expected =
        c *
        ramp_convolution([&](double s) { return G.relaxation_modulus_Pa(s); }, p.t_s, opt.ramp_s);
    if (expected >= 1e-3 * c * G.glassy_modulus_Pa())
      worst = std::max(worst, std::abs(p.value / expected - 1.0));
  }
  return worst;
}

// Measured order of the explicit phase error between safety 0.8, 0.4 and 0.2 (of the two
// successive orders, the one further from 2).
double explicit_order_case() {
  SystemOptions so;
  so.mass_scale = 1e6;  // a step, and so an error, large enough to measure above the reading floor
  const DemSystem sys(small_cubic(2.4e-3, 1.2e-3), uniform_bonds(m0_30C()), so);
  const double f = 10.0;
  const FrequencyPoint exact = frequency_point_exact(sys, f, true);
  std::vector<double> err, steps;
  for (double safety : {0.8, 0.4, 0.2}) {
    ExplicitOptions eo;
    eo.safety = safety;
    const FrequencyPoint p =
        frequency_point_time(sys, f, DynamicTestOptions{}, explicit_factory(eo));
    err.push_back(std::abs(p.phase_deg - exact.phase_deg));
    steps.push_back(static_cast<double>(p.summary.steps));
  }
  // The step lands on every output time (h = interval / ceil(interval / dt)), so the step ratio
  // is read from the step counts rather than assumed to be 2.
  auto order = [&](int i) {
    return std::log(err[i] / err[i + 1]) / std::log(steps[i + 1] / steps[i]);
  };
  const double o1 = order(0), o2 = order(1);
  return std::abs(o1 - 2.0) > std::abs(o2 - 2.0) ? o1 : o2;  // the one further from 2
}

}  // namespace vedem::verify_cases
