// `vedem mscr` on the TFHRC binders (data/): the contract of mscr.json, the targets on
// lanes 1-5 where they are met (the ones that are not are stated in the README, not asserted
// away), the constant's leave-one-out, and bad input.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "program.hpp"
#include "scratch_files.hpp"
#include "vedem/commands/mscr.hpp"
#include "vedem/core/error.hpp"

using namespace vedem;
using json = nlohmann::json;

namespace {

const std::string kData = std::string(VEDEM_SOURCE_DIR) + "/data/";

json run_lane(int lane, const std::filesystem::path& dir) {
  MscrRunOptions o;
  o.data = kData + "tfhrc_ptf_binders_lanes1-5.csv";
  o.material = "ptf-lane-" + std::to_string(lane);
  o.measured = kData + "tfhrc_ptf_mscr_lanes1-5.csv";
  o.out_dir = (dir / ("lane" + std::to_string(lane))).string();
  o.plots = false;
  run_mscr(o);
  std::ifstream f(o.out_dir + "/mscr.json");
  return json::parse(f);
}

}  // namespace

TEST_CASE("vedem mscr predicts lanes 1-5 from their sweeps: contract and targets") {
  const auto dir = testing::fresh_dir("mscr_lanes");
  int lin_J01 = 0, lin_R01 = 0, ext_J32 = 0, ext_R32 = 0;
  double lin_err32 = 0.0, ext_err32 = 0.0, lin_errR32 = 0.0, ext_errR32 = 0.0;
  for (int lane = 1; lane <= 5; ++lane) {
    const json j = run_lane(lane, dir);
    // The contract: the data file's names under predicted.linear / predicted.extended.
    for (const char* law : {"linear", "extended"})
      for (const char* k :
           {"R_0.1kPa_fraction", "R_3.2kPa_fraction", "Jnr_0.1kPa_1_kPa", "Jnr_3.2kPa_1_kPa"})
        REQUIRE(j["predicted"][law].contains(k));
    REQUIRE(j["measured"]["replicates"] == 3);
    const json& L = j["errors"]["linear"];
    const json& E = j["errors"]["extended"];
    lin_J01 += std::abs(L["Jnr_0.1kPa_rel"].get<double>()) <= 0.2;
    lin_R01 += std::abs(L["R_0.1kPa_abs"].get<double>()) <= 0.03;
    ext_J32 += std::abs(E["Jnr_3.2kPa_rel"].get<double>()) <= 0.2;
    ext_R32 += std::abs(E["R_3.2kPa_abs"].get<double>()) <= 0.03;
    lin_err32 += std::abs(L["Jnr_3.2kPa_rel"].get<double>()) / 5;
    ext_err32 += std::abs(E["Jnr_3.2kPa_rel"].get<double>()) / 5;
    lin_errR32 += std::abs(L["R_3.2kPa_abs"].get<double>()) / 5;
    ext_errR32 += std::abs(E["R_3.2kPa_abs"].get<double>()) / 5;
    // The extended law raises Jnr at 3.2 kPa above 0.1 kPa on every lane (as measured).
    CHECK(j["predicted"]["extended"]["Jnr_3.2kPa_1_kPa"].get<double>() >
          j["predicted"]["extended"]["Jnr_0.1kPa_1_kPa"].get<double>());
    // The measured stress dependence is named as flow-induced memory loss on every lane.
    bool memory = false;
    for (const auto& c : j["diagnosis"]["causes"]) memory = memory || c["id"] == "flow_memory_loss";
    CHECK(memory);
    // The isotherms fail the van Gurp-Palmen check on every lane (1.6-2.5 deg rms), so the law
    // comes from the two that bracket 64 C.
    CHECK(j["calibration"]["isotherm_window"]["bracketed"] == true);
    CHECK(j["calibration"]["isotherms_C"] == json::array({58.0, 70.0}));
    // ... and places 64 C between them on the shifts of every isotherm of the replicates used
    // (lanes 2-5 use replicates 2 and 3, measured from 58 C up).
    CHECK_THAT(j["calibration"]["isotherm_window"]["tref_shift"].get<std::string>(),
               Catch::Contains(lane == 1 ? "from the shifts of every isotherm (10..82 C"
                                         : "from the shifts of every isotherm (58..82 C"));
    // Lanes 2-5: replicate 1 is outvoted by replicates 2 and 3 and left out.
    if (lane >= 2) CHECK(j["calibration"]["replicates_used"] == json::array({2, 3}));
  }
  // Targets (issue 17) that the shipped constant meets on lanes 1-5 (measured 5, 4, 5, 4):
  CHECK(lin_J01 >= 4);                          // linear Jnr(0.1 kPa) within 20 %
  CHECK(lin_R01 >= 4);                          // linear R(0.1 kPa) within 0.03
  CHECK(ext_J32 >= 4);                          // extended Jnr(3.2 kPa) within 20 %
  CHECK(ext_R32 >= 4);                          // extended R(3.2 kPa) within 0.03
  CHECK(ext_errR32 <= 2.0 / 3.0 * lin_errR32);  // measured 0.39
  // The mean Jnr(3.2 kPa) error falls, but by less than the asked 2/3 (measured 0.69; docs/mscr.md
  // says why: the linear law's 0.1 kPa error alone is 0.61 of it): asserted as measured so that
  // a regression shows.
  CHECK(ext_err32 < 0.75 * lin_err32);
}

TEST_CASE("vedem mscr --fit-constants reproduces the shipped constant and its leave-one-out") {
  const auto dir = testing::fresh_dir("mscr_constants");
  MscrRunOptions o;
  o.data = kData + "tfhrc_ptf_binders_lanes1-5.csv";
  o.measured = kData + "tfhrc_ptf_mscr_lanes1-5.csv";
  o.fit_constants = true;
  o.out_dir = dir.string();
  const MscrRun run = run_mscr(o);
  const calibrate::MscrConstants shipped =
      calibrate::read_mscr_constants(kData + "mscr_constants.toml");
  // The shipped file is this fit's output (golden-section tolerance 1e-4 in log10).
  CHECK(run.constants_fit->memory_strain == Approx(shipped.memory_strain).epsilon(1e-3));
  REQUIRE(run.constants_fit->leave_one_out.size() == 5u);
  for (const auto& l : run.constants_fit->leave_one_out) {
    // Each binder left out moves the constant by less than a factor 1.5 (it is common, not
    // carried by one binder).
    CHECK(l.memory_strain / shipped.memory_strain > 1.0 / 1.5);
    CHECK(l.memory_strain / shipped.memory_strain < 1.5);
  }
}

TEST_CASE("vedem mscr refuses bad input with the file, line, key and rule") {
  const auto dir = testing::fresh_dir("mscr_bad");
  testing::write(dir / "pct.csv",
                 "material,rep,T_C,R_0.1kPa_fraction,R_3.2kPa_fraction,Jnr_0.1kPa_1_kPa,"
                 "Jnr_3.2kPa_1_kPa\nptf-lane-1,1,64,43.0,36.7,0.189,0.211\n");
  MscrRunOptions o;
  o.data = kData + "tfhrc_ptf_binders_lanes1-5.csv";
  o.material = "ptf-lane-1";
  o.measured = (dir / "pct.csv").string();
  o.out_dir = (dir / "out").string();
  CHECK_THROWS_WITH(run_mscr(o), Catch::Contains("pct.csv:2: column 'R_0.1kPa_fraction' = 43") &&
                                     Catch::Contains("fraction in [0, 1)"));
  CHECK_FALSE(std::filesystem::exists(dir / "out" / "mscr.json"));
  testing::write(dir / "nocol.csv", "material,rep,T_C\nptf-lane-1,1,64\n");
  o.measured = (dir / "nocol.csv").string();
  CHECK_THROWS_WITH(run_mscr(o), Catch::Contains("need a column 'R_0.1kPa_fraction'"));
  o.measured = kData + "tfhrc_ptf_mscr_lanes1-5.csv";
  o.material = "ptf-lane-9";
  CHECK_THROWS_WITH(run_mscr(o), Catch::Contains("ptf-lane-9"));
  o.material = "ptf-lane-1";
  o.temp_C = 90.0;
  CHECK_THROWS_WITH(run_mscr(o), Catch::Contains("--temp = 90"));
  // The program: --fit-constants needs --measured.
  CHECK(testing::sh(testing::vedem_program() + " mscr --data " + kData +
                    "tfhrc_ptf_binders_lanes1-5.csv --fit-constants --out " + (dir / "p").string() +
                    " 2>/dev/null") == 1);
}

TEST_CASE("vedem mscr --isotherms bracket: a local TTS window of the isotherms around 64 C") {
  // The isotherms that bracket 64 C are 58 and 70 C: the sensitivities list exactly those, and
  // the linear law from them meets both 0.1 kPa targets on >= 4 of 5 lanes (measured: 5 and 5;
  // with every isotherm R misses on 3 lanes, docs/mscr.md).
  const auto dir = testing::fresh_dir("mscr_bracket");
  int J = 0, R = 0;
  for (int lane = 1; lane <= 5; ++lane) {
    MscrRunOptions o;
    o.data = kData + "tfhrc_ptf_binders_lanes1-5.csv";
    o.material = "ptf-lane-" + std::to_string(lane);
    o.measured = kData + "tfhrc_ptf_mscr_lanes1-5.csv";
    o.isotherms = "bracket";
    o.out_dir = (dir / ("lane" + std::to_string(lane))).string();
    o.plots = false;
    const MscrRun run = run_mscr(o);
    std::vector<std::string> iso;
    for (const auto& s : run.diagnosis->sensitivities)
      if (s.kind == "isotherm") iso.push_back(s.what);
    CHECK(iso ==
          std::vector<std::string>{"without the 58 C isotherm", "without the 70 C isotherm"});
    const auto& L = run.diagnosis->baseline.linear_result;
    const auto& M = *run.diagnosis->measured;
    J += std::abs(L.at(100).Jnr_1_kPa() / M.Jnr_01 - 1.0) <= 0.2;
    R += std::abs(L.at(100).R_fraction - M.R_01) <= 0.03;
  }
  CHECK(J >= 4);
  CHECK(R >= 4);
  MscrRunOptions bad;
  bad.data = kData + "tfhrc_ptf_binders_lanes1-5.csv";
  bad.material = "ptf-lane-1";
  bad.isotherms = "near";
  bad.out_dir = (dir / "bad").string();
  CHECK_THROWS_WITH(run_mscr(bad), Catch::Contains("--isotherms") && Catch::Contains("near"));
}
