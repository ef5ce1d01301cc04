// [integrator] rtol = "auto" and mass_scale = "auto" with their accuracy keys: read, chosen by the
// rules of experiment/accuracy_target.hpp, echoed in JSON, and refused where they do not apply.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "vedem/core/error.hpp"
#include "vedem/scenario/scenario.hpp"

using namespace vedem;
using Catch::Matchers::Contains;

namespace {

const std::string kDsr =
    "[specimen]\nkind = \"cubic\"\n[material]\nfile = \"mat/gk.toml\"\n"
    "[test]\nkind = \"dsr\"\nfreq_Hz = [1.0, 0.1]\n";
const std::string kCreep =
    "[specimen]\nkind = \"cubic\"\n[material]\nfile = \"mat/gk.toml\"\n"
    "[test]\nkind = \"creep\"\nstress_Pa = 100.0\nduration_s = 10.0\n";

// Materials are not loaded: these rules do not depend on them.
Scenario parse(const std::string& text) {
  return parse_scenario(text, "case.toml", ".", ScenarioReadOptions{false});
}
std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("rtol = \"auto\" takes the rule's tolerance for the lowest frequency", "[scenario]") {
  const Scenario s = parse(kDsr +
                           "[integrator]\nkind = \"cvode\"\nrtol = \"auto\"\n"
                           "accuracy_deg = 0.1\naccuracy_rel = 2e-3\n");
  CHECK(s.integrator.rtol_auto);
  CHECK(s.integrator.rtol == cvode_rtol_for(AccuracyTarget{0.1, 2e-3}, {1.0, 0.1}));
  CHECK(s.integrator.rtol == cvode_rtol_for(AccuracyTarget{0.1, 2e-3}, {0.1}));
  const auto j = scenario_to_json(s)["integrator"];
  CHECK(j["rtol"] == "auto");
  CHECK(j["rtol_chosen"].get<double>() == s.integrator.rtol);
  CHECK(j["accuracy_deg"].get<double>() == 0.1);
  // Defaults: 0.05 deg, no |G*| target; a creep history: 1e-3 relative, no phase.
  const Scenario d = parse(kDsr + "[integrator]\nrtol = \"auto\"\n");
  CHECK(d.integrator.accuracy_deg == 0.05);
  CHECK_FALSE(d.integrator.accuracy_rel);
  const Scenario c = parse(kCreep + "[integrator]\nrtol = \"auto\"\n");
  CHECK(*c.integrator.accuracy_rel == 1e-3);
  CHECK(c.integrator.rtol == cvode_rtol_for(AccuracyTarget{std::nullopt, 1e-3}, {}));
  CHECK_FALSE(scenario_to_json(c)["integrator"].contains("accuracy_deg"));
}

TEST_CASE("mass_scale = \"auto\" is for the explicit integrator", "[scenario]") {
  const Scenario s = parse(kDsr + "[integrator]\nkind = \"explicit\"\nmass_scale = \"auto\"\n");
  CHECK(s.integrator.mass_scale_auto);
  CHECK(s.integrator.mass_scale == 1.0);  // the system is built at the physical masses
  CHECK(scenario_to_json(s)["integrator"]["mass_scale"] == "auto");
  const Scenario n = parse(kDsr + "[integrator]\nkind = \"explicit\"\nmass_scale = 400.0\n");
  CHECK_FALSE(n.integrator.mass_scale_auto);
  CHECK(n.integrator.mass_scale == 400.0);
}

TEST_CASE("auto values and accuracy keys: errors name the key, the value and the rule",
          "[scenario][errors]") {
  CHECK_THAT(error_of(kDsr + "[integrator]\nkind = \"cvode\"\nmass_scale = \"auto\"\n"),
             Contains("case.toml:10: [integrator] mass_scale = \"auto\" (density scaling, chosen "
                      "for the accuracy target) needs kind = \"explicit\", not kind = \"cvode\""));
  CHECK_THAT(error_of(kDsr + "[integrator]\nrtol = \"fast\"\n"),
             Contains("[integrator] rtol = \"fast\" must be \"auto\" or a number in (0, 1e-2]"));
  CHECK_THAT(error_of(kDsr + "[integrator]\nkind = \"explicit\"\nmass_scale = \"big\"\n"),
             Contains("mass_scale = \"big\" must be \"auto\" or a number"));
  CHECK_THAT(error_of(kDsr + "[integrator]\nrtol = 1e-6\naccuracy_deg = 0.05\n"),
             Contains("[integrator] accuracy_deg = 0.05 is not used with kind = \"cvode\" without "
                      "rtol = \"auto\" or mass_scale = \"auto\""));
  CHECK_THAT(error_of(kCreep + "[integrator]\nrtol = \"auto\"\naccuracy_deg = 0.05\n"),
             Contains("a history has no phase; its target is accuracy_rel"));
  CHECK_THAT(error_of(kDsr + "[integrator]\nrtol = \"auto\"\naccuracy_deg = 0.0\n"),
             Contains("accuracy_deg = 0 must be a phase error in (0, 10] deg"));
  CHECK_THAT(error_of(kDsr + "[integrator]\nrtol = \"auto\"\naccuracy_rel = 0.5\n"),
             Contains("accuracy_rel = 0.5 must be a relative error in (0, 0.1]"));
  CHECK_THAT(error_of(kDsr + "[integrator]\nkind = \"explicit\"\nrtol = \"auto\"\n"),
             Contains("rtol = \"auto\" is not used with kind = \"explicit\""));
}
