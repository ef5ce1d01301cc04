// The command-level options structs (SimulateOptions, FitRunOptions, BenchOptions,
// VerifyOptions, CurveOptions, SpecimenOptions): validate() passes for valid options and, for a
// broken rule, throws a vedem::Error naming the option, the value, the rule and the struct's
// field (run/option_error.hpp); each run_X checks its options before it reads or writes anything.
#include <catch2/catch.hpp>
#include <functional>
#include <limits>
#include <string>

#include "vedem/commands/bench.hpp"
#include "vedem/commands/curve.hpp"
#include "vedem/commands/fit.hpp"
#include "vedem/commands/simulate.hpp"
#include "vedem/commands/specimen.hpp"
#include "vedem/commands/verify.hpp"
#include "vedem/core/error.hpp"

using namespace vedem;

namespace {

// The message of the vedem::Error f throws ("" when it throws none).
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// A path no test creates: a run that got past validate() would fail on it with another message.
const std::string kMissing = "/nonexistent/vedem_options_test/none";

}  // namespace

TEST_CASE("SimulateOptions::validate: valid options pass, a bad thread count is named",
          "[commands][options][simulate]") {
  SimulateOptions o;
  o.out_dir = "out";
  CHECK_NOTHROW(o.validate());
  o.threads = 0;
  CHECK(error_of([&] { o.validate(); }) ==
        "--threads = 0 must be in [1, 4096] (SimulateOptions::threads)");
  o.threads = 1;
  o.point_progress_every_s = -1.0;
  CHECK(error_of([&] { o.validate(); }) ==
        "SimulateOptions::point_progress_every_s = -1 must be >= 0 and finite");
  // run_simulation checks them first: an empty out_dir is named before the scenario is used.
  o.point_progress_every_s = 5.0;
  o.out_dir.clear();
  CHECK(error_of([&] { run_simulation(Scenario{}, o); }) ==
        "--out = \"\" must name an output directory (SimulateOptions::out_dir)");
  CHECK(error_of([&] { run_simulation_batch({}, o); }) ==
        "--out = \"\" must name an output directory (SimulateOptions::out_dir)");
}

TEST_CASE("FitRunOptions::validate: valid options pass, a bad alpha is named",
          "[commands][options][fit]") {
  FitRunOptions o;
  o.data = "data.csv";
  o.out_dir = "out";
  CHECK_NOTHROW(o.validate());
  o.alpha = 0.5;
  CHECK_NOTHROW(o.validate());
  o.alpha = -1.0;
  const std::string e = "--alpha = -1 must be a positive number (FitRunOptions::alpha)";
  CHECK(error_of([&] { o.validate(); }) == e);
  // run_fit checks them before it reads the (missing) data.
  o.data = kMissing;
  CHECK(error_of([&] { run_fit(o); }) == e);
}

TEST_CASE("BenchOptions::validate: valid options pass, an unknown section is named",
          "[commands][options][bench]") {
  BenchOptions o;
  o.out_dir = "out";
  CHECK_NOTHROW(o.validate());
  o.sections = {"cvode", "nope"};
  const std::string e =
      "--sections = \"nope\" must be one of frequency, solvers, cvode, explicit, creep, peer, "
      "accuracy, sweep, cvode_sweep, scaling, mscr, scaling_amg (BenchOptions::sections)";
  CHECK(error_of([&] { o.validate(); }) == e);
  // run_bench checks them before it builds a specimen or creates the (unwritable) directory.
  o.out_dir = kMissing;
  CHECK(error_of([&] { run_bench(o); }) == e);
}

TEST_CASE("VerifyOptions::validate: valid options pass, an empty out_dir is named",
          "[commands][options][verify]") {
  VerifyOptions o;
  o.out_dir = "out";
  CHECK_NOTHROW(o.validate());
  o.out_dir.clear();
  const std::string e = "--out = \"\" must name an output directory (VerifyOptions::out_dir)";
  CHECK(error_of([&] { o.validate(); }) == e);
  CHECK(error_of([&] { run_verification(o); }) == e);
}

TEST_CASE("CurveOptions::validate: valid options pass, a non-finite temperature is named",
          "[commands][options][curve]") {
  CurveOptions o;
  o.material = "material.toml";
  o.freq_hz = "0.1,1,10";
  o.out = "curve.csv";
  CHECK_NOTHROW(o.validate());
  o.temp_C = std::numeric_limits<double>::infinity();
  const std::string e = "--temp = inf must be finite (CurveOptions::temp_C)";
  CHECK(error_of([&] { o.validate(); }) == e);
  // run_curve checks them before it reads the (missing) material file.
  o.material = kMissing;
  CHECK(error_of([&] { run_curve(o); }) == e);
  // The frequency list is checked there too, by its parser (named by its option).
  o.temp_C.reset();
  o.freq_hz = "1:0.1:3";
  CHECK(error_of([&] { o.validate(); }) ==
        "--freq-hz = \"1:0.1:3\": LO = 1 must be less than HI = 0.1");
}

TEST_CASE("SpecimenOptions::validate: valid options pass, an empty scenario is named",
          "[commands][options][specimen]") {
  SpecimenOptions o;
  o.scenario = "scenario.toml";
  o.out_dir = "out";
  CHECK_NOTHROW(o.validate());
  o.scenario.clear();
  const std::string e = "scenario = \"\" must name a scenario file (SpecimenOptions::scenario)";
  CHECK(error_of([&] { o.validate(); }) == e);
  CHECK(error_of([&] { run_specimen(o); }) == e);
  // The out_dir rule, through the two-argument form: before the (missing) scenario is read.
  CHECK(error_of([&] { run_specimen(kMissing, ""); }) ==
        "--out = \"\" must name an output directory (SpecimenOptions::out_dir)");
}
