// The guard that no NaN or inf is written as a result (run/finite_results.hpp).
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "vedem/core/error.hpp"
#include "vedem/run/finite_results.hpp"

using namespace vedem;
using Catch::Matchers::Contains;

TEST_CASE("finite results: a NaN or inf in a JSON result names its key path", "[finite][json]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  nlohmann::json j = {{"command", "curve"},
                      {"Tref_C", nullptr},
                      {"points", {{{"omega_rad_s", 1.0}}, {{"omega_rad_s", 2.0}}}}};
  CHECK(first_non_finite(j).empty());
  CHECK_NOTHROW(require_finite_json(j, "out/fit.json"));  // null is not a number
  j["points"][1]["omega_rad_s"] = nan;
  CHECK(first_non_finite(j) == "points[1].omega_rad_s");
  CHECK_THROWS_WITH(require_finite_json(j, "out/fit.json"),
                    Contains("out/fit.json: points[1].omega_rad_s = nan is not finite"));
  nlohmann::ordered_json o;
  o["errors"]["overall"]["Gstar_pct"] = -inf;
  CHECK_THROWS_WITH(require_finite_json(o, "s.json"),
                    Contains("s.json: errors.overall.Gstar_pct = -inf is not finite"));
}

TEST_CASE("finite results: a nan or inf field in a CSV result names line and column",
          "[finite][csv]") {
  CHECK_NOTHROW(require_finite_csv("freq_Hz,name\n1,infant\n2,nancy\n", "c.csv"));
  CHECK_THROWS_WITH(require_finite_csv("freq_Hz,omega_rad_s\n1,6.28\n1e308,inf\n", "c.csv"),
                    Contains("c.csv:3: omega_rad_s = inf is not finite"));
  CHECK_THROWS_WITH(require_finite_csv("a,b\n-nan,1\n", "c.csv"),
                    Contains("c.csv:2: a = -nan is not finite"));
  CHECK_THROWS_WITH(require_finite_csv("a,b\n1,-Infinity\n", "c.csv"), Contains("c.csv:2: b"));
}
