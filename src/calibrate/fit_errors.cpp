#include "vedem/calibrate/fit_errors.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vedem::calibrate {

void ErrorAccumulator::add(double Gm, double Gf, double pm, double pf) {
  const double eG = std::abs(Gm - Gf) / Gm * 100.0;
  const double eD = std::abs(pm - pf);
  ++n_;
  sG_ += eG;
  sP_ += eD / pm * 100.0;
  sD_ += eD;
  mG_ = std::max(mG_, eG);
  mD_ = std::max(mD_, eD);
}

ErrorSummary ErrorAccumulator::summary() const {
  ErrorSummary s;
  s.n = n_;
  if (n_ == 0) return s;
  s.Gstar_pct = sG_ / n_;
  s.phase_pct = sP_ / n_;
  s.phase_deg = sD_ / n_;
  s.max_Gstar_pct = mG_;
  s.max_phase_deg = mD_;
  return s;
}

std::string ErrorSummary::text(const char* symbol) const {
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "%s %.3g %% (max %.3g %%), phase %.3g %% / %.3g deg (max %.3g deg), n = %d", symbol,
                Gstar_pct, max_Gstar_pct, phase_pct, phase_deg, max_phase_deg, n);
  return buf;
}

}  // namespace vedem::calibrate
