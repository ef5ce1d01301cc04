// Test helpers for the DEM diagnosis (tests/diagnose_dem): the 148-particle cubic array of
// examples/diagnose_dem_lane1.toml (1.6 mm x 0.8 mm, radius 0.1 mm, 2000 kg/m^3), a diagnosed model
// of one isotherm (T = 46 C, a_T = b_T = 1) and data points on it made from a known law.
#pragma once

#include <cmath>
#include <complex>
#include <optional>
#include <vector>

#include "vedem/calibrate/dataset.hpp"
#include "vedem/core/constants.hpp"
#include "vedem/diagnose/extended_model.hpp"
#include "vedem/rheology/gk_model.hpp"
#include "vedem/specimen/cubic_array.hpp"

namespace vedem::testing {

inline Specimen cubic_148() {
  CubicArrayOptions o;
  o.diameter_m = 1.6e-3;
  o.height_m = 0.8e-3;
  o.radius_m = 1e-4;
  o.density_kg_m3 = 2000.0;
  return make_cubic_array(o);
}

// A liquid GK law with three Kelvin elements (tau = 0.01, 0.1, 1 s) and a free dashpot: its phase
// runs from about 20 deg to 80 deg over 0.1-100 rad/s.
inline GKModel liquid_law() {
  return GKModel::generalized_kelvin(1e8, 1e6, {{1e7, 1e5}, {3e6, 3e5}, {1e6, 1e6}});
}

// Its axial counterpart with a separate chain: springs x3 (an incompressible material) but
// dashpots x6, so |E*|/|G*| runs from 3 to 6 and the phase difference changes with frequency.
inline GKModel axial_law() {
  return GKModel::generalized_kelvin(3e8, 6e6, {{3e7, 6e5}, {9e6, 1.8e6}, {3e6, 6e6}});
}

// The same spectrum without the free dashpot: a solid with an equilibrium modulus (the elastic
// network of an aggregate skeleton).
inline GKModel solid_law() { return GKModel::solid(1e8, {{1e7, 1e5}, {3e6, 3e5}, {1e6, 1e6}}); }

// The diagnosed model: `shear` (and a separate axial chain when given) at one temperature.
inline diagnose::ExtendedModel one_isotherm(const GKModel& shear,
                                            const std::optional<GKModel>& axial = std::nullopt) {
  diagnose::ExtendedModel m;
  m.shear = shear;
  m.axial = axial;
  m.has_axial_rows = axial.has_value();
  m.T_C = {46.0};
  m.log10_aT = {0.0};
  m.log10_bT = {0.0};
  m.ref_group = 0;
  return m;
}

// n points of `kind` at log-spaced angular frequencies from w_lo to w_hi [rad/s] whose measured
// values are the law's times `factor` in modulus and plus `dphase_deg` in phase.
inline std::vector<diagnose::DataPoint> points_of(const GKModel& law, calibrate::ModulusKind kind,
                                                  int n, double w_lo, double w_hi,
                                                  double factor = 1.0, double dphase_deg = 0.0) {
  std::vector<diagnose::DataPoint> pts;
  for (int i = 0; i < n; ++i) {
    diagnose::DataPoint p;
    p.T_C = 46.0;
    p.group = 0;
    p.line = static_cast<std::size_t>(i + 2);
    p.kind = kind;
    p.omega_rad_s = w_lo * std::pow(w_hi / w_lo, static_cast<double>(i) / (n - 1));
    const std::complex<double> z = law.modulus(p.omega_rad_s);
    p.modulus_Pa = factor * std::abs(z);
    p.phase_deg = std::atan2(z.imag(), z.real()) * kDegPerRad + dphase_deg;
    pts.push_back(p);
  }
  return pts;
}

}  // namespace vedem::testing
