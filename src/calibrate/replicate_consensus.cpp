#include "vedem/calibrate/replicate_consensus.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace vedem::calibrate {

namespace {

struct Offset {
  double log10_factor = 0.0;  // against the reference replicate
  double phase_deg = 0.0;
};

}  // namespace

std::vector<ReplicateOutlier> consensus_outliers(const ReplicateReport& report) {
  const double tol_d = std::log10(1.0 + report.options.tolerance_pct / 100.0);
  const double tol_e = report.options.phase_tolerance_deg;
  // Per temperature: every replicate's offset against the reference of that temperature.
  std::map<double, std::map<int, Offset>> by_T;
  for (const ReplicateComparison& c : report.comparisons) {
    auto& reps = by_T[c.T_C];
    reps[c.reference_rep];  // the reference itself, offset 0
    reps[c.rep] = Offset{std::log10(c.factor), c.phase_offset_deg};
  }
  const auto agree = [&](const Offset& a, const Offset& b) {
    return std::abs(a.log10_factor - b.log10_factor) <= tol_d &&
           std::abs(a.phase_deg - b.phase_deg) <= tol_e;
  };
  std::map<int, int> odd_count;      // temperatures where the replicate was outvoted
  std::map<int, int> present_count;  // temperatures with >= 3 replicates where it was measured
  std::map<int, ReplicateOutlier> out;
  for (const auto& [T, reps] : by_T) {
    if (reps.size() < 3) continue;
    for (const auto& [r, off] : reps) {
      ++present_count[r];
      bool agrees_with_any = false;
      for (const auto& [s, o] : reps)
        if (s != r && agree(off, o)) agrees_with_any = true;
      if (agrees_with_any) continue;
      bool others_agree = false;
      double sum_others = 0.0;
      int n_others = 0;
      for (auto a = reps.begin(); a != reps.end(); ++a) {
        if (a->first == r) continue;
        sum_others += a->second.log10_factor;
        ++n_others;
        for (auto b = std::next(a); b != reps.end(); ++b)
          if (b->first != r && agree(a->second, b->second)) others_agree = true;
      }
      if (!others_agree) continue;
      ++odd_count[r];
      const double factor = std::pow(10.0, off.log10_factor - sum_others / n_others);
      auto [it, fresh] = out.try_emplace(r);
      ReplicateOutlier& o = it->second;
      if (fresh) {
        o.rep = r;
        o.factor_min = o.factor_max = factor;
      }
      o.T_C.push_back(T);
      o.factor_min = std::min(o.factor_min, factor);
      o.factor_max = std::max(o.factor_max, factor);
    }
  }
  std::vector<ReplicateOutlier> list;
  for (auto& [r, o] : out) {
    if (odd_count[r] != present_count[r]) continue;  // agrees somewhere: not at fault everywhere
    std::ostringstream t;
    t << "replicate " << r << " disagrees with every other replicate at T =";
    for (double T : o.T_C) t << " " << T;
    t << " C, where the others agree among themselves; its " << report.modulus_symbol << " is "
      << o.factor_min << "-" << o.factor_max << " times their mean";
    o.text = t.str();
    list.push_back(o);
  }
  return list;
}

}  // namespace vedem::calibrate
