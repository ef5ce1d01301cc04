#include "vedem/experiment/accuracy_target.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"

namespace vedem {

namespace {
struct LawPoint {
  double freq_Hz, per_rtol;
};
// Largest error / rtol measured at each frequency (docs/DESIGN.md section 2, "CVODE at the
// target"), rounded up.
// Measured (rtol 1e-6 .. 3e-4; seed 002 specimen, 3642 particles, and its 500-particle version):
//   phase [deg]: 0.01 Hz 1.3e4 - 2.3e4 (3642), 1.8e3 - 3.1e3 (500); 1 Hz 140 - 420, 230 - 260;
//                100 Hz 65 - 100, 40 - 270 (1e-6 and 1e-5: the reading floor of ~2e-4 deg)
//   |G*| [-]:    0.01 Hz 15 - 174, 7.7 - 29; 1 Hz 0.2 - 24, 0.3 - 8.8; 100 Hz 0.1 (3e-4), 0.04 -
//   0.13
//                (below: the reading floor of ~1.5e-5)
constexpr std::array<LawPoint, 3> kPhaseLaw{{{0.01, 24000.0}, {1.0, 450.0}, {100.0, 110.0}}};
constexpr std::array<LawPoint, 3> kRelLaw{{{0.01, 180.0}, {1.0, 25.0}, {100.0, 1.0}}};
// Creep J(t) read from t1 = 1e-3 s (ramp 1e-3 s) to 1e4 s, tolerance scales from the strain at t1
// (500-particle specimen, against rtol 1e-9): 1.05 (rtol 1e-3), 2.7 (1e-4), 5.7 (1e-5), 10 (1e-6).
constexpr double kHistoryLaw = 6.0;

double interpolate(const std::array<LawPoint, 3>& law, double f) {
  if (f <= law.front().freq_Hz) return law.front().per_rtol;
  if (f >= law.back().freq_Hz) return law.back().per_rtol;
  for (std::size_t i = 1; i < law.size(); ++i)
    if (f <= law[i].freq_Hz) {
      const double x =
          std::log(f / law[i - 1].freq_Hz) / std::log(law[i].freq_Hz / law[i - 1].freq_Hz);
      return std::exp((1.0 - x) * std::log(law[i - 1].per_rtol) + x * std::log(law[i].per_rtol));
    }
  return law.back().per_rtol;
}
}  // namespace

void AccuracyTarget::validate() const {
  if (!phase_deg && !rel)
    throw Error("AccuracyTarget: neither phase_deg nor rel is set (an \"auto\" value needs one)");
  if (phase_deg && !(*phase_deg > 0.0 && std::isfinite(*phase_deg)))
    throw Error("AccuracyTarget::phase_deg = " + format_value(*phase_deg) +
                " must be positive and finite");
  if (rel && !(*rel > 0.0 && *rel < 1.0))
    throw Error("AccuracyTarget::rel = " + format_value(*rel) + " must be in (0, 1)");
}

double cvode_phase_error_per_rtol_deg(double f) {
  require_positive_finite("freq_Hz", f);
  return interpolate(kPhaseLaw, f);
}

double cvode_modulus_error_per_rtol(double f) {
  require_positive_finite("freq_Hz", f);
  return interpolate(kRelLaw, f);
}

double cvode_history_error_per_rtol() { return kHistoryLaw; }

double cvode_rtol_for(const AccuracyTarget& target, const std::vector<double>& freq_Hz) {
  target.validate();
  double rtol = 1e-3;
  if (freq_Hz.empty()) {
    if (!target.rel)
      throw Error("cvode_rtol_for: a creep or relaxation history needs a relative target (rel)");
    rtol = *target.rel / cvode_history_error_per_rtol();
  } else {
    for (double f : freq_Hz) {
      if (target.phase_deg)
        rtol = std::min(rtol, *target.phase_deg / cvode_phase_error_per_rtol_deg(f));
      if (target.rel) rtol = std::min(rtol, *target.rel / cvode_modulus_error_per_rtol(f));
    }
  }
  return std::clamp(kCvodeAccuracyBudget * rtol, 1e-9, kCvodeMaxAutoRtol);
}

}  // namespace vedem
