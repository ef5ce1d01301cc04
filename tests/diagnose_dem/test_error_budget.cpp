// The error budget of a DEM diagnosis (diagnose/dem/error_budget.hpp, integration_check.hpp,
// law_run.hpp) on the 148-particle cubic array, each part on a case where its value is known:
// data = the law x 1.02 with the phase + 0.5 deg (model form known exactly), one law in every bond
// with rigid plates and no inertia (DEM homogenisation zero: the identity), the frequency-domain
// integrator (integration zero, signal reading not measured) and CVODE (both measured).
#include <catch2/catch.hpp>
#include <cmath>

#include "dem_cases.hpp"
#include "vedem/diagnose/dem/error_budget.hpp"
#include "vedem/diagnose/dem/integration_check.hpp"
#include "vedem/diagnose/dem/law_run.hpp"

using namespace vedem;
using namespace vedem::diagnose::dem;
using calibrate::ModulusKind;
using Catch::Matchers::Contains;

namespace {

// 16 shear points, 0.1-100 rad/s, of the liquid law x 1.02 in modulus and + 0.5 deg in phase.
std::vector<diagnose::DataPoint> offset_points() {
  return testing::points_of(testing::liquid_law(), ModulusKind::shear, 16, 0.1, 100.0, 1.02, 0.5);
}

DemLawRun quasi_static_run(const Specimen& s, const diagnose::ExtendedModel& m,
                           const std::vector<diagnose::DataPoint>& pts) {
  return dem_law_run(s, SystemOptions{}, 1.0, false, m, pts, ModulusKind::shear, 4);
}

}  // namespace

TEST_CASE(
    "error_budget: model form, DEM homogenisation and total on a known case, the "
    "frequency-domain integrator exact",
    "[diagnose_dem][budget]") {
  const Specimen s = testing::cubic_148();
  const diagnose::ExtendedModel m = testing::one_isotherm(testing::liquid_law());
  const auto pts = offset_points();
  const DemLawRun r = quasi_static_run(s, m, pts);
  CHECK(r.solves == 1 + 4);  // delta, then 4 chosen frequencies of the one isotherm
  Scenario sc;
  sc.integrator.kind = IntegratorKind::frequency;
  const DemIntegrationCheck ic =
      integration_check(sc, s, SystemOptions{}, 1.0, m, r.delta, pts, ModulusKind::shear);
  CHECK(!ic.measured);
  CHECK(ic.integrator == "frequency");
  CHECK_THAT(ic.reason, Contains("exact") && Contains("no time stepping"));
  const ErrorBudget b = error_budget(r, ic);
  // Model form: the law against data 1.02 x the law: |1 - 1/1.02| in every point, 0.5 deg of
  // phase (round-off only, ~1e-15 relative).
  CHECK(b.model_form.n == 16);
  CHECK(b.model_form.Gstar_pct == Approx(100.0 * 0.02 / 1.02).epsilon(1e-12));
  CHECK(b.model_form.max_Gstar_pct == Approx(100.0 * 0.02 / 1.02).epsilon(1e-12));
  CHECK(b.model_form.phase_deg == Approx(0.5).epsilon(1e-9));
  // DEM homogenisation: one law in every bond, rigid plates and a calibrated delta make the
  // quasi-static DEM the law itself (the identity); what is left is the round-off of the sparse
  // solves and of delta (~1e-12 relative, i.e. 1e-10 %; measured 1e-11 % and 3e-14 deg).
  CHECK(b.dem_homogenisation.n == 16);
  CHECK(b.dem_homogenisation.max_Gstar_pct < 1e-8);
  CHECK(b.dem_homogenisation.max_phase_deg < 1e-8);
  // Integration: exact, zero, with the reason; signal reading not measured.
  CHECK(!b.integration_measured);
  CHECK(b.integrator == "frequency");
  CHECK(b.integration_reason == ic.reason);
  CHECK(b.integration.n == 0);
  CHECK(b.integration.Gstar_pct == 0.0);
  CHECK(b.integration.phase_deg == 0.0);
  CHECK(!b.signal_measured);
  CHECK(b.signal_amplitude_pct == 0.0);
  CHECK(b.signal_phase_deg == 0.0);
  // Total: the DEM against the data, within the homogenisation error of the model form (triangle
  // inequality per point).
  CHECK(b.total.n == 16);
  CHECK(std::abs(b.total.Gstar_pct - b.model_form.Gstar_pct) <=
        b.dem_homogenisation.max_Gstar_pct + 1e-12);
  CHECK(std::abs(b.total.phase_deg - b.model_form.phase_deg) <=
        b.dem_homogenisation.max_phase_deg + 1e-12);
}

TEST_CASE("error_budget: CVODE's integration error and signal reading are measured",
          "[diagnose_dem][budget]") {
  const Specimen s = testing::cubic_148();
  const diagnose::ExtendedModel m = testing::one_isotherm(testing::liquid_law());
  const auto pts = offset_points();
  const DemLawRun r = quasi_static_run(s, m, pts);
  Scenario sc;  // [integrator] kind = "cvode", rtol 1e-6, inertia; [test] strain 5e-5, 2 + 3 cycles
  sc.integrator.kind = IntegratorKind::cvode;
  sc.integrator.rtol = 1e-6;
  const DemIntegrationCheck ic =
      integration_check(sc, s, SystemOptions{}, 1.0, m, r.delta, pts, ModulusKind::shear);
  REQUIRE(ic.measured);
  CHECK(ic.integrator == "cvode");
  // The lowest and highest frequency of the reference isotherm.
  REQUIRE(ic.freq_Hz.size() == 2);
  CHECK(ic.freq_Hz[0] == Approx(0.1 / (2 * kPi)).epsilon(1e-12));
  CHECK(ic.freq_Hz[1] == Approx(100.0 / (2 * kPi)).epsilon(1e-12));
  CHECK(ic.error.n == 2);
  // A time-domain point is read once its last two cycles agree to cycle_tolerance = 1e-3
  // (relative amplitude, rad of phase), so it is not trusted beyond 0.1 % and 0.057 deg. CVODE
  // at rtol 1e-6 lands far inside (measured 1.2e-3 % and 2.6e-3 deg).
  CHECK(ic.error.max_Gstar_pct < 0.1);
  CHECK(ic.error.max_phase_deg < 1e-3 * kDegPerRad);
  CHECK(ic.max_cycle_amplitude_change <= 1e-3);
  const ErrorBudget b = error_budget(r, ic);
  CHECK(b.integration_measured);
  CHECK(b.integrator == "cvode");
  CHECK(b.integration.n == 2);
  CHECK(b.integration.Gstar_pct == ic.error.Gstar_pct);
  CHECK(b.integration.phase_deg == ic.error.phase_deg);
  CHECK(b.signal_measured);
  CHECK(b.signal_amplitude_pct == 100.0 * ic.max_cycle_amplitude_change);
  CHECK(b.signal_phase_deg == ic.max_cycle_phase_change_deg);
  CHECK(b.model_form.Gstar_pct == r.model_form.Gstar_pct);
  CHECK(b.total.Gstar_pct == r.dem_vs_data.Gstar_pct);
}

TEST_CASE("integration_check: no points on the reference isotherm, nothing measured",
          "[diagnose_dem][budget]") {
  const Specimen s = testing::cubic_148();
  diagnose::ExtendedModel m = testing::one_isotherm(testing::liquid_law());
  m.T_C = {28.0, 46.0};
  m.log10_aT = {1.0, 0.0};
  m.log10_bT = {0.0, 0.0};
  m.ref_group = 1;
  auto pts = offset_points();
  for (auto& p : pts) p.group = 0;  // all at 28 C
  Scenario sc;
  sc.integrator.kind = IntegratorKind::cvode;
  const DemIntegrationCheck ic =
      integration_check(sc, s, SystemOptions{}, 1.0, m, 1.0, pts, ModulusKind::shear);
  CHECK(!ic.measured);
  CHECK(ic.integrator == "cvode");
  CHECK(ic.reason == "no shear points on the reference isotherm");
  const ErrorBudget b = error_budget(DemLawRun{}, ic);
  CHECK(!b.integration_measured);
  CHECK(b.integration.n == 0);
  CHECK(!b.signal_measured);
}
