// A stop request and progress reports reach inside one long explicit advance (issue: a 0.1 Hz
// explicit point on 148 particles exited 31.5 s after SIGTERM, and printed no progress for 36 s,
// because both were polled only between samples). With the integrator's interrupt
// (Integrator::set_interrupt) the segmented run polls every 0.2 s of wall time.
#include <catch2/catch.hpp>
#include <chrono>
#include <memory>
#include <vector>

#include "../system/small_specimen.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/integrate/explicit_integrator.hpp"

using namespace vedem;

TEST_CASE(
    "explicit point: a stop inside one sample's advance ends the run there, with progress before "
    "the first sample",
    "[experiment][interrupt]") {
  static const Specimen sp = testing::small_specimen(3, 3, 4, true);
  static const BondMaterials mats = testing::two_phase_materials();
  SystemOptions so;
  so.mode = PlateMode::torsion;
  const DemSystem sys(sp, mats, so);
  const IntegratorFactory verlet = [](const DemSystem& s, PlateInput in) {
    return std::make_unique<ExplicitIntegrator>(s, std::move(in), ExplicitOptions{});
  };
  // 1e-3 Hz with 8 samples per cycle: 125 s of simulated time to the first sample, about 1e9
  // explicit steps (hours): only an interrupt inside that advance can stop it.
  const double f = 1e-3;
  DynamicTestOptions dyn;
  dyn.samples_per_cycle = 8;
  const double first_sample_s = 1.0 / (f * dyn.samples_per_cycle);

  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  std::vector<TestProgress> reports;
  std::vector<TestCheckpoint> saved;
  CheckpointPolicy pol;
  pol.stop_requested = [&] { return elapsed() > 0.5; };
  pol.progress = [&](const TestProgress& p) { reports.push_back(p); };
  pol.progress_every_s = 0.2;
  pol.save = [&](const TestCheckpoint& c) { saved.push_back(c); };
  CHECK_THROWS_AS(frequency_point_time(sys, f, dyn, verlet, pol), TestStopped);
  // Without the interrupt this call would run for hours; that it stopped inside the first advance
  // is shown by the checkpoint below (no wall-time bound is asserted).
  // The stop came inside the first advance: one unscheduled checkpoint before the first sample,
  // with the state there (no sample read yet).
  REQUIRE(saved.size() == 1);
  CHECK_FALSE(saved[0].scheduled);
  CHECK(saved[0].t_s > 0.0);
  CHECK(saved[0].t_s < first_sample_s);
  CHECK(saved[0].next == 0);
  CHECK(saved[0].counters.steps > 0);
  // Progress lines during that advance.
  REQUIRE(!reports.empty());
  CHECK(reports.front().t_s < first_sample_s);
  CHECK(reports.front().steps > 0);
}
