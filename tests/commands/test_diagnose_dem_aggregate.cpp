// `vedem diagnose --dem` with a solid truth (an elastic network behind a liquid GK baseline): the
// named cause is no_terminal_flow and, beside the DEM of the baseline and extended laws, the DEM of
// a two-phase specimen whose plateau is carried by an elastic aggregate skeleton
// (diagnose/dem/aggregate_phase.hpp, DemAggregateRun). The same truth behind a Burgers baseline,
// which cannot follow it: the aggregate-phase DEM must reach the factor over the baseline DEM the
// truth implies.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../diagnose/cases.hpp"
#include "diagnose_test_files.hpp"
#include "vedem/commands/diagnose.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"

using namespace vedem;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

using testing::TempDir;
using testing::to_csv;
using testing::write;

// A DSR scenario in the frequency domain with inertia around the given [specimen] table.
std::string dsr_scenario(const TempDir& d, const std::string& name, const std::string& specimen) {
  return testing::dem_scenario(d, name, specimen, "dsr", "kind = \"frequency\"\ninertia = true");
}

// A random (Laguerre) packing of 300 cells, 0.30-0.34 mm, in a 2.4 mm x 1.0 mm disc: a bonded
// coordination high enough (about 11) for a rigid skeleton at the default aggregate fraction.
const char* kRandomSpecimen =
    "[specimen]\nkind = \"random\"\ndiameter_m = 2.4e-3\nheight_m = 1.0e-3\nparticles = 300\n"
    "diameter_min_m = 0.3e-3\ndiameter_max_m = 0.34e-3\nseed = 1\ndensity_kg_m3 = 2000.0\n";

// The 148-particle cubic array of examples/diagnose_dem_lane1.toml, with an aggregate phase of 10 %
// of the volume: 15 scattered particles, far below site percolation (0.31 on a simple cubic
// lattice), so no skeleton spans the plates.
const char* kSparseCubicSpecimen =
    "[specimen]\nkind = \"cubic\"\ndiameter_m = 1.6e-3\nheight_m = 0.8e-3\nradius_m = 1e-4\n"
    "density_kg_m3 = 2000.0\n[[specimen.phases]]\nname = \"aggregate\"\nvolume_fraction = "
    "0.1\n";

struct Noise {
  const char* name;
  double G_pct, phase_deg;
};
const Noise kNoise[] = {{"low noise (0.5 %, 0.1 deg)", 0.5, 0.1},
                        {"high noise (2 %, 0.4 deg)", 2.0, 0.4}};

// Solid-truth data (tests/diagnose/cases.hpp: the binder spectrum without its free dashpot, 4
// temperatures x 2 replicates x 16 frequencies) written to dir/data.csv, and the options of a
// diagnosis of them against the named baseline (a GK law unless said) with the DEM scenario.
DiagnoseRunOptions solid_case(const TempDir& d, const Noise& n, const std::string& scenario,
                              testing::Generated* g, const std::string& model = "gk") {
  testing::CaseSpec c;
  c.truth = testing::solid_law();
  c.noise_G_pct = n.G_pct;
  c.noise_phase_deg = n.phase_deg;
  *g = testing::generate(c);
  write(d.file("data.csv"), to_csv(g->data));
  DiagnoseRunOptions o = testing::diagnose_options(d, model);
  o.dem_scenario = scenario;
  return o;
}

}  // namespace

TEST_CASE("run_diagnose --dem, solid truth: no_terminal_flow and the elastic aggregate phase",
          "[commands][diagnose][dem][aggregate]") {
  for (const auto& n : kNoise) {
    INFO(n.name);
    TempDir d("diag_agg_solid");
    testing::Generated g;
    const DiagnoseRunOptions o = solid_case(d, n, dsr_scenario(d, "dem.toml", kRandomSpecimen), &g);
    const DiagnoseRun run = run_diagnose(o);
    REQUIRE(!run.diagnosis.causes.empty());
    CHECK(run.diagnosis.causes.front().id == "no_terminal_flow");
    REQUIRE(run.diagnosis.extended.shear.is_solid());
    REQUIRE(run.dem);
    REQUIRE(run.dem->aggregate);
    const DemAggregateRun& a = *run.dem->aggregate;
    INFO(a.reason);
    REQUIRE(a.done);
    CHECK(a.fraction_source == "default");
    CHECK(a.volume_fraction == 0.85);
    // assign_phases_random lands within half a particle volume (~1/300 of the total here).
    CHECK(std::abs(a.volume_fraction_achieved - 0.85) < 0.01);
    // G*_ext = G_e + G*_L0 exactly (Prony round trip, ~1e-14 % measured).
    CHECK(a.decomposition.max_Gstar_pct < 1e-9);
    CHECK(a.decomposition.max_phase_deg < 1e-9);
    CHECK(a.G_e_Pa == Approx(run.diagnosis.extended.shear.equilibrium_modulus_Pa()));
    // c: positive (a rigid skeleton, the same at f_0 and f_0 / 100 to 1e-3), and at most 1: the
    // skeleton is a sub-network of the bonds, and with the spring E in every bond delta makes the
    // DEM give exactly E (the identity), so removing bonds can only lower it (Rayleigh).
    CHECK(a.percolates);
    CHECK(a.c > 0.0);
    CHECK(a.c <= 1.0 + 1e-9);
    CHECK(a.E_a_Pa == Approx(a.G_e_Pa / a.c).epsilon(1e-12));
    // The skeleton-mastic interaction is there (the skeleton is not deformed affinely), and the
    // mastic calibration reduces the largest departure from the extended law.
    CHECK(a.interaction.max_Gstar_pct > 0.0);
    CHECK(a.mastic_iterations >= 1);
    CHECK(a.mastic_calibration.max_Gstar_pct < a.interaction.max_Gstar_pct);
    // The gain the truth implies. The liquid GK baseline mimics the plateau within the data's
    // range (its free dashpot moves beyond the slowest retardation time; the macro errors of the
    // baseline and extended laws agree to the noise), so the truth implies a baseline-to-
    // aggregate-DEM factor of e_baseline / e_truth, about 1 here; as in tests/diagnose (check_gain)
    // the aggregate-phase DEM must come within 25 % of the truth's own error against the same
    // noisy data (the spread of a mean absolute error over 128 points is ~7 %), so
    // e_baseline / e_aggregate >= (e_baseline / e_truth) / 1.25. The aggregate DEM departs from
    // the extended law by its remaining interaction (mean ~0.05 % measured), far inside that.
    const auto& eb = run.dem->baseline.dem_vs_data;
    const auto& ea = a.run.dem_vs_data;
    const auto& et = g.truth_errors;
    CHECK(eb.Gstar_pct / ea.Gstar_pct >= eb.Gstar_pct / et.Gstar_pct / 1.25);
    CHECK(eb.phase_deg / ea.phase_deg >= eb.phase_deg / et.phase_deg / 1.25);
    CHECK(a.run.per_temperature.size() == 4);
    // diagnosis.json and report.md carry it beside the baseline and extended DEM runs.
    const auto j = nlohmann::json::parse(io::read_text_file(o.out_dir + "/diagnosis.json"));
    const auto& x = j["dem"]["extended_aggregate"];
    CHECK(x["done"].get<bool>());
    CHECK(x["volume_fraction"].get<double>() == 0.85);
    CHECK(x["c"].get<double>() == a.c);
    CHECK(x["E_a_Pa"].get<double>() == a.E_a_Pa);
    for (const char* k : {"decomposition", "interaction", "mastic_calibration", "errors",
                          "per_temperature", "mastic_law", "skeleton_bond_law", "delta"})
      CHECK(x.contains(k));
    CHECK(x["errors"]["Gstar_pct"].get<double>() == ea.Gstar_pct);
    CHECK(j["dem"]["gain"]["Gstar_pct"]["aggregate_phase"].get<double>() == ea.Gstar_pct);
    CHECK(j["dem"]["gain"]["Gstar_pct"]["before"].get<double>() == eb.Gstar_pct);
    CHECK(j["dem"].contains("baseline"));
    CHECK(j["dem"].contains("extended"));
    const std::string report = io::read_text_file(o.out_dir + "/report.md");
    CHECK_THAT(report, Contains("| T (C) | DEM baseline | DEM extended (solid law in every bond) | "
                                "DEM aggregate phase |"));
  }
}

TEST_CASE("run_diagnose --dem, solid truth behind a Burgers baseline: the gain the truth implies",
          "[commands][diagnose][dem][aggregate]") {
  // The same solid truth, now against a law that cannot follow it: one Kelvin element and a free
  // dashpot for a 14-element spectrum whose plateau shows inside the data (the phase of the 64 C
  // sweep falls toward low frequency by ~28 deg per decade). A liquid law with enough elements
  // would mimic the plateau with an ever stiffer dashpot (the first case); Burgers misses the
  // spectrum's breadth, so its error is tens of times the noise and the truth implies a large
  // factor, which the DEM of the extension, solid with the aggregate skeleton, must reach.
  for (const auto& n : kNoise) {
    INFO(n.name);
    TempDir d("diag_agg_burgers");
    testing::Generated g;
    const DiagnoseRunOptions o =
        solid_case(d, n, dsr_scenario(d, "dem.toml", kRandomSpecimen), &g, "burgers");
    const DiagnoseRun run = run_diagnose(o);
    const diagnose::Diagnosis& D = run.diagnosis;
    // The model-free plateau check sees the elastic network on the warmest sweep.
    CHECK(D.checks.plateau);
    CHECK(D.checks.plateau_T_C == 64.0);
    // Causes, as in tests/diagnose: the missing breadth first (it carries nearly all the misfit,
    // in reduced-frequency bands, and the extension has the spectrum's many elements), then
    // no_terminal_flow at the warmest sweep; the extended law is solid.
    REQUIRE(D.causes.size() >= 2);
    CHECK(D.causes.front().id == "missing_retardation_modes");
    CHECK(!D.causes.front().where.reduced_freq_Hz.empty());
    const auto ntf = std::find_if(D.causes.begin(), D.causes.end(), [](const diagnose::Cause& c) {
      return c.id == "no_terminal_flow";
    });
    REQUIRE(ntf != D.causes.end());
    CHECK(ntf->where.T_C == std::vector<double>{64.0});
    for (const auto& c : D.causes)  // nothing that is not in the truth
      CHECK((c.id == "missing_retardation_modes" || c.id == "no_terminal_flow"));
    REQUIRE(D.extended.shear.is_solid());
    CHECK(D.extended.shear.kelvin_count() >= 4);
    // The aggregate-phase DEM ran on a rigid skeleton.
    REQUIRE(run.dem);
    REQUIRE(run.dem->aggregate);
    const DemAggregateRun& a = *run.dem->aggregate;
    INFO(a.reason);
    REQUIRE(a.done);
    CHECK(a.percolates);
    CHECK(a.c > 0.0);
    // The gain. The truth implies e_baseline_DEM / e_truth (the truth's own error against the same
    // noisy data is the best any law can do); this case is built so that the factor is large
    // (measured 148 in |G*| and 258 in phase at the low noise, 37 and 65 at the high), and it must
    // be at least 3 in both so that the check below cannot pass without a gain. The aggregate-phase
    // DEM must reach it within the 25 % of the first case (the spread of a mean absolute error over
    // 128 points is ~7 %; the aggregate DEM departs from the extended law by the mastic
    // calibration's remainder, ~0.06 % mean).
    const auto& eb = run.dem->baseline.dem_vs_data;
    const auto& ea = a.run.dem_vs_data;
    const auto& et = g.truth_errors;
    const double implied_G = eb.Gstar_pct / et.Gstar_pct,
                 implied_phase = eb.phase_deg / et.phase_deg;
    INFO("baseline DEM " << eb.text() << "; aggregate DEM " << ea.text() << "; truth "
                         << et.text());
    CHECK(implied_G >= 3.0);
    CHECK(implied_phase >= 3.0);
    CHECK(eb.Gstar_pct / ea.Gstar_pct >= implied_G / 1.25);
    CHECK(eb.phase_deg / ea.phase_deg >= implied_phase / 1.25);
  }
}

TEST_CASE("run_diagnose --dem: an aggregate phase that does not percolate is reported, not run",
          "[commands][diagnose][dem][aggregate]") {
  TempDir d("diag_agg_sparse");
  testing::Generated g;
  const DiagnoseRunOptions o =
      solid_case(d, kNoise[0], dsr_scenario(d, "sparse.toml", kSparseCubicSpecimen), &g);
  const DiagnoseRun run = run_diagnose(o);
  REQUIRE(run.dem);
  REQUIRE(run.dem->aggregate);
  const DemAggregateRun& a = *run.dem->aggregate;
  CHECK(!a.done);
  CHECK(!a.percolates);
  CHECK(a.fraction_source == "scenario [[specimen.phases]] aggregate");
  CHECK(a.volume_fraction == 0.1);
  CHECK_THAT(a.reason, Contains("does not carry a plateau") && Contains("volume fraction 0.1") &&
                           Contains("--dem-aggregate-fraction"));
  const auto j = nlohmann::json::parse(io::read_text_file(o.out_dir + "/diagnosis.json"));
  const auto& x = j["dem"]["extended_aggregate"];
  CHECK(!x["done"].get<bool>());
  CHECK(x["reason"].get<std::string>() == a.reason);
  CHECK(!x.contains("errors"));
  CHECK(x["E_a_Pa"].is_null());
  CHECK(!j["dem"]["gain"]["Gstar_pct"].contains("aggregate_phase"));
  CHECK_THAT(io::read_text_file(o.out_dir + "/report.md"), Contains("Not run: the aggregate"));
}

TEST_CASE("run_diagnose: a bad --dem-aggregate-fraction is named and nothing is written",
          "[commands][diagnose][dem][aggregate]") {
  TempDir d("diag_agg_badfrac");
  testing::Generated g;
  DiagnoseRunOptions o = solid_case(d, kNoise[0], dsr_scenario(d, "dem.toml", kRandomSpecimen), &g);
  o.dem_aggregate_fraction = 1.2;
  CHECK_THROWS_WITH(run_diagnose(o),
                    Contains("--dem-aggregate-fraction = 1.2") && Contains("(0, 1)"));
  o.dem_aggregate_fraction = 0.0;
  CHECK_THROWS_WITH(run_diagnose(o), Contains("--dem-aggregate-fraction = 0 must lie in (0, 1)"));
  o.dem_aggregate_fraction = 0.5;
  o.dem_scenario.clear();
  CHECK_THROWS_WITH(run_diagnose(o), Contains("--dem-aggregate-fraction = 0.5 needs --dem"));
  CHECK(!fs::exists(o.out_dir));
}
