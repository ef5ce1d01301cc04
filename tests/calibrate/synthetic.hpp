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

// A mixture-like GK law: |E*| from about 25 GPa (glassy) down to about 100 MPa at low reduced
// frequency, phase between a few degrees and about 35 deg; 14 Kelvin elements two per decade
// (tau 1e-6 to 3e1 s) and a very stiff dashpot (flow far below the data).
inline GKModel mixture_truth() {
  std::vector<KelvinElement> k;
  for (int j = 0; j < 16; ++j) {
    const double i = 0.5 * j;
    const double tau = std::pow(10.0, -6.0 + i), J = 0.4e-10 * std::pow(10.0, 0.25 * i);
    k.push_back(KelvinElement{1.0 / J, tau / J});
  }
  return GKModel::generalized_kelvin(25e9, 1e15, k);
}

// Measured temperatures as a lab reports them: per replicate and frequency, the target plus a
// deterministic jitter within +-jitter_C.
inline double jittered(double target_C, int rep, int k, double jitter_C) {
  return target_C + jitter_C * std::sin(1.3 * k + 2.1 * rep + 0.7 * target_C);
}

// AMPT-like axial data: `reps` replicates at the target temperatures, 6 frequencies 25, 10, 5, 1,
// 0.5, 0.1 Hz, each point at its own jittered temperature T: |E*| = |E*_truth(aT(T) w)| (1 + e),
// phase + d, with deterministic noise |e| <= noise_frac and |d| <= noise_deg.
inline const std::vector<double>& ampt_freqs_Hz() {
  static const std::vector<double> f{25, 10, 5, 1, 0.5, 0.1};
  return f;
}
inline calibrate::Dataset synthetic_measured(const GKModel& truth, const ShiftFunction& shift,
                                             const std::vector<double>& targets, int reps,
                                             double jitter_C, double noise_frac = 0.0,
                                             double noise_deg = 0.0) {
  calibrate::Dataset d;
  d.source = "synthetic measured";
  std::size_t line = 2;
  for (int rep = 1; rep <= reps; ++rep)
    for (double T0 : targets)
      for (std::size_t k = 0; k < ampt_freqs_Hz().size(); ++k) {
        calibrate::Measurement m;
        m.material = "mix";
        m.rep = rep;
        m.kind = calibrate::ModulusKind::axial;
        m.T_C = jittered(T0, rep, static_cast<int>(k), jitter_C);
        m.omega_rad_s = 2.0 * kPi * ampt_freqs_Hz()[k];
        const double wr = shift.aT(m.T_C) * m.omega_rad_s;
        const double u = std::sin(3.7 * static_cast<double>(line));
        m.modulus_Pa = truth.modulus_abs_Pa(wr) * (1.0 + noise_frac * u);
        m.phase_deg = truth.phase_deg(wr) + noise_deg * std::cos(5.3 * static_cast<double>(line));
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
