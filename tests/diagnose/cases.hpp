// Test helpers for the diagnosis: data generated from a known truth (a GK spectrum, WLF shifts,
// noise, replicates) with one effect hidden, and the truth's own error against those data.
#pragma once

#include <cmath>
#include <complex>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "vedem/calibrate/dataset.hpp"
#include "vedem/calibrate/fit_errors.hpp"
#include "vedem/rheology/gk_model.hpp"
#include "vedem/rheology/shift.hpp"

namespace vedem::testing {

// A binder-like liquid: 14 Kelvin elements, two per decade from tau = 1e-5 s to 1e1.5 s, whose
// compliance grows ever faster with tau, and a free dashpot that takes over beyond them: the phase
// falls steadily with frequency, from 88 deg (flow, 64 C, 0.1 rad/s) to 5 deg (near glassy, 10 C,
// 100 rad/s), like a paving binder.
inline GKModel binder_law() {
  std::vector<KelvinElement> k;
  for (int j = 0; j < 14; ++j) {
    const double i = 0.5 * j;
    const double tau = std::pow(10.0, -5.0 + i), J = 1e-9 * std::pow(10.0, 0.35 * i + 0.03 * i * i);
    k.push_back(KelvinElement{1.0 / J, tau / J});
  }
  return GKModel::generalized_kelvin(8e8, 1e6, k);
}

// The same spectrum without the free dashpot and with an elastic network: a solid whose
// equilibrium compliance is J_m + sum J_k (the aggregate skeleton carries the load at rest).
// The binder law split into two mechanisms: the free spring and the 7 faster elements (tau 1e-5
// to 1e-2 s), and the 7 slower ones with the free dashpot (their sum is binder_law()).
inline GKModel fast_mechanism() {
  const GKModel b = binder_law();
  return GKModel::solid(b.Em_Pa(),
                        std::vector<KelvinElement>(b.kelvin().begin(), b.kelvin().begin() + 7));
}
inline GKModel slow_mechanism() {
  const GKModel b = binder_law();
  return GKModel(std::nullopt, b.Cm_Pa_s(),
                 std::vector<KelvinElement>(b.kelvin().begin() + 7, b.kelvin().end()));
}

inline GKModel solid_law() {
  const GKModel b = binder_law();
  std::vector<KelvinElement> k = b.kelvin();
  return GKModel::solid(b.Em_Pa(), k);
}

struct CaseSpec {
  GKModel truth = binder_law();
  ShiftFunction shift = ShiftFunction::wlf(46.0, 10.0, 120.0);
  std::vector<double> temps{10, 28, 46, 64};
  int reps = 2;
  int freqs = 16;                                     // log-spaced 0.1 .. 100 rad/s
  double noise_G_pct = 0.5;                           // standard deviation of ln|G*| (x 100)
  double noise_phase_deg = 0.1;                       // standard deviation of the phase
  double vertical_slope = 0.0;                        // log10 bT = slope (T - Tref)
  double inertia_Pa_s2 = 0.0;                         // G*_meas = G* - K w^2
  std::function<std::complex<double>(double)> axial;  // E*(w_r) for axial rows (empty: none)
  std::vector<double> rep_factor;                     // |G*| factor per replicate (empty: 1)
  // A second mechanism in series (thermorheological complexity): J* = J*_truth(w_r) +
  // J*_second(w_r d), log10 d = s x + c x^2, x = (T - Tref) / 10 C, s = second_slope_per_10C,
  // c = second_curvature (0: the relative shift linear in T).
  std::optional<GKModel> second;
  double second_slope_per_10C = 0.0;
  double second_curvature = 0.0;
  unsigned seed = 12345;
};

struct Generated {
  calibrate::Dataset data;
  calibrate::ErrorSummary truth_errors;  // the truth (with its effect) against the noisy data
};

inline Generated generate(const CaseSpec& c) {
  std::mt19937_64 rng(c.seed);
  auto gauss = [&]() {  // Box-Muller, explicit so the draws do not depend on the library
    const double u1 = (static_cast<double>(rng() >> 11) + 0.5) / 9007199254740992.0;
    const double u2 = (static_cast<double>(rng() >> 11) + 0.5) / 9007199254740992.0;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  };
  Generated g;
  g.data.source = "synthetic";
  calibrate::ErrorAccumulator acc;
  std::size_t line = 2;
  const int kinds = c.axial ? 2 : 1;
  for (int kind = 0; kind < kinds; ++kind)
    for (int r = 1; r <= c.reps; ++r)
      for (double T : c.temps)
        for (int i = 0; i < c.freqs; ++i) {
          calibrate::Measurement m;
          m.material = "syn";
          m.rep = r;
          m.T_C = T;
          m.kind = kind == 0 ? calibrate::ModulusKind::shear : calibrate::ModulusKind::axial;
          m.omega_rad_s = std::pow(10.0, -1.0 + 3.0 * i / (c.freqs - 1));
          const double wr = c.shift.aT(T) * m.omega_rad_s;
          const double bT = std::pow(10.0, c.vertical_slope * (T - c.shift.Tref_C()));
          std::complex<double> z = kind == 0 ? bT * c.truth.modulus(wr) : bT * c.axial(wr);
          if (c.second && kind == 0) {
            const double x = (T - c.shift.Tref_C()) / 10.0;
            const double d =
                std::pow(10.0, c.second_slope_per_10C * x + c.second_curvature * x * x);
            z = bT / (c.truth.compliance(wr) + c.second->compliance(wr * d));
          }
          if (kind == 0) z -= c.inertia_Pa_s2 * m.omega_rad_s * m.omega_rad_s;
          if (!c.rep_factor.empty()) z *= c.rep_factor[static_cast<std::size_t>(r - 1)];
          const double Gt = std::abs(z), pt = std::atan2(z.imag(), z.real()) * 180.0 / kPi;
          m.modulus_Pa = Gt * std::exp(0.01 * c.noise_G_pct * gauss());
          m.phase_deg = pt + c.noise_phase_deg * gauss();
          m.inertia_affected = m.phase_deg > 90.0;
          m.line = line++;
          if (!m.inertia_affected) acc.add(m.modulus_Pa, Gt, m.phase_deg, pt);
          g.data.points.push_back(m);
        }
  g.truth_errors = acc.summary();
  return g;
}

}  // namespace vedem::testing
