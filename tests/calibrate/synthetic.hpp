// Test helpers: synthetic data from a known GK law with known shift factors.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "vedem/calibrate/dataset.hpp"
#include "vedem/rheology/gk_model.hpp"
#include "vedem/rheology/shift.hpp"

namespace vedem::testing {

// A binder-like GK law with a smooth spectrum: 20 Kelvin elements two per decade (tau 1e-6 to
// 3e3 s) whose compliance grows ever faster with tau, so the phase rises from about 20 deg
// (glassy side) to 90 deg (flow), like the TFHRC binders.
inline GKModel binder_truth() {
  std::vector<KelvinElement> k;
  for (int j = 0; j < 20; ++j) {
    const double i = 0.5 * j;
    const double tau = std::pow(10.0, -6.0 + i),
                 J = 0.5e-9 * std::pow(10.0, 0.3 * i + 0.03 * i * i);
    k.push_back(KelvinElement{1.0 / J, tau / J});
  }
  return GKModel::generalized_kelvin(1e9, 3e7, k);
}

// Isotherms at `temps` with 31 frequencies from 0.1 to 100 rad/s (like the TFHRC sweeps):
// |G*| = bT(T) |G*_truth(aT(T) w)|, phase of the truth; log10 bT = vslope (T - Tref).
inline calibrate::Dataset synthetic_sweeps(const GKModel& truth, const ShiftFunction& shift,
                                           const std::vector<double>& temps, double vslope = 0.0,
                                           const std::string& material = "syn", int rep = 1,
                                           double factor = 1.0) {
  calibrate::Dataset d;
  d.source = "synthetic";
  std::size_t line = 2;
  for (double T : temps)
    for (int i = 0; i < 31; ++i) {
      calibrate::Measurement m;
      m.material = material;
      m.rep = rep;
      m.T_C = T;
      m.omega_rad_s = std::pow(10.0, -1.0 + 0.1 * i);
      const double wr = shift.aT(T) * m.omega_rad_s;
      m.modulus_Pa =
          factor * std::pow(10.0, vslope * (T - shift.Tref_C())) * truth.modulus_abs_Pa(wr);
      m.phase_deg = truth.phase_deg(wr);
      m.line = line++;
      d.points.push_back(m);
    }
  return d;
}

inline const std::vector<double>& tfhrc_temps() {
  static const std::vector<double> t{10, 22, 34, 46, 58, 70, 82};
  return t;
}

}  // namespace vedem::testing
