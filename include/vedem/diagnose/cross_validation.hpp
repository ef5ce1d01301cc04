// vedem::diagnose leave-one-isotherm-out cross-validation: evidence for a law from temperatures
// its fit has not seen. For each measured temperature T_g in turn:
//   1. the model (its form kept: law, element count, inertia, shifts, axial chain, replicate
//      factors) is refitted by fit_extended, warm-started from the full fit, to the points of every
//      other temperature (when T_g is the reference temperature, a neighbour becomes it);
//   2. the held-out isotherm is predicted by that fit where the others' data lie: at the points
//      within one of its own frequency steps (in log10 w) of a point of another isotherm, at the
//      full fit's shifts (elsewhere, beyond the others' range or in a gap the held-out isotherm
//      filled, the law is extrapolated, which tests no hypothesis; an isotherm with fewer than 3
//      such points is skipped). Its
//      horizontal shift log10 aT_g is the one
//      quantity fitted to it (no law predicts where an isotherm sits in time; a 1-D search of
//      +-1.5 decades around the full fit's value, then golden section); a vertical shift log10 bT_g
//      is predicted from the others (least-squares line in T), never fitted to it; so is a free
//      relative shift of a second mechanism (by the rule the law predicts other temperatures
//      with: linear in T between the neighbouring isotherms, along the two nearest beyond the
//      end); the law,
//      inertia K, axial chain and replicate factors are the ones fitted without it;
//   An isotherm is held out only when the others still overlap one another in reduced frequency
//   (within one frequency step): across a gap neither the law nor the relative shifts of the two
//   sides are determined, so nothing would be predicted. Which points and isotherms are used is
//   decided on the shifts of `frame` (default: the model itself); comparing two models, pass the
//   same frame to both so that their chi2_cv are sums over the same points.
//   3. chi2_g = sum over its points of (d_G / sigma_lnG)^2 + (d_phi / sigma_phi)^2 (the residuals
//      of extended_model.hpp).
// The score is chi2_cv = sum_g chi2_g over n_cv held-out points: of two models, the one with the
// lower chi2_cv predicts unseen temperatures better. Needs at least two temperatures.
// Units: C, and chi2 dimensionless.
#pragma once

#include <string>
#include <vector>

#include "vedem/calibrate/fit_errors.hpp"
#include "vedem/diagnose/extended_model.hpp"

namespace vedem::diagnose {

struct HeldOutIsotherm {
  double T_C = 0.0;
  int n = 0;                       // points predicted
  double chi2 = 0.0;               // of those points
  double log10_aT = 0.0;           // the shift fitted to the held-out points
  calibrate::ErrorSummary errors;  // seed 002 errors of the prediction
};

struct CrossValidation {
  bool done = false;
  std::string reason;  // why not done
  std::vector<HeldOutIsotherm> folds;
  std::vector<double> skipped_T_C;  // isotherms not held out (the others would not overlap)
  int n = 0;
  double chi2 = 0.0;
  calibrate::ErrorSummary errors;  // over every held-out point
  std::string symbol = "|G*|";     // of the modulus: "|E*|" for axial rows only
  double seconds = 0.0;
  std::string text() const;  // one line
};

CrossValidation leave_one_isotherm_out(const std::vector<DataPoint>& points,
                                       const ExtendedModel& model, const NoiseModel& noise,
                                       const ExtendedFitOptions& options = {},
                                       const ExtendedModel* frame = nullptr);

}  // namespace vedem::diagnose
