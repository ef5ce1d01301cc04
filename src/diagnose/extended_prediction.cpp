#include "vedem/diagnose/extended_prediction.hpp"

#include <algorithm>
#include <cmath>

#include "vedem/calibrate/shift_fit.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"

namespace vedem::diagnose {

calibrate::PointLaw extended_point_law(const ExtendedModel& m, const std::string& material,
                                       double temp_tolerance_C) {
  if (m.vertical)
    throw Error(
        "predicting other points needs a law without vertical shifts (their extrapolation in "
        "temperature is not defined)");
  if (m.T_C.empty()) throw Error("predicting other points needs a law with its temperatures");
  calibrate::PointLaw law;
  law.material = material;
  law.fitted_T_lo_C = *std::min_element(m.T_C.begin(), m.T_C.end());
  law.fitted_T_hi_C = *std::max_element(m.T_C.begin(), m.T_C.end());
  law.temp_tolerance_C = temp_tolerance_C;
  const double Tref = m.T_C[static_cast<std::size_t>(m.ref_group)];
  const auto modulus = [m](double aT, double T, double w) {
    return 1.0 / m.shear_compliance(aT * w, T);
  };
  const ShiftFunction table =
      m.T_C.size() > 1 ? ShiftFunction::table(m.T_C, m.log10_aT) : ShiftFunction::none(Tref);
  law.fit_shift_name =
      "table (the diagnosis' free shifts; linear in T between isotherms and "
      "beyond " +
      format_value(law.fitted_T_lo_C) + ".." + format_value(law.fitted_T_hi_C) + " C)";
  law.fit = [modulus, table](double T, double w) { return modulus(table.aT(T), T, w); };
  if (m.T_C.size() >= 3) {
    try {
      const calibrate::ShiftFit wlf = calibrate::fit_wlf(m.T_C, m.log10_aT, Tref);
      law.wlf_shift_name = wlf.text();
      const ShiftFunction f = wlf.function;
      law.wlf = [modulus, f](double T, double w) { return modulus(f.aT(T), T, w); };
    } catch (const Error&) {
      // no WLF law through these shifts: the table only
    }
  }
  return law;
}

}  // namespace vedem::diagnose
