#include "vedem/calibrate/isotherm_grouping.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"

namespace vedem::calibrate {

bool IsothermGrouping::merged() const {
  for (const auto& g : groups)
    if (g.T_max_C > g.T_min_C) return true;
  return false;
}

IsothermGrouping group_isotherms(const std::vector<double>& T, double tol,
                                 const std::string& source, const std::string& what) {
  if (!std::isfinite(tol) || tol < 0.0)
    throw Error(what + " = " + format_value(tol) +
                " must be a finite temperature difference >= 0 C (0: every distinct temperature "
                "is its own isotherm)");
  std::map<double, int> count;  // distinct temperature -> points
  for (double t : T) ++count[t];
  IsothermGrouping out;
  std::map<double, std::size_t> group_of;  // distinct temperature -> group index
  double prev = 0.0;
  std::vector<double> sums;
  for (const auto& [t, n] : count) {
    if (out.groups.empty() || !(t - prev < tol)) {
      out.groups.push_back(IsothermGroup{t, t, t, 0});
      sums.push_back(0.0);
    }
    IsothermGroup& g = out.groups.back();
    g.T_max_C = t;
    g.n_points += n;
    sums.back() += t * n;
    group_of[t] = out.groups.size() - 1;
    prev = t;
  }
  for (std::size_t i = 0; i < out.groups.size(); ++i) {
    IsothermGroup& g = out.groups[i];
    if (g.T_max_C - g.T_min_C > 2.0 * tol) {
      std::string list;
      for (const auto& [t, n] : count)
        if (group_of[t] == i) list += (list.empty() ? "" : ", ") + format_value(t);
      throw Error((source.empty() ? std::string() : source + ": ") + "the temperatures " + list +
                  " C form one isotherm (neighbours closer than " + what + " = " +
                  format_value(tol) + " C) spanning " +
                  format_significant(g.T_max_C - g.T_min_C, 3) + " C, more than 2 x " + what +
                  ": no clear test temperature; give a tolerance larger than the spread within "
                  "one test and smaller than the gap between tests");
    }
    // One distinct temperature: exactly it (no rounding of the mean).
    g.label_C = g.T_max_C > g.T_min_C ? sums[i] / g.n_points : g.T_min_C;
  }
  out.label_of_point.reserve(T.size());
  for (double t : T) out.label_of_point.push_back(out.groups[group_of[t]].label_C);
  return out;
}

Dataset at_isotherm_labels(const Dataset& data, double tol, const std::string& what) {
  Dataset out = data;
  std::map<std::pair<std::string, int>, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < data.points.size(); ++i)
    groups[{data.points[i].material, static_cast<int>(data.points[i].kind)}].push_back(i);
  for (const auto& [key, idx] : groups) {
    std::vector<double> T;
    for (std::size_t i : idx) T.push_back(data.points[i].T_C);
    const IsothermGrouping g = group_isotherms(T, tol, data.source, what);
    for (std::size_t k = 0; k < idx.size(); ++k) out.points[idx[k]].T_C = g.label_of_point[k];
  }
  return out;
}

}  // namespace vedem::calibrate
