#include "vedem/io/vertical_shift.hpp"

#include <cmath>
#include <string>

#include "vedem/core/error.hpp"

namespace vedem::io {

void VerticalShift::validate(const char* what) const {
  const std::string w(what);
  if (T_C.empty()) throw Error(w + ": T_C is empty; it needs at least one temperature");
  if (T_C.size() != log10_bT.size())
    throw Error(w + ": T_C has " + std::to_string(T_C.size()) + " entries but log10_bT has " +
                std::to_string(log10_bT.size()) + "; they must match");
  for (std::size_t i = 0; i < T_C.size(); ++i) {
    require_finite(w + " T_C[" + std::to_string(i) + "]", T_C[i]);
    require_finite(w + " log10_bT[" + std::to_string(i) + "]", log10_bT[i]);
    if (i > 0 && !(T_C[i] > T_C[i - 1]))
      throw Error(w + ": T_C[" + std::to_string(i) + "] = " + format_value(T_C[i]) +
                  " must be greater than T_C[" + std::to_string(i - 1) +
                  "] = " + format_value(T_C[i - 1]));
  }
}

double VerticalShift::log10_bT_at(double T) const {
  require_finite("temperature T_C", T);
  if (T_C.empty()) return 0.0;
  if (T <= T_C.front()) return log10_bT.front();
  if (T >= T_C.back()) return log10_bT.back();
  std::size_t k = 0;
  while (T > T_C[k + 1]) ++k;
  const double w = (T - T_C[k]) / (T_C[k + 1] - T_C[k]);
  return log10_bT[k] + w * (log10_bT[k + 1] - log10_bT[k]);
}

double VerticalShift::bT(double T) const { return std::pow(10.0, log10_bT_at(T)); }

}  // namespace vedem::io
