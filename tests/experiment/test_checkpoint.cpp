// Checkpointed time-domain plate tests (plate_tests.hpp CheckpointPolicy): resuming from any
// checkpoint a run saved gives that run's results; a run with checkpoints stays within the
// integrator tolerance of one without; a stop request saves a checkpoint and throws TestStopped.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <vector>

#include "../system/small_specimen.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/integrate/cvode_integrator.hpp"

using namespace vedem;

namespace {

constexpr double kRtol = 1e-6;

IntegratorFactory cvode(double strain) {
  return [strain](const DemSystem& s, PlateInput in) {
    CvodeOptions o;
    o.rtol = kRtol;
    o.max_order = 2;
    return std::make_unique<CvodeIntegrator>(s, std::move(in), scales_for_plate_test(s, strain, o));
  };
}

DemSystem make_system(PlateDrive drive) {
  static const Specimen sp = testing::small_specimen(3, 3, 4, true);
  static const BondMaterials mats = testing::two_phase_materials();
  SystemOptions o;
  o.mode = PlateMode::torsion;
  o.drive = drive;
  return DemSystem(sp, mats, o);
}

}  // namespace

TEST_CASE("creep with checkpoints: every checkpoint resumes to the same results, stop and resume",
          "[experiment][checkpoint]") {
  const DemSystem sys = make_system(PlateDrive::loaded);
  CreepOptions c;
  c.stress_Pa = 100.0;
  c.output_times_s = {2e-3, 5e-3, 1e-2, 2e-2};
  const IntegratorFactory make = cvode(1e-5);

  std::vector<TestCheckpoint> saved;
  CheckpointPolicy pol;
  pol.every_s = 7e-3;  // between output times and on none of them: 2 checkpoints
  pol.save = [&](const TestCheckpoint& k) { saved.push_back(k); };
  IntegratorSummary s_ck;
  const auto ref = creep_test(sys, c, make, &s_ck, pol);
  REQUIRE(saved.size() == 2);
  for (std::size_t k = 0; k < saved.size(); ++k) {
    CHECK(saved[k].t_s == Approx(7e-3 * (k + 1)).epsilon(1e-15));
    CHECK(saved[k].scheduled);
    CHECK(saved[k].test == "creep");
  }
  const auto plain = creep_test(sys, c, make);
  for (std::size_t i = 0; i < ref.size(); ++i)
    // 2 cold BDF restarts vs none: the two runs differ by their global errors, each a small
    // multiple of rtol on this dissipative system (100 rtol).
    CHECK(std::abs(ref[i].value / plain[i].value - 1.0) <= 100 * kRtol);

  for (const TestCheckpoint& k : saved) {
    CheckpointPolicy again;
    again.every_s = pol.every_s;
    again.resume = &k;
    IntegratorSummary s;
    const auto r = creep_test(sys, c, make, &s, again);
    REQUIRE(r.size() == ref.size());
    // The same arithmetic from the same state (the uninterrupted run restarted there too).
    for (std::size_t i = 0; i < r.size(); ++i) CHECK(r[i].value == ref[i].value);
    CHECK(s.steps == s_ck.steps);
  }

  // A stop request after the 3rd poll: an unscheduled checkpoint, then TestStopped.
  int polls = 0;
  std::vector<TestCheckpoint> on_stop;
  CheckpointPolicy stop;
  stop.stop_requested = [&] { return ++polls >= 3; };
  stop.save = [&](const TestCheckpoint& k) { on_stop.push_back(k); };
  CHECK_THROWS_AS(creep_test(sys, c, make, nullptr, stop), TestStopped);
  REQUIRE(on_stop.size() == 1);
  CHECK_FALSE(on_stop[0].scheduled);
  CHECK(on_stop[0].t_s == c.output_times_s[2]);
  CHECK(on_stop[0].history.size() == 3);
  CheckpointPolicy cont;
  cont.resume = &on_stop[0];
  const auto r = creep_test(sys, c, make, nullptr, cont);
  for (std::size_t i = 0; i < 3; ++i) CHECK(r[i].value == plain[i].value);  // read before the stop
  for (std::size_t i = 3; i < r.size(); ++i)
    CHECK(std::abs(r[i].value / plain[i].value - 1.0) <= 100 * kRtol);

  CheckpointPolicy wrong;
  wrong.resume = &saved[0];
  RelaxationOptions rl;
  rl.output_times_s = c.output_times_s;
  const DemSystem presc = make_system(PlateDrive::prescribed);
  CHECK_THROWS_WITH(
      relaxation_test(presc, rl, cvode(5e-5), nullptr, wrong),
      Catch::Matchers::Contains("checkpoint of a creep test cannot resume a relaxation test"));
}

TEST_CASE("dynamic point with checkpoints: a resumed point equals the uninterrupted one",
          "[experiment][checkpoint]") {
  const DemSystem sys = make_system(PlateDrive::prescribed);
  DynamicTestOptions d;
  d.ramp_cycles = 1;
  d.steady_cycles = 2;
  d.fit_cycles = 1;
  d.samples_per_cycle = 16;
  const double f = 1000.0;
  const IntegratorFactory make = cvode(d.strain);
  std::vector<TestCheckpoint> saved;
  CheckpointPolicy pol;
  pol.every_s = 1.1e-3;  // 2 checkpoints in the 3 ms run, between samples
  pol.save = [&](const TestCheckpoint& k) { saved.push_back(k); };
  const FrequencyPoint ref = frequency_point_time(sys, f, d, make, pol);
  REQUIRE(saved.size() == 2);
  const FrequencyPoint plain = frequency_point_time(sys, f, d, make);
  CHECK(std::abs(ref.modulus_Pa / plain.modulus_Pa - 1.0) <= 100 * kRtol);
  CHECK(std::abs(ref.phase_deg - plain.phase_deg) <= 100 * kRtol * 180.0 / 3.141592653589793);
  for (const TestCheckpoint& k : saved) {
    CheckpointPolicy again;
    again.every_s = pol.every_s;
    again.resume = &k;
    const FrequencyPoint r = frequency_point_time(sys, f, d, make, again);
    CHECK(r.modulus_Pa == ref.modulus_Pa);
    CHECK(r.phase_deg == ref.phase_deg);
    CHECK(r.summary.steps == ref.summary.steps);
  }
}
