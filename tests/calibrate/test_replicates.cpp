// Tests of the replicate analysis: synthetic replicates and the shipped TFHRC data.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "synthetic.hpp"
#include "vedem/calibrate/replicates.hpp"

using namespace vedem;
using namespace vedem::calibrate;

namespace {
const std::string kTfhrc = std::string(VEDEM_SOURCE_DIR) + "/data/tfhrc_ptf_binders_lanes1-5.csv";

// Adds independent, uniformly distributed pseudo-random noise (a fixed-seed LCG, so the test is
// deterministic): half-widths a in log10|G*| and p in degrees (standard deviations a/sqrt 3, p/sqrt
// 3).
void add_noise(Dataset& d, double a, double p, unsigned seed) {
  unsigned long long x = seed;
  auto uniform = [&x]() {  // in [-1, 1)
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(x >> 11) / static_cast<double>(1ULL << 52) - 1.0;
  };
  for (auto& m : d.points) {
    m.modulus_Pa *= std::pow(10.0, a * uniform());
    m.phase_deg += p * uniform();
  }
}
}  // namespace

TEST_CASE("replicates: a factor-1.5 replicate is found, a 2 % one is not", "[replicates]") {
  const GKModel truth = testing::binder_truth();
  const ShiftFunction wlf = ShiftFunction::wlf(46, 10, 120);
  Dataset d = testing::synthetic_sweeps(truth, wlf, testing::tfhrc_temps(), 0.0, "m", 1);
  Dataset r2 = testing::synthetic_sweeps(truth, wlf, {58, 70, 82}, 0.0, "m", 2, 1.5);
  Dataset r3 = testing::synthetic_sweeps(truth, wlf, {58, 70, 82}, 0.0, "m", 3, 1.02);
  add_noise(d, 0.002, 0.05, 1);
  add_noise(r2, 0.002, 0.05, 2);
  add_noise(r3, 0.002, 0.05, 3);
  d.points.insert(d.points.end(), r2.points.begin(), r2.points.end());
  d.points.insert(d.points.end(), r3.points.begin(), r3.points.end());

  const ReplicateReport rep = analyse_replicates(d);
  CHECK(rep.has_replicates);
  CHECK(rep.reference_rep == 1);  // measured at the most temperatures
  CHECK(rep.replicates == std::vector<int>{1, 2, 3});
  // The noise has standard deviation 0.002/sqrt 3 (0.05/sqrt 3 deg) per point. The estimate pools
  // 9 replicate pairs x 30 degrees of freedom, so its relative standard error is about
  // 1/sqrt(2 x 270) = 4 %; 15 % is 3.5 standard errors.
  CHECK(rep.sigma_log10G == Approx(0.002 / std::sqrt(3.0)).epsilon(0.15));
  CHECK(rep.sigma_phase_deg == Approx(0.05 / std::sqrt(3.0)).epsilon(0.15));
  REQUIRE(rep.comparisons.size() == 6);
  REQUIRE(rep.findings.size() == 1);
  const ReplicateFinding& f = rep.findings[0];
  CHECK(f.rep == 2);
  CHECK(f.reference_rep == 1);
  CHECK(f.T_C == std::vector<double>{58, 70, 82});
  // The mean of 31 noisy ratios: standard error 0.0016 sqrt(2/31) = 4e-4 in log10, i.e. 1e-3.
  CHECK(f.factor_min == Approx(1.5).epsilon(4e-3));
  CHECK(f.factor_max == Approx(1.5).epsilon(4e-3));
  CHECK_THAT(f.text, Catch::Contains("replicate 2 disagrees with replicate 1 at T = 58, 70, 82 C"));
  for (const auto& c : rep.comparisons)
    if (c.rep == 3) {
      CHECK(c.factor == Approx(1.02).epsilon(4e-3));
      CHECK_FALSE(c.disagrees());  // statistically real, but below the 10 % tolerance
    }
}

TEST_CASE("replicates: pure noise is not reported as agreement", "[replicates]") {
  // Three replicates of the same sweeps, each point scattered by up to a factor 10^1.2 = 16 and
  // 20 deg: a scatter far above the 10 % / 1 deg tolerance, in which no offset is significant.
  const GKModel truth = testing::binder_truth();
  const ShiftFunction wlf = ShiftFunction::wlf(46, 10, 120);
  Dataset d = testing::synthetic_sweeps(truth, wlf, {58, 70, 82}, 0.0, "m", 1);
  for (int r = 2; r <= 3; ++r) {
    Dataset x = testing::synthetic_sweeps(truth, wlf, {58, 70, 82}, 0.0, "m", r);
    d.points.insert(d.points.end(), x.points.begin(), x.points.end());
  }
  add_noise(d, 1.2, 20.0, 5);
  for (auto& m : d.points) m.phase_deg = std::min(89.0, std::max(1.0, m.phase_deg));
  const ReplicateReport rep = analyse_replicates(d);
  CHECK(rep.has_replicates);
  CHECK(rep.scatter_exceeds_tolerance);
  CHECK(std::pow(10.0, rep.sigma_log10G) - 1.0 > 1.0);  // over 100 %
  CHECK_THAT(rep.summary(),
             Catch::Contains("do not agree") && !Catch::Contains("all replicates agree"));

  // The same replicates with a scatter of 0.5 % / 0.05 deg agree, and say so.
  Dataset q = testing::synthetic_sweeps(truth, wlf, {58, 70, 82}, 0.0, "m", 1);
  for (int r = 2; r <= 3; ++r) {
    Dataset x = testing::synthetic_sweeps(truth, wlf, {58, 70, 82}, 0.0, "m", r);
    q.points.insert(q.points.end(), x.points.begin(), x.points.end());
  }
  add_noise(q, 0.002, 0.05, 6);
  const ReplicateReport ok = analyse_replicates(q);
  CHECK_FALSE(ok.scatter_exceeds_tolerance);
  CHECK_THAT(ok.summary(), Catch::Contains("all replicates agree within 10 % and 1 deg"));
}

TEST_CASE("replicates: without replicates there is no scatter and nothing to report",
          "[replicates]") {
  const Dataset d =
      testing::synthetic_sweeps(testing::binder_truth(), ShiftFunction::wlf(46, 10, 120), {10, 22});
  const ReplicateReport r = analyse_replicates(d);
  CHECK_FALSE(r.has_replicates);
  CHECK(r.sigma_log10G == 0.0);
  CHECK(r.findings.empty());
  CHECK_THAT(r.summary(), Catch::Contains("no temperature has two or more replicates"));
}

TEST_CASE("replicates: the TFHRC replicates 2-3 at 58-82 C that disagree with replicate 1",
          "[replicates][tfhrc]") {
  const Dataset all = read_dataset(kTfhrc);
  struct Expect {
    const char* lane;
    bool flagged;
    double fmin, fmax;  // range of the per-temperature factors of reps 2 and 3 (measured)
  };
  // Measured once and rounded outwards by 0.01: these are the data's own numbers.
  const Expect expect[] = {{"ptf-lane-1", false, 1.0, 1.08},
                           {"ptf-lane-2", true, 1.14, 1.28},
                           {"ptf-lane-3", true, 1.35, 1.45},
                           {"ptf-lane-4", true, 1.56, 1.91},
                           {"ptf-lane-5", true, 1.23, 1.35}};
  for (const auto& e : expect) {
    INFO(e.lane);
    const ReplicateReport r = analyse_replicates(all.select(e.lane));
    INFO(r.summary());
    CHECK(r.has_replicates);
    CHECK(r.reference_rep == 1);
    // The noise estimate: scatter of replicate differences once their offset is removed.
    CHECK(r.sigma_log10G > 0.0005);
    CHECK(r.sigma_log10G < 0.005);  // under 1.2 % in |G*|
    CHECK(r.sigma_phase_deg > 0.02);
    CHECK(r.sigma_phase_deg < 0.25);
    REQUIRE(r.comparisons.size() == 6);  // reps 2 and 3 at 58, 70, 82 C
    for (const auto& c : r.comparisons) {
      CHECK(c.factor >= e.fmin);
      CHECK(c.factor <= e.fmax);
    }
    if (!e.flagged) {
      CHECK(r.findings.empty());
      continue;
    }
    REQUIRE(r.findings.size() == 2);
    for (const auto& f : r.findings) {
      CHECK((f.rep == 2 || f.rep == 3));
      CHECK(f.reference_rep == 1);
      CHECK(f.T_C == std::vector<double>{58, 70, 82});
    }
  }
  // Lane 4, replicate 2: up to a factor 1.9 over replicate 1 (1.93 at single frequencies).
  const ReplicateReport r4 = analyse_replicates(all.select("ptf-lane-4"));
  CHECK(r4.findings[0].rep == 2);
  CHECK(r4.findings[0].factor_max == Approx(1.90).margin(0.01));
  CHECK(r4.findings[0].point_factor_max == Approx(1.93).margin(0.01));
}
