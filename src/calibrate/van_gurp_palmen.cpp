#include "vedem/calibrate/van_gurp_palmen.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "polyfit.hpp"
#include "vedem/core/error.hpp"

namespace vedem::calibrate {

VgpCheck van_gurp_palmen(const std::vector<Isotherm>& isotherms,
                         const std::vector<double>& log10_bT, double tolerance_deg) {
  require_positive_finite("van Gurp-Palmen tolerance_deg", tolerance_deg);
  if (!log10_bT.empty() && log10_bT.size() != isotherms.size())
    throw Error("van Gurp-Palmen: " + std::to_string(log10_bT.size()) + " vertical shifts for " +
                std::to_string(isotherms.size()) + " isotherms");
  std::vector<std::size_t> order(isotherms.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return isotherms[a].T_C < isotherms[b].T_C; });
  std::vector<detail::Curve> q;
  for (std::size_t i : order) {
    std::vector<double> y, p;
    const double b = log10_bT.empty() ? 0.0 : log10_bT[i];
    for (const auto& pt : isotherms[i].points) {
      y.push_back(std::log10(pt.modulus_Pa) - b);
      p.push_back(pt.phase_deg);
    }
    q.push_back(detail::make_curve(y, p, 0));
  }
  VgpCheck c;
  c.tolerance_deg = tolerance_deg;
  for (std::size_t k = 0; k + 1 < q.size(); ++k) {
    VgpPair pr;
    pr.T_cold_C = isotherms[order[k]].T_C;
    pr.T_warm_C = isotherms[order[k + 1]].T_C;
    const double lo = std::max(q[k].lo, q[k + 1].lo), hi = std::min(q[k].hi, q[k + 1].hi);
    pr.overlap = hi > lo;
    if (pr.overlap) {
      pr.log10G_lo = lo;
      pr.log10G_hi = hi;
      double ss = 0.0;
      const int M = 64;
      for (int i = 0; i < M; ++i) {
        const double y = lo + (i + 0.5) * (hi - lo) / M;
        const double d = q[k](y) - q[k + 1](y);
        ss += d * d / M;
        pr.max_deg = std::max(pr.max_deg, std::abs(d));
      }
      pr.rms_deg = std::sqrt(ss);
      c.worst_rms_deg = std::max(c.worst_rms_deg, pr.rms_deg);
    }
    c.pairs.push_back(pr);
  }
  int gaps = 0;
  for (const auto& p : c.pairs) gaps += p.overlap ? 0 : 1;
  c.acceptable = c.worst_rms_deg <= tolerance_deg;
  char buf[300];
  std::snprintf(
      buf, sizeof buf,
      "van Gurp-Palmen: adjacent isotherms disagree in phase at equal |G*| by at most %.3g deg "
      "rms (tolerance %.3g deg): TTS %s%s",
      c.worst_rms_deg, tolerance_deg, c.acceptable ? "acceptable" : "NOT acceptable",
      gaps ? " (some pairs share no |G*| range and were not compared)" : "");
  c.verdict = buf;
  return c;
}

}  // namespace vedem::calibrate
