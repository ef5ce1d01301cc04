// The outputs of a prediction of other measured points (calibrate/point_prediction.hpp), shared by
// `vedem fit --predict` and `vedem diagnose --predict`: the JSON section (errors per temperature
// with the law's own shift and with WLF) and the per-point CSV. Units: Pa, rad/s, deg, C.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "vedem/calibrate/point_prediction.hpp"

namespace vedem {

// An error summary as JSON: n, Gstar_pct, phase_pct, phase_deg, max_Gstar_pct, max_phase_deg.
nlohmann::ordered_json error_summary_json(const calibrate::ErrorSummary& e);

// {"file", "fit_shift", "wlf_shift", "overall", "per_temperature"} (DESIGN.md, fit.json).
nlohmann::ordered_json point_prediction_json(const calibrate::PointPrediction& p,
                                             const std::string& file);
// line,rep,T_C,omega_rad_s,extrapolated,modulus_Pa,phase_deg,modulus_fit_shift_Pa,
// phase_fit_shift_deg,modulus_wlf_Pa,phase_wlf_deg
std::string point_prediction_csv(const calibrate::PointPrediction& p);

}  // namespace vedem
