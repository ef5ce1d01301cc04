// vedem::diagnose::ExtendedModel: the macroscopic law of a diagnosis together with everything
// fitted with it, and its weighted least-squares fit. One point of data at temperature group g,
// angular frequency w [rad/s], replicate r:
//   shear  G*_pred = f_r,g * ( bT_g G*_gk(aT_g w) - K w^2 )
//   axial  E*_pred = f_r,g * bT_g * ( c G*_gk(aT_g w)   or   E*_gk,axial(aT_g w) )   beside shear
//   rows
//          (data with axial rows only: the law is theirs, E*_pred = f_r,g bT_g E*_gk(aT_g w))
// G*_gk = 1 / J*, J* = J_m + F_m/(i w) + sum_k J_k / (1 + i w tau_k) (gk_model.hpp; F_m absent for
// a solid). With a second relaxation mechanism (thermorheological complexity: two mechanisms, each
// with its own temperature dependence), the shear law's compliance is the sum of two chains in
// series, the second shifted by its own factor relative to the first:
//   J*(w, g) = J*_shear(aT_g w) + J*_second(aT_g d_g w),   log10 d_g = s (T_g - T_0) / 10 C
// (one parameter s: the second mechanism's shift changes with temperature at its own rate; T_0 is
// the reference temperature when the mechanism was added), or with free relative shifts, one
// log10 d_g per group (0 at the reference group; between and beyond the groups linear in T, for
// predictions at other temperatures)
// (the axial rows without a chain of their own take c times that shear law; a separate axial
// chain has one mechanism). aT_g, bT_g: horizontal and vertical shift factors (1 at the reference
// group); K [Pa s^2]: uncorrected inertia of the measuring system, K = 2 h I / (pi R^4) for a
// parallel-plate DSR (torque M = (pi R^4 / 2h) G* theta + I d2theta/dt2, so M/theta scaled by
// 2h/(pi R^4) is G* - K w^2, h gap [m], R plate radius [m], I moment of inertia [kg m^2]); c:
// |E*|/|G*| of a single chain (3 for an incompressible isotropic material); f_r,g: replicate
// factors (fixed, from the replicate analysis). Residuals, each divided by its noise:
//   d_G = ln|X*_pred| - ln|X*_meas|  [-],   d_phi = phi_pred - phi_meas  [rad]
// The fit is Levenberg-Marquardt on the logarithms of the positive parameters (J_m, F_m, J_k,
// tau_k, K, c) and on log10 aT, log10 bT, with a central-difference Jacobian; retardation times
// stay within tau_margin_decades of the data's reduced range. Units: Pa, Pa s, s, rad/s, C.
#pragma once

#include <complex>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "vedem/calibrate/dataset.hpp"
#include "vedem/calibrate/fit_errors.hpp"
#include "vedem/rheology/gk_model.hpp"

namespace vedem::diagnose {

struct DataPoint {
  double T_C = 0.0;
  int rep = 1;
  std::size_t line = 0;  // in the data file
  double omega_rad_s = 0.0;
  calibrate::ModulusKind kind = calibrate::ModulusKind::shear;
  double modulus_Pa = 0.0;  // |G*| or |E*| as measured
  double phase_deg = 0.0;
  int group = 0;  // temperature index (ascending temperatures)
};

// The noise of one point: standard deviations of ln|G*| and of the phase.
struct NoiseModel {
  double sigma_lnG = 0.0;        // [-]
  double sigma_phase_rad = 0.0;  // [rad]
  int dof = 0;         // degrees of freedom behind the estimate (0: stated, taken as exact)
  std::string source;  // "replicates" | "stated" | "residual second differences"
  // The resolution floor: residuals smaller than this are below what the data record and the
  // arithmetic resolve, so they carry no sign (residuals.hpp, runs test). Per component, the
  // larger of the recorded precision (the rounding of each value as written: the shortest decimal
  // that reproduces it has d significant digits, a rounding unit u = 10^(e - d + 1), uniform
  // rounding of standard deviation u / sqrt(12); the median over the points, relative for |G*|,
  // absolute for the phase) and the double-precision evaluation of a law, 1e3 machine epsilons
  // (the exact-data fits of tests/diagnose converge to residuals of ~3e-15).
  double resolution_lnG = 0.0;        // [-]
  double resolution_phase_rad = 0.0;  // [rad]
  std::string resolution_source;
};

// The modulus symbol of a point set: "|G*|" when it has a shear row (shear rows are primary),
// "|E*|" for axial rows only.
std::string modulus_symbol(const std::vector<DataPoint>& points);

// The resolution floor of measured values (NoiseModel::resolution_*): {ln|X*| [-], phase [rad]}.
std::pair<double, double> recorded_resolution(const std::vector<double>& modulus_Pa,
                                              const std::vector<double>& phase_deg);

// v at temperature T: piecewise linear through (T_C[i], v[i]) (T_C ascending, at least one point),
// along the end segments beyond them; the rule free relative shifts follow between isotherms.
double linear_in_T(const std::vector<double>& T_C, const std::vector<double>& v, double T);

struct ExtendedModel {
  GKModel shear = GKModel::maxwell(1.0, 1.0);  // the law of shear rows (and of axial rows times c)
  std::optional<GKModel> axial;                // a separate normal (axial) chain
  double axial_ratio = 3.0;                    // c, used for axial rows without a separate chain
  bool has_axial_rows = false;
  bool inertia = false;
  double inertia_Pa_s2 = 0.0;  // K
  bool vertical = false;       // bT fitted
  // The second mechanism (no free spring: the glassy compliance is the first's) and its shift
  // relative to the first: log10 d = d2_slope_per_10C (T - d2_T0_C) / 10.
  std::optional<GKModel> second;
  double d2_slope_per_10C = 0.0, d2_T0_C = 0.0;
  // Free relative shifts: log10 d per group (empty: the linear law above). The entry of ref_group
  // is held at its value (the second law's time scale and a common d are one freedom).
  std::vector<double> log10_d2_free;
  static constexpr double kFreeShiftBound = 20.0;  // |log10 d| a free relative shift stays within
  bool d2_free() const { return second && !log10_d2_free.empty(); }
  double log10_d2(int group) const;  // 0 without a second mechanism
  // At any temperature: the linear law, or the free shifts linear in T between the groups and
  // along the end segments beyond them.
  double log10_d2_at(double T_C) const;
  // The shear law's compliance at temperature T_C [1/Pa] and reduced frequency w_r = aT w
  // [rad/s]: J*_shear(w_r) + J*_second(w_r d(T)) (the first alone without a second mechanism).
  std::complex<double> shear_compliance(double w_r, double T_C) const;
  std::vector<double> T_C, log10_aT, log10_bT;  // per group
  int ref_group = 0;
  std::map<std::pair<int, int>, double> replicate_factor;  // (rep, group) -> f (fixed)

  std::complex<double> predict(const DataPoint& p) const;  // X*_pred [Pa]
  // The shear law at group g as one GK chain in the reduced time of the first mechanism (the
  // second's retardation times and dashpot scaled by d_g): J*_shear(w) + J*_second(d_g w). Without
  // a second mechanism, the shear law itself.
  GKModel shear_law_at(int group) const;
  // Fitted parameters: the laws' own (2 per element present), c or the axial law, K, the shifts
  // of every group but the reference (and vertical ones), the second mechanism and its relative
  // shifts, and the replicate factors.
  int parameter_count() const;
  std::string describe()
      const;  // one line, e.g. "gk N = 5 + vertical shifts + inertia K = 1.2e-3 Pa s^2"
};

struct FitQuality {
  int n = 0, k = 0;
  double rss_lnG = 0.0, rss_phase_rad2 = 0.0;  // unweighted sums of squares
  double chi2_G = 0.0, chi2_phase = 0.0;       // divided by the noise variances
  // BIC = sum_c [ n ln s_c^2 + RSS_c / s_c^2 ] + k ln(2n),  s_c^2 = max(sigma_c^2, RSS_c / n):
  // known noise where the fit reaches it, the misfit treated as noise of unknown size where it does
  // not (the criterion of calibrate/fit_model.hpp), so an extension must earn ln(2n) per parameter.
  double bic = 0.0;
  calibrate::ErrorSummary errors;  // seed 002 errors against the data at their own temperatures
};

struct ExtendedFitOptions {
  int max_iterations = 200;
  double tau_margin_decades = 2.0;
  double relative_tolerance = 1e-9;  // on chi2 between accepted steps
  void validate() const;
};

struct ExtendedFit {
  ExtendedModel model;
  FitQuality quality;
  int iterations = 0;
  std::string how;  // how the iteration ended
  // Standard errors from the covariance (J^T J)^-1 max(1, chi2 / (2n - k)) at the solution (J the
  // Jacobian of the noise-weighted residuals): of log10 bT per group (0 for the reference and
  // without vertical shifts), the relative one of K (0 without inertia), and of the second
  // mechanism's slope.
  std::vector<double> log10_bT_se;
  double inertia_relative_se = 0.0;
  double d2_slope_se = 0.0;  // of the second mechanism's relative slope (0 without one or free)
  std::vector<double> log10_d2_se;  // of the free relative shifts per group (0 at the reference)
};

FitQuality evaluate(const std::vector<DataPoint>& points, const ExtendedModel& model,
                    const NoiseModel& noise);

// Refines every free parameter of `start` (its form is kept: liquid or solid, element count,
// inertia, vertical shifts, axial chain). Never returns a worse fit than the start.
ExtendedFit fit_extended(const std::vector<DataPoint>& points, const ExtendedModel& start,
                         const NoiseModel& noise, const ExtendedFitOptions& options = {});

}  // namespace vedem::diagnose
