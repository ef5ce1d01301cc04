// vedem simulate with the "auto" values of [integrator]: the explicit peer at the automatic mass
// scale and CVODE at the automatic rtol, each point within its accuracy target against the exact
// (frequency-domain, physical-mass) answer, and the choice reported in summary.json.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "scratch_files.hpp"
#include "vedem/commands/simulate.hpp"
#include "vedem/core/constants.hpp"
#include "vedem/experiment/accuracy_target.hpp"
#include "vedem/scenario/scenario.hpp"

using namespace vedem;

namespace {

// A small cubic array (1.6 x 0.8 mm, r = 0.1 mm spheres: 4 layers), seed 002's Burgers law of
// M-0 at 30 C, DSR at `freqs` or creep.
std::string scenario(const std::filesystem::path& d, const std::string& test,
                     const std::string& integrator) {
  testing::write(d / "burgers.toml",
                 "[model]\nkind = \"burgers\"\nEm_Pa = 7.47e7\nCm_Pa_s = 2.53e6\n"
                 "kelvin = [ { E_Pa = 1.87e6, C_Pa_s = 1.87e6 } ]\n"
                 "[shift]\nkind = \"none\"\nTref_C = 30.0\n");
  const auto path = d / "s.toml";
  testing::write(path,
                 "[specimen]\nkind = \"cubic\"\ndiameter_m = 1.6e-3\nheight_m = 0.8e-3\n"
                 "radius_m = 1e-4\n[material]\nfile = \"burgers.toml\"\ndelta = 2.0\nalpha = 1.0\n"
                 "[test]\n" +
                     test + "\ntemp_C = 30.0\n[integrator]\n" + integrator + "\n");
  return path.string();
}

nlohmann::json run(const std::string& path, const std::filesystem::path& out) {
  SimulateOptions o;
  o.out_dir = out.string();
  return run_simulation(read_scenario(path), o).summary;
}

}  // namespace

TEST_CASE("explicit with mass_scale = \"auto\": each point meets its target, the scale reported",
          "[commands][simulate]") {
  const auto d = testing::fresh_dir("simulate_auto_mass");
  const std::string dsr = "kind = \"dsr\"\nfreq_Hz = [1.0, 100.0]\nstrain = 5e-5";
  const auto s = run(scenario(d, dsr,
                              "kind = \"explicit\"\nsafety = 0.9\nmass_scale = \"auto\"\n"
                              "accuracy_deg = 0.05\naccuracy_rel = 1e-3"),
                     d / "explicit");
  const auto x = run(scenario(d, dsr, "kind = \"frequency\""), d / "exact");
  CHECK(s["inputs"]["integrator"]["mass_scale"] == "auto");
  for (int k = 0; k < 2; ++k) {
    const auto& e = s["results"][k];
    const auto& c = e["mass_scale_choice"];
    INFO(e.dump());
    CHECK(c["mass_scale"].get<double>() > 1.0);
    CHECK(e["counters"]["mass_scale"].get<double>() == c["mass_scale"].get<double>());
    CHECK(c["predicted_phase_error_deg"].get<double>() <= 0.025);
    CHECK(c["first_failing"]["mass_scale"].get<double>() > c["mass_scale"].get<double>());
    const auto& r = x["results"][k];
    CHECK(std::abs(e["phase_deg"].get<double>() - r["phase_deg"].get<double>()) <= 0.05);
    CHECK(std::abs(e["Gstar_Pa"].get<double>() / r["Gstar_Pa"].get<double>() - 1) <= 1e-3);
  }
  // A lower frequency takes a larger scale (the inertia error falls with the drive frequency).
  CHECK(s["results"][0]["mass_scale_choice"]["mass_scale"].get<double>() >
        100 * s["results"][1]["mass_scale_choice"]["mass_scale"].get<double>());
}

TEST_CASE("creep with mass_scale = \"auto\" is measured at 1 / (2 pi t1)", "[commands][simulate]") {
  const auto d = testing::fresh_dir("simulate_auto_creep");
  const auto s = run(scenario(d,
                              "kind = \"creep\"\nstress_Pa = 1000.0\nduration_s = 0.01\n"
                              "output_times_s = [0.001, 0.003, 0.01]",
                              "kind = \"explicit\"\nmass_scale = \"auto\""),
                     d / "creep");
  const auto& c = s["results"][0]["mass_scale_choice"];
  CHECK(c["measured_at_Hz"].get<double>() == Approx(1.0 / (2 * kPi * 1e-3)));
  CHECK(c["predicted_modulus_error_rel"].get<double>() <= 1e-3);  // the whole target (histories)
  CHECK(s["inputs"]["integrator"]["accuracy_rel"].get<double>() == 1e-3);
}

TEST_CASE("cvode with rtol = \"auto\": the chosen rtol is reported and meets the target",
          "[commands][simulate]") {
  const auto d = testing::fresh_dir("simulate_auto_rtol");
  const std::string dsr = "kind = \"dsr\"\nfreq_Hz = [1.0]\nstrain = 5e-5";
  const auto s =
      run(scenario(d, dsr, "kind = \"cvode\"\nrtol = \"auto\"\naccuracy_rel = 1e-3"), d / "cvode");
  const auto x = run(scenario(d, dsr, "kind = \"frequency\""), d / "exact");
  CHECK(s["inputs"]["integrator"]["rtol"] == "auto");
  CHECK(s["inputs"]["integrator"]["rtol_chosen"].get<double>() ==
        cvode_rtol_for(AccuracyTarget{0.05, 1e-3}, {1.0}));
  const auto& e = s["results"][0];
  const auto& r = x["results"][0];
  CHECK(std::abs(e["phase_deg"].get<double>() - r["phase_deg"].get<double>()) <= 0.05);
  CHECK(std::abs(e["Gstar_Pa"].get<double>() / r["Gstar_Pa"].get<double>() - 1) <= 1e-3);
}

TEST_CASE("creep with rtol = \"auto\" follows the closed-form Burgers compliance to the target",
          "[commands][simulate]") {
  // One Burgers law on every bond (alpha 1): the DEM compliance is the law's, ramp included, times
  // one geometric factor, so ratio_to_macro_ramped is constant up to the integration error, which
  // rtol = "auto" keeps within accuracy_rel = 1e-3 from the first output time on.
  const auto d = testing::fresh_dir("simulate_auto_creep_cvode");
  const auto s = run(scenario(d, "kind = \"creep\"\nstress_Pa = 1000.0\nduration_s = 100.0",
                              "kind = \"cvode\"\nrtol = \"auto\""),
                     d / "creep");
  const auto& r = s["results"];
  REQUIRE(r.size() == 21);
  double lo = 1e300, hi = 0.0;
  for (const auto& e : r) {
    const double q = e["ratio_to_macro_ramped"].get<double>();
    lo = std::min(lo, q);
    hi = std::max(hi, q);
  }
  INFO("ratio to the ramped closed form: " << lo << " .. " << hi);
  CHECK(hi / lo - 1.0 <= 1e-3);
}
