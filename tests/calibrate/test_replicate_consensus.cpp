// Tests of the consensus rule: which replicate the others outvote (replicate_consensus.hpp).
#include <catch2/catch.hpp>

#include "synthetic.hpp"
#include "vedem/calibrate/replicate_consensus.hpp"

using namespace vedem;
using namespace vedem::calibrate;

namespace {

// Replicate 1 at 10..82 C, replicates 2 and 3 at 58..82 C (the TFHRC layout), replicate 1 scaled
// by f1 where the others exist, replicate 3 by f3 everywhere.
Dataset layout(double f1, double f3, bool third = true) {
  const GKModel truth = testing::binder_truth();
  const ShiftFunction shift = ShiftFunction::wlf(64.0, 10.0, 100.0);
  Dataset d = testing::synthetic_sweeps(truth, shift, {10, 22, 34, 46}, 0.0, "syn", 1, 1.0);
  const auto add = [&](const Dataset& e) {
    for (auto m : e.points) {
      m.line = d.points.size() + 2;
      d.points.push_back(m);
    }
  };
  add(testing::synthetic_sweeps(truth, shift, {58, 70, 82}, 0.0, "syn", 1, f1));
  add(testing::synthetic_sweeps(truth, shift, {58, 70, 82}, 0.0, "syn", 2, 1.0));
  if (third) add(testing::synthetic_sweeps(truth, shift, {58, 70, 82}, 0.0, "syn", 3, f3));
  return d;
}

}  // namespace

TEST_CASE("The replicate the others outvote at every shared temperature is the outlier") {
  // Replicate 1 is the reference (measured at the most temperatures) and 1.6x too soft (factor
  // 1 / 1.6 against the others, who agree within 4 %, inside the 10 % tolerance).
  const ReplicateReport rep = analyse_replicates(layout(1.0 / 1.6, 1.04));
  REQUIRE(rep.reference_rep == 1);
  const auto out = consensus_outliers(rep);
  REQUIRE(out.size() == 1u);
  CHECK(out[0].rep == 1);
  CHECK(out[0].T_C.size() == 3u);
  // Against the mean of the others (1 and 1.04 in log): 1 / (1.6 sqrt(1.04)).
  CHECK(out[0].factor_min == Approx(1.0 / (1.6 * std::sqrt(1.04))).epsilon(1e-6));
  CHECK_THAT(out[0].text, Catch::Contains("replicate 1 disagrees with every other replicate"));
}

TEST_CASE("No outlier when the replicates agree, when only two exist, or when all disagree") {
  CHECK(consensus_outliers(analyse_replicates(layout(1.0, 1.05))).empty());
  // Two replicates: which one is wrong cannot be told.
  CHECK(consensus_outliers(analyse_replicates(layout(1.0 / 1.6, 1.0, false))).empty());
  // Three replicates each 30 % apart: no two agree, so nobody is outvoted.
  CHECK(consensus_outliers(analyse_replicates(layout(1.0 / 1.3, 1.3))).empty());
}
