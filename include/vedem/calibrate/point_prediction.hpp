// vedem::calibrate::predict_points: a fitted law's prediction of other measured points of the
// same material (e.g. the high-temperature grading checks, data/tfhrc_ptf_htpg_lanes1-5.csv),
// inside and beyond the fitted temperatures, and its errors per temperature.
//   G*_pred(T, w) = G*_model(aT(T) w)
// with two shift functions side by side: the fit's own (free shifts: the table, linear in T
// between isotherms and beyond its ends) and the WLF law fitted to the free shifts (when the fit
// has one). A point is "extrapolated" when its temperature lies outside the fitted isotherms.
// Errors as seed 002 defines them (fit_errors.hpp). Units: Pa, rad/s, deg, C.
#pragma once

#include <complex>
#include <functional>
#include <string>
#include <vector>

#include "vedem/calibrate/fit_material.hpp"

namespace vedem::calibrate {

struct PredictedPoint {
  std::size_t line = 0;
  int rep = 1;
  double T_C = 0.0, omega_rad_s = 0.0;
  double modulus_Pa = 0.0, phase_deg = 0.0;          // measured
  double modulus_fit_Pa = 0.0, phase_fit_deg = 0.0;  // with the fit's shift
  double modulus_wlf_Pa = 0.0, phase_wlf_deg = 0.0;  // with the WLF shift (0 without one)
  bool extrapolated = false;
};

struct PredictionAtT {
  double T_C = 0.0;
  bool extrapolated = false;
  ErrorSummary fit_shift, wlf_shift;  // wlf_shift.n = 0 without a WLF fit
};

struct PointPrediction {
  std::string source, material;
  std::string fit_shift_name;  // e.g. "table (free shifts; linear in T beyond 10..82 C)"
  std::string wlf_shift_name;  // ShiftFit::text(), "" without one
  std::vector<PredictedPoint> points;
  std::vector<PredictionAtT> per_temperature;  // ascending
  ErrorSummary overall_fit_shift, overall_wlf_shift;
};

// The points of fit.material in `data` (all of them when the data have one material); throws
// vedem::Error naming the file when none match, or when the fit has vertical shifts (their
// extrapolation is not defined here).
PointPrediction predict_points(const FitResult& fit, const Dataset& data);

// Any law as G*(T, w) [Pa] under its two shift variants (the same prediction for a law that is not
// one GK chain with one shift, e.g. diagnose's two-mechanism law). wlf may be empty.
struct PointLaw {
  std::string material;
  std::function<std::complex<double>(double T_C, double omega_rad_s)> fit, wlf;
  std::string fit_shift_name, wlf_shift_name;
  double fitted_T_lo_C = 0.0, fitted_T_hi_C = 0.0;  // the fitted isotherms' range
  double temp_tolerance_C = 1.0;                    // grouping of the points' temperatures
};
PointPrediction predict_points(const PointLaw& law, const Dataset& data);

}  // namespace vedem::calibrate
