// vedem bench --sections scaling_amg on two small specimens: the multigrid solve of the condensed
// system agrees with CHOLMOD's, and the CVODE point with it equals the direct one. Times are the
// bench's business, not checked here.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "scratch_files.hpp"
#include "vedem/commands/bench.hpp"

using namespace vedem;

TEST_CASE("bench scaling_amg: the amg solves agree with the direct ones", "[commands][bench]") {
  const auto d = testing::fresh_dir("bench_scaling_amg");
  BenchOptions o;
  o.sections = {"scaling_amg"};
  o.specimen_particles = 300;
  o.scaling_particles = {300, 800};
  o.scaling_cvode_max_particles = 300;
  o.scaling_solves_max_particles = 300;
  o.out_dir = (d / "out").string();
  const BenchRun run = run_bench(o);
  const auto& s = run.report["sections"]["scaling_amg"];
  REQUIRE(s["points"].size() == 2);
  {
    const auto& p = s["points"][0];
    INFO(p["particle_solves"].dump());
    const auto& a = p["particle_solves"]["amg"];
    // CG to a relative residual of 1e-8; cond(D S D) at gamma = 6e-3 s stays below ~1e2 on these
    // blocks (mass and stiffness terms of one order), so the solutions agree to ~1e-6.
    CHECK(a["difference_to_direct_rel"].get<double>() <= 1e-6);
    CHECK(a["refresh_iterations"].get<int>() >= 1);
    CHECK(a["levels"].get<int>() >= 1);
  }
  // The frequency domain: both preconditioners take GMRES to the scaled residual 1e-12.
  const auto& fq = s["points"][0]["frequency_1Hz"];
  INFO(fq.dump());
  CHECK(std::abs(fq["phase_difference_deg"].get<double>()) <= 1e-6);
  CHECK(std::abs(fq["modulus_difference_rel"].get<double>()) <= 1e-8);
  int lo = 1 << 30, hi = 0;
  for (const auto& x : s["points"][0]["frequency_amg_iterations"]) {
    lo = std::min(lo, x["iterations"].get<int>());
    hi = std::max(hi, x["iterations"].get<int>());
  }
  CHECK(hi <= 2 * lo);  // 1e-4 .. 1e4 Hz: the count does not grow with frequency
  const auto& cv = s["points"][0]["cvode_1Hz"];
  INFO(cv.dump());
  // Same Newton corrections to CVODE's tolerance: far below the point's integration error.
  CHECK(std::abs(cv["phase_difference_deg"].get<double>()) <= 5e-5);
  CHECK(std::abs(cv["modulus_difference_rel"].get<double>()) <= 1e-6);
  CHECK(cv["amg"]["counters"]["linear_iterations"].get<long>() > 0);
  CHECK(s["points"][1]["cvode_1Hz"].is_string());        // above --scaling-cvode-max: said so
  CHECK(s["points"][1]["particle_solves"].is_string());  // above --scaling-solves-max: said so
  // The packing's two parts lie within its wall time.
  for (const auto& p : s["points"]) {
    const double parts =
        p["specimen_sphere_packing_s"].get<double>() + p["specimen_tessellation_s"].get<double>();
    CHECK(parts > 0.0);
    CHECK(parts <= p["specimen_s"].get<double>());
  }
}

TEST_CASE("bench options: the scaling limits name the option, the value and the rule",
          "[commands][bench][options]") {
  BenchOptions o;
  o.out_dir = "unused";
  o.scaling_cvode_max_particles = -2;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("--scaling-cvode-max") && Catch::Contains("-2") &&
                                      Catch::Contains("at least -1"));
  o.scaling_cvode_max_particles = -1;
  o.scaling_solves_max_particles = -5;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("--scaling-solves-max") &&
                                      Catch::Contains("-5") && Catch::Contains("at least -1"));
  o.scaling_solves_max_particles = 0;
  CHECK_NOTHROW(o.validate());
}
