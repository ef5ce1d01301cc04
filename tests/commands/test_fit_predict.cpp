// vedem fit --predict: the fitted law predicts other measured points of the material (the TFHRC
// grading checks at 70-88 C), with the fit's own shift and with WLF, per temperature, the points
// beyond the fitted temperatures marked extrapolated.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "scratch_files.hpp"
#include "vedem/commands/fit.hpp"

using namespace vedem;

TEST_CASE("vedem fit --predict: the HTPG points of lane 1 from its sweep fit") {
  const std::string data = std::string(VEDEM_SOURCE_DIR) + "/data/";
  const auto dir = testing::fresh_dir("fit_predict");
  FitRunOptions o;
  o.data = data + "tfhrc_ptf_binders_lanes1-5.csv";
  o.fit.material = "ptf-lane-1";
  o.fit.model = "gk";
  o.fit.Tref_C = 46.0;
  o.fit.replicates = {1};
  o.predict = data + "tfhrc_ptf_htpg_lanes1-5.csv";
  o.plots = false;
  o.out_dir = dir.string();
  const FitRun run = run_fit(o);
  REQUIRE(run.prediction);
  const auto& P = *run.prediction;
  CHECK(P.points.size() == 7u);  // lane 1's rows of the file (3 replicates, 70-88 C)
  REQUIRE_FALSE(P.wlf_shift_name.empty());
  // 70, 76 and 82 C inside the fitted 10..82 C; 88 C beyond it.
  REQUIRE(P.per_temperature.size() == 4u);
  CHECK_FALSE(P.per_temperature[0].extrapolated);
  CHECK(P.per_temperature.back().T_C == Approx(88.0));
  CHECK(P.per_temperature.back().extrapolated);
  for (const auto& t : P.per_temperature) {
    CHECK(t.fit_shift.n > 0);
    CHECK(t.wlf_shift.n == t.fit_shift.n);
    // The law fitted at 1 % strain predicts the 10 % strain grading checks within 20 % |G*| and
    // 2 deg (measured: 4.7-16 %, 0.2-1.1 deg; larger errors would mean a wrong shift).
    CHECK(t.fit_shift.Gstar_pct < 20.0);
    CHECK(t.fit_shift.phase_deg < 2.0);
  }
  std::ifstream f(dir / "fit.json");
  const auto j = nlohmann::json::parse(f);
  CHECK(j["predicted"]["per_temperature"].size() == 4u);
  CHECK(j["predicted"]["fit_shift"].get<std::string>().find("table") == 0);
  CHECK(std::filesystem::exists(dir / "predicted_points.csv"));
}
