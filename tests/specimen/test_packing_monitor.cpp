// The random packing's progress and stop hook (PackingMonitor, specimen/laguerre_packing.hpp).
#include <catch2/catch.hpp>
#include <chrono>
#include <string>
#include <vector>

#include "vedem/specimen/laguerre_packing.hpp"

using namespace vedem;
using Catch::Matchers::Contains;

TEST_CASE("packing monitor: called in every phase, in order; the specimen is unchanged by it",
          "[specimen][packing][monitor]") {
  RandomPackingOptions o;
  o.diameter_m = 2.65e-3;
  o.height_m = 1.5e-3;
  o.particles = 300;
  std::vector<std::string> phases;
  bool in_range = true;
  const PackingMonitor monitor = [&](const PackingProgress& p) {
    if (phases.empty() || phases.back() != p.phase) phases.push_back(p.phase);
    in_range = in_range && p.done >= 0 && p.done <= p.total && p.wall_s >= 0.0;
    return false;
  };
  const Specimen with = make_laguerre_packing(o, nullptr, monitor);
  const Specimen without = make_laguerre_packing(o);
  CHECK(phases == std::vector<std::string>{"placement", "relaxation", "tessellation", "bonding"});
  CHECK(in_range);
  REQUIRE(with.particles.size() == without.particles.size());
  REQUIRE(with.bonds.size() == without.bonds.size());
  for (std::size_t k = 0; k < with.particles.size(); ++k)
    CHECK(with.particles[k].x_m == without.particles[k].x_m);
}

TEST_CASE("packing monitor: a stop ends a large packing promptly with PackingStopped",
          "[specimen][packing][monitor]") {
  // 20,000 seed 002 cells (3642 in 8 x 2 mm): 8 mm across, 11 mm high. Building it takes several
  // seconds here; the monitor asks to stop after 0.3 s of wall time.
  RandomPackingOptions o;
  o.diameter_m = 8e-3;
  o.height_m = 11e-3;
  o.particles = 20000;
  const auto t0 = std::chrono::steady_clock::now();
  auto since = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  int calls = 0;
  double stop_asked_s = -1.0;
  int calls_after_stop = 0;
  const PackingMonitor monitor = [&](const PackingProgress&) {
    ++calls;
    if (stop_asked_s >= 0.0) ++calls_after_stop;
    if (since() < 0.3) return false;
    if (stop_asked_s < 0.0) stop_asked_s = since();
    return true;
  };
  CHECK_THROWS_AS(make_laguerre_packing(o, nullptr, monitor), PackingStopped);
  CHECK(calls >= 2);
  REQUIRE(stop_asked_s >= 0.3);
  // The packing throws at the first true answer: the monitor is never asked again (no wall-time
  // bound is asserted; times belong in the bench).
  CHECK(calls_after_stop == 0);
  // The message says where it stopped.
  try {
    make_laguerre_packing(o, nullptr, [](const PackingProgress&) { return true; });
    FAIL("no stop");
  } catch (const PackingStopped& e) {
    CHECK_THAT(std::string(e.what()), Contains("stopped on request during placement"));
  }
}
