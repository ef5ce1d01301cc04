// The automatic density scaling (experiment/mass_scale_choice.hpp) and the CVODE tolerance rule
// (experiment/accuracy_target.hpp), checked on what they promise: a run at the chosen value meets
// the accuracy target against the exact answer, and a density scaled 4 times more does not.
// Specimen: the small cubic array (2.4 x 1.2 mm, 3 layers of r = 0.2 mm spheres), seed 002's M-0
// GK law at 30 C: every explicit run is ~2e4 steps whatever the frequency (the chosen scale grows
// as the period squared, so the step grows with the period).
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <memory>
#include <vector>

#include "vedem/experiment/accuracy_target.hpp"
#include "vedem/experiment/mass_scale_choice.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/experiment/reference_cases.hpp"
#include "vedem/integrate/cvode_integrator.hpp"
#include "vedem/integrate/explicit_integrator.hpp"
#include "vedem/integrate/frequency_solver.hpp"

using namespace vedem;

namespace {

constexpr double kStrain = 5e-5;

const Specimen& specimen() {
  static const Specimen s = small_cubic(2.4e-3, 1.2e-3);
  return s;
}
const BondMaterials& bonds() {
  static const BondMaterials b = uniform_bonds(m0_30C(), 1.91, 1.0);
  return b;
}
DemSystem make_system(double mass_scale, PlateDrive drive = PlateDrive::prescribed) {
  SystemOptions o;
  o.mass_scale = mass_scale;
  o.drive = drive;
  return DemSystem(specimen(), bonds(), o);
}

IntegratorFactory explicit_factory(const ExplicitOptions& o) {
  return [o](const DemSystem& s, PlateInput in) {
    return std::make_unique<ExplicitIntegrator>(s, std::move(in), o);
  };
}

ExplicitOptions peer_options() {
  ExplicitOptions e;
  e.safety = 0.9;  // how the bench's peer runs (stable; the step error stays far below the target)
  return e;
}

struct Errors {
  double phase_deg, rel;
};
Errors dsr_errors(const FrequencyPoint& p, const FrequencyPoint& exact) {
  return {std::abs(p.phase_deg - exact.phase_deg), std::abs(p.modulus_Pa / exact.modulus_Pa - 1)};
}

}  // namespace

TEST_CASE("set_inertia_scale equals a system built with that mass scale", "[experiment][mass]") {
  const DemSystem phys = make_system(1.0), heavy = make_system(300.0);
  FrequencySolver a(phys, true), b(heavy, true);
  a.set_inertia_scale(300.0);
  for (double f : {1.0, 100.0, 1e4}) {
    const std::complex<double> ra = a.solve(omega_from_hz(f)).plate_stiffness;
    const std::complex<double> rb = b.solve(omega_from_hz(f)).plate_stiffness;
    // Both are solved to the solver's scaled residual 1e-12; the mass entries differ only by the
    // rounding of m * 300 against (m * 300).
    CHECK(std::abs(ra / rb - 1.0) < 1e-9);
  }
  CHECK_THROWS_WITH(a.set_inertia_scale(0.0), Catch::Contains("inertia scale"));
}

TEST_CASE("options of the mass-scale choice name the violated rule", "[experiment][mass]") {
  MassScaleOptions o;
  o.budget_fraction = 1.5;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("budget_fraction = 1.5 must be in (0, 1]"));
  o = MassScaleOptions{};
  o.target = AccuracyTarget{};
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("neither phase_deg nor rel"));
  o = MassScaleOptions{};
  o.resolution = 1.0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("resolution"));
  const DemSystem heavy = make_system(10.0);
  CHECK_THROWS_WITH(choose_mass_scale(heavy, 1.0, MassScaleOptions{}),
                    Catch::Contains("physical masses"));
}

TEST_CASE("the chosen mass scale meets the target, and 4x that scale does not (DSR)",
          "[experiment][mass]") {
  const DemSystem phys = make_system(1.0);
  MassScaleOptions mo;
  mo.target = AccuracyTarget{0.05, 1e-3};
  for (double f : {0.01, 1.0, 100.0}) {
    INFO("f = " << f << " Hz");
    const MassScaleChoice c = choose_mass_scale(phys, f, mo);
    REQUIRE_FALSE(c.capped);
    // The search's own promise: within budget at the choice, out of it within `resolution` above.
    CHECK(c.phase_error_deg <= 0.5 * 0.05);
    CHECK(c.modulus_error_rel <= 0.5 * 1e-3);
    CHECK((c.failed_phase_error_deg > 0.025 || c.failed_modulus_error_rel > 5e-4));
    CHECK(c.failed_scale / c.mass_scale <= mo.resolution * (1 + 1e-12));
    // What it is for: the explicit run at that scale against the exact physical-mass answer.
    const FrequencyPoint exact = frequency_point_exact(phys, f, true);
    DynamicTestOptions dyn;
    dyn.strain = kStrain;
    const DemSystem chosen = make_system(c.mass_scale), heavier = make_system(4 * c.mass_scale);
    const Errors e =
        dsr_errors(frequency_point_time(chosen, f, dyn, explicit_factory(peer_options())), exact);
    const Errors e4 =
        dsr_errors(frequency_point_time(heavier, f, dyn, explicit_factory(peer_options())), exact);
    INFO("mass scale " << c.mass_scale << ": " << e.phase_deg << " deg, " << e.rel
                       << "; 4x: " << e4.phase_deg << " deg, " << e4.rel);
    CHECK(e.phase_deg <= 0.05);
    CHECK(e.rel <= 1e-3);
    CHECK((e4.phase_deg > 0.05 || e4.rel > 1e-3));
  }
}

TEST_CASE("the chosen mass scale meets the creep target from the first output time on",
          "[experiment][mass]") {
  const DemSystem loaded = make_system(1.0, PlateDrive::loaded);
  const DemSystem probe = make_system(1.0);
  CreepOptions co;
  co.stress_Pa = 1e3;
  co.ramp_s = 1e-3;
  co.output_times_s = {1e-3, 2e-3, 5e-3, 1e-2, 2e-2};
  MassScaleOptions mo;
  mo.target = AccuracyTarget{std::nullopt, 1e-3};
  mo.budget_fraction = kHistoryInertiaBudget;
  mo.loaded_plate_inertia = loaded.plate_inertia();
  const MassScaleChoice c =
      choose_mass_scale(probe, history_equivalent_frequency_Hz(co.output_times_s.front()), mo);
  REQUIRE_FALSE(c.capped);
  // Reference: the physical masses, explicit at a quarter of the stable step (its step error is
  // O(dt^2) on a ~1e-7 s step: far below 1e-3).
  ExplicitOptions fine;
  fine.safety = 0.25;
  const auto ref = creep_test(loaded, co, explicit_factory(fine));
  auto worst = [&](double scale) {
    const DemSystem sys = make_system(scale, PlateDrive::loaded);
    const auto h = creep_test(sys, co, explicit_factory(peer_options()));
    double w = 0.0;
    for (std::size_t i = 0; i < h.size(); ++i)
      w = std::max(w, std::abs(h[i].value / ref[i].value - 1));
    return w;
  };
  const double e = worst(c.mass_scale), e4 = worst(4 * c.mass_scale);
  INFO("mass scale " << c.mass_scale << " (predicted " << c.modulus_error_rel << "): " << e
                     << "; 4x: " << e4);
  CHECK(e <= 1e-3);
  CHECK(e4 > 1e-3);
}

namespace {
IntegratorFactory cvode_at(double rtol, double strain, int max_order = 5) {
  return [rtol, strain, max_order](const DemSystem& s, PlateInput in) {
    CvodeOptions o;
    o.rtol = rtol;
    o.max_order = max_order;
    return std::make_unique<CvodeIntegrator>(s, std::move(in), scales_for_plate_test(s, strain, o));
  };
}
}  // namespace

TEST_CASE("cvode_rtol_for follows the law and names bad targets", "[experiment][rtol]") {
  const AccuracyTarget t{0.05, 1e-3};
  // Lower frequencies need a tighter tolerance (the measured constants rise towards them), and the
  // lowest frequency of a study decides.
  const double r100 = cvode_rtol_for(t, {100.0}), r1 = cvode_rtol_for(t, {1.0});
  const double r001 = cvode_rtol_for(t, {0.01});
  CHECK(r001 < r1);
  CHECK(r1 < r100);
  CHECK(cvode_rtol_for(t, {100.0, 0.01, 1.0}) == r001);
  // The rule itself: half the target over the constant, within [1e-9, 3e-4].
  CHECK(r1 == Approx(0.5 * std::min(0.05 / cvode_phase_error_per_rtol_deg(1.0),
                                    1e-3 / cvode_modulus_error_per_rtol(1.0))));
  CHECK(cvode_rtol_for(AccuracyTarget{5.0, std::nullopt}, {100.0}) == kCvodeMaxAutoRtol);
  CHECK(cvode_rtol_for(AccuracyTarget{std::nullopt, 1e-3}, {}) ==
        Approx(0.5 * 1e-3 / cvode_history_error_per_rtol()));
  CHECK_THROWS_WITH(cvode_rtol_for(AccuracyTarget{0.05, std::nullopt}, {}),
                    Catch::Contains("needs a relative target"));
  CHECK_THROWS_WITH(cvode_rtol_for(AccuracyTarget{-1.0, std::nullopt}, {1.0}),
                    Catch::Contains("phase_deg = -1 must be positive"));
  CHECK_THROWS_WITH(cvode_rtol_for(AccuracyTarget{}, {1.0}), Catch::Contains("neither"));
}

TEST_CASE("CVODE at the automatic rtol meets the target (DSR and creep)", "[experiment][rtol]") {
  const DemSystem phys = make_system(1.0);
  const AccuracyTarget t{0.05, 1e-3};
  for (double f : {0.01, 1.0, 100.0}) {
    const double rtol = cvode_rtol_for(t, {f});
    const FrequencyPoint exact = frequency_point_exact(phys, f, true);
    DynamicTestOptions dyn;
    dyn.strain = kStrain;
    const Errors e = dsr_errors(frequency_point_time(phys, f, dyn, cvode_at(rtol, kStrain)), exact);
    INFO("f = " << f << " Hz, rtol " << rtol << ": " << e.phase_deg << " deg, " << e.rel);
    CHECK(e.phase_deg <= 0.05);
    CHECK(e.rel <= 1e-3);
  }
  // Creep read from t1 = 1e-3 s (ramp 1e-3 s) to 10 s, tolerance scales from the strain at t1;
  // reference: the same at rtol 1e-9 (the law's error at 1e-9 is ~1e-8).
  const DemSystem loaded = make_system(1.0, PlateDrive::loaded);
  CreepOptions co;
  co.stress_Pa = 1e3;
  co.output_times_s = {1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3, 1.0, 3.0, 10.0};
  const double strain_t1 = co.stress_Pa * m0_30C().creep_compliance(co.output_times_s.front());
  const double rtol = cvode_rtol_for(AccuracyTarget{std::nullopt, 1e-3}, {});
  const auto ref = creep_test(loaded, co, cvode_at(1e-9, strain_t1, 2));
  const auto h = creep_test(loaded, co, cvode_at(rtol, strain_t1, 2));
  double worst = 0.0;
  for (std::size_t i = 0; i < h.size(); ++i)
    worst = std::max(worst, std::abs(h[i].value / ref[i].value - 1));
  INFO("creep rtol " << rtol << ": worst relative error " << worst);
  CHECK(worst <= 1e-3);
}
