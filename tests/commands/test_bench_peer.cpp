// vedem bench --sections peer,accuracy on a tiny specimen: the equal-accuracy comparison is what
// it says it is. Both sides are tuned to the same target and meet it against the exact answer,
// the projected and physical-density figures are labelled as such, and the accuracy fronts are
// written. Ratios and times are the bench's business, not checked here.
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "scratch_files.hpp"
#include "vedem/commands/bench.hpp"

using namespace vedem;

TEST_CASE("bench peer and accuracy: both sides meet the same target", "[commands][bench]") {
  const auto d = testing::fresh_dir("bench_peer");
  BenchOptions o;
  o.quick = true;
  o.sections = {"peer", "accuracy"};
  o.specimen_particles = 300;
  o.out_dir = (d / "out").string();
  const BenchRun run = run_bench(o);
  const auto& peer = run.report["sections"]["peer"];
  REQUIRE(peer["points"].size() == 2);  // quick: 1 and 100 Hz, explicit measured at 100 Hz
  for (const auto& p : peer["points"]) {
    INFO(p.dump());
    CHECK(p["cvode"]["meets_target"] == true);
    CHECK(p["mass_scale_choice"]["mass_scale"].get<double>() > 1.0);
    CHECK(p["physical_density"]["steps"].get<double>() >
          p["explicit_steps_at_choice"].get<double>());
  }
  const auto& measured = peer["points"][1];
  REQUIRE(measured.contains("explicit"));
  CHECK(measured["explicit"]["meets_target"] == true);
  CHECK(measured["explicit"]["how"] == "measured");
  // The physical-density figures stay beside it, labelled, and are the costlier.
  CHECK(measured["physical_density"]["projected_wall_s"].get<double>() >
        measured["explicit"]["wall_s"].get<double>());
  CHECK(peer["creep"]["cvode"]["max_rel_change_vs_rtol_over_10"].get<double>() <= 1e-3);
  CHECK(peer["creep"]["explicit"]["how"].get<std::string>().find("projected") == 0);
  // The accuracy fronts: CVODE and explicit rows, and the CSV beside bench.json.
  const auto& acc = run.report["sections"]["accuracy"]["frequencies"];
  REQUIRE(acc.size() == 1);
  int cvode = 0, expl = 0;
  for (const auto& r : acc[0]["runs"]) (r["integrator"] == "cvode" ? cvode : expl) += 1;
  CHECK(cvode == 2);
  CHECK(expl == 2);
  CHECK(std::filesystem::exists(d / "out" / acc[0]["csv"].get<std::string>()));
}

TEST_CASE("bench mscr: CVODE at the history target against the projected density-scaled peer",
          "[commands][bench]") {
  const auto d = testing::fresh_dir("bench_mscr");
  BenchOptions o;
  o.quick = true;  // one cycle per stress (20 s)
  o.sections = {"mscr"};
  o.specimen_particles = 300;
  o.out_dir = (d / "out").string();
  const BenchRun run = run_bench(o);
  const auto& m = run.report["sections"]["mscr"];
  INFO(m.dump());
  CHECK(m["protocol"]["duration_s"] == 20.0);
  // CVODE at the automatic rtol meets the 1e-3 history target: its readings move by less than
  // that at rtol / 10.
  CHECK(m["cvode"]["max_rel_change_vs_rtol_over_10"].get<double>() <= 1e-3);
  CHECK(m["explicit"]["mass_scale_choice"]["mass_scale"].get<double>() > 1.0);
  CHECK(m["explicit"]["how"].get<std::string>().find("projected") == 0);
  CHECK(m["explicit"]["steps"].get<double>() ==
        Approx(20.0 / m["explicit"]["dt_s"].get<double>()).epsilon(1e-12));
}
