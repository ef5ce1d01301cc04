#include "commands/shared/point_prediction_output.hpp"

#include <sstream>

#include "vedem/io/csv.hpp"

namespace vedem {

nlohmann::ordered_json error_summary_json(const calibrate::ErrorSummary& e) {
  return {{"n", e.n},
          {"Gstar_pct", e.Gstar_pct},
          {"phase_pct", e.phase_pct},
          {"phase_deg", e.phase_deg},
          {"max_Gstar_pct", e.max_Gstar_pct},
          {"max_phase_deg", e.max_phase_deg}};
}

nlohmann::ordered_json point_prediction_json(const calibrate::PointPrediction& P,
                                             const std::string& file) {
  nlohmann::ordered_json per = nlohmann::ordered_json::array();
  for (const auto& t : P.per_temperature) {
    nlohmann::ordered_json x = {{"T_C", t.T_C},
                                {"extrapolated", t.extrapolated},
                                {"fit_shift", error_summary_json(t.fit_shift)}};
    if (t.wlf_shift.n > 0) x["wlf_shift"] = error_summary_json(t.wlf_shift);
    per.push_back(x);
  }
  return {{"file", file},
          {"fit_shift", P.fit_shift_name},
          {"wlf_shift", P.wlf_shift_name},
          {"overall",
           {{"fit_shift", error_summary_json(P.overall_fit_shift)},
            {"wlf_shift", error_summary_json(P.overall_wlf_shift)}}},
          {"per_temperature", per}};
}

std::string point_prediction_csv(const calibrate::PointPrediction& P) {
  std::ostringstream c;
  c << "line,rep,T_C,omega_rad_s,extrapolated,modulus_Pa,phase_deg,modulus_fit_shift_Pa,"
       "phase_fit_shift_deg,modulus_wlf_Pa,phase_wlf_deg\n";
  for (const auto& q : P.points)
    c << q.line << ',' << q.rep << ',' << io::csv_number(q.T_C) << ','
      << io::csv_number(q.omega_rad_s) << ',' << (q.extrapolated ? 1 : 0) << ','
      << io::csv_number(q.modulus_Pa) << ',' << io::csv_number(q.phase_deg) << ','
      << io::csv_number(q.modulus_fit_Pa) << ',' << io::csv_number(q.phase_fit_deg) << ','
      << io::csv_number(q.modulus_wlf_Pa) << ',' << io::csv_number(q.phase_wlf_deg) << '\n';
  return c.str();
}

}  // namespace vedem
