// Progress reports of time-domain plate tests (plate_tests.hpp CheckpointPolicy::progress): called
// after the advances with increasing simulated time up to the end, steps that never fall, an
// estimate of the time left; throttled by wall time; and results identical with and without it
// (the callback only reads). Also: with scheduled checkpoints a stop resumes from the last of
// them, equal to the uninterrupted run.
#include <algorithm>
#include <catch2/catch.hpp>
#include <memory>
#include <vector>

#include "../system/small_specimen.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/integrate/cvode_integrator.hpp"
#include "vedem/integrate/explicit_integrator.hpp"

using namespace vedem;

namespace {

IntegratorFactory cvode(double strain) {
  return [strain](const DemSystem& s, PlateInput in) {
    CvodeOptions o;
    o.rtol = 1e-6;
    o.max_order = 2;
    return std::make_unique<CvodeIntegrator>(s, std::move(in), scales_for_plate_test(s, strain, o));
  };
}

IntegratorFactory verlet() {
  return [](const DemSystem& s, PlateInput in) {
    return std::make_unique<ExplicitIntegrator>(s, std::move(in), ExplicitOptions{});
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

void check_reports(const std::vector<TestProgress>& r, const std::string& test, double end_s) {
  REQUIRE(!r.empty());
  for (std::size_t i = 0; i < r.size(); ++i) {
    CHECK(r[i].test == test);
    CHECK(r[i].end_s == end_s);
    CHECK(r[i].left_s >= 0.0);
    // The estimate of the time left is the documented one (plate_tests.hpp TestProgress, t_start
    // = 0 in these runs, which do not resume): wall time per simulated second so far times the
    // simulated time still to run.
    CHECK(r[i].left_s ==
          Approx(r[i].wall_s * std::max(0.0, end_s - r[i].t_s) / r[i].t_s).epsilon(1e-12));
    if (i > 0) {
      CHECK(r[i].t_s > r[i - 1].t_s);
      CHECK(r[i].steps >= r[i - 1].steps);
      CHECK(r[i].wall_s >= r[i - 1].wall_s);
    }
  }
  CHECK(r.back().t_s == Approx(end_s).epsilon(1e-14));
  CHECK(r.back().left_s == 0.0);
  CHECK(r.back().steps > 0);
}

}  // namespace

TEST_CASE("dynamic point: progress after every sample, results identical with and without it",
          "[experiment][progress]") {
  const DemSystem sys = make_system(PlateDrive::prescribed);
  DynamicTestOptions d;
  d.ramp_cycles = 1;
  d.steady_cycles = 2;
  d.fit_cycles = 1;
  d.samples_per_cycle = 16;
  const double f = 1000.0;
  for (const bool implicit : {true, false}) {
    INFO((implicit ? "cvode" : "explicit"));
    const IntegratorFactory make = implicit ? cvode(d.strain) : verlet();
    std::vector<TestProgress> reports;
    CheckpointPolicy pol;
    pol.progress_every_s = 0.0;  // every advance
    pol.progress = [&](const TestProgress& p) { reports.push_back(p); };
    const FrequencyPoint with = frequency_point_time(sys, f, d, make, pol);
    const FrequencyPoint without = frequency_point_time(sys, f, d, make);
    CHECK(reports.size() == 3u * 16u);  // one per sample
    check_reports(reports, "dynamic", 3.0 / f);
    CHECK(reports.back().steps == with.summary.steps);
    CHECK(with.modulus_Pa == without.modulus_Pa);
    CHECK(with.phase_deg == without.phase_deg);
    CHECK(with.summary.steps == without.summary.steps);
    CHECK(with.summary.rhs_evals == without.summary.rhs_evals);

    // Throttled: nothing within an hour of wall time.
    int calls = 0;
    CheckpointPolicy slow;
    slow.progress = [&](const TestProgress&) { ++calls; };
    slow.progress_every_s = 3600.0;
    const FrequencyPoint throttled = frequency_point_time(sys, f, d, make, slow);
    CHECK(calls == 0);
    CHECK(throttled.modulus_Pa == without.modulus_Pa);
  }
  CheckpointPolicy bad;
  bad.progress_every_s = -1.0;
  CHECK_THROWS_WITH(frequency_point_time(sys, f, d, cvode(d.strain), bad),
                    Catch::Matchers::Contains("progress_every_s"));
}

TEST_CASE(
    "creep with checkpoints: progress at outputs and checkpoints, results identical, a stop "
    "resumes exactly",
    "[experiment][progress]") {
  const DemSystem sys = make_system(PlateDrive::loaded);
  CreepOptions c;
  c.stress_Pa = 100.0;
  c.output_times_s = {2e-3, 5e-3, 1e-2, 2e-2};
  const IntegratorFactory make = cvode(1e-5);
  std::vector<TestProgress> reports;
  CheckpointPolicy pol;
  pol.every_s = 7e-3;  // 2 checkpoints, between output times
  pol.progress_every_s = 0.0;
  pol.progress = [&](const TestProgress& p) { reports.push_back(p); };
  IntegratorSummary s1, s2;
  const auto with = creep_test(sys, c, make, &s1, pol);
  CheckpointPolicy plain;
  plain.every_s = pol.every_s;
  const auto without = creep_test(sys, c, make, &s2, plain);
  CHECK(reports.size() == 4u + 2u);
  check_reports(reports, "creep", 2e-2);
  REQUIRE(with.size() == without.size());
  for (std::size_t i = 0; i < with.size(); ++i) CHECK(with[i].value == without[i].value);
  CHECK(s1.steps == s2.steps);

  // A stop with scheduled checkpoints saves nothing new: resumed from the last scheduled one the
  // run does the uninterrupted run's arithmetic, so its results are equal, not only close.
  std::vector<TestCheckpoint> saved;
  CheckpointPolicy stop;
  stop.every_s = pol.every_s;
  int polls = 0;
  stop.stop_requested = [&] { return ++polls >= 5; };  // after the 2nd checkpoint (t = 14 ms)
  stop.save = [&](const TestCheckpoint& k) { saved.push_back(k); };
  CHECK_THROWS_WITH(creep_test(sys, c, make, nullptr, stop),
                    Catch::Matchers::Contains("last scheduled checkpoint"));
  REQUIRE(!saved.empty());
  for (const auto& k : saved) CHECK(k.scheduled);
  CheckpointPolicy cont;
  cont.every_s = pol.every_s;
  cont.resume = &saved.back();
  const auto resumed = creep_test(sys, c, make, nullptr, cont);
  REQUIRE(resumed.size() == without.size());
  for (std::size_t i = 0; i < resumed.size(); ++i) CHECK(resumed[i].value == without[i].value);
}
