#include "vedem/calibrate/point_prediction.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "vedem/calibrate/isotherm_grouping.hpp"
#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"

namespace vedem::calibrate {

PointPrediction predict_points(const FitResult& fit, const Dataset& data) {
  if (fit.vertical)
    throw Error(
        "predicting other points needs a fit without vertical shifts (their "
        "extrapolation in temperature is not defined)");
  PointLaw law;
  law.material = fit.material;
  double Tlo = INFINITY, Thi = -INFINITY;
  for (const auto& p : fit.points) {
    Tlo = std::min(Tlo, p.T_C);
    Thi = std::max(Thi, p.T_C);
  }
  law.fitted_T_lo_C = Tlo;
  law.fitted_T_hi_C = Thi;
  law.temp_tolerance_C = fit.options.temp_tolerance_C;
  law.fit_shift_name = fit.shift.kind_name() == "table"
                           ? "table (free shifts; linear in T between isotherms and beyond " +
                                 format_value(Tlo) + ".." + format_value(Thi) + " C)"
                           : fit.shift.kind_name();
  law.fit = [&fit](double T, double w) { return fit.model.modulus(fit.shift.aT(T) * w); };
  if (fit.wlf) {
    law.wlf_shift_name = fit.wlf->text();
    law.wlf = [&fit](double T, double w) { return fit.model.modulus(fit.wlf->function.aT(T) * w); };
  }
  return predict_points(law, data);
}

PointPrediction predict_points(const PointLaw& law, const Dataset& data) {
  PointPrediction out;
  out.source = data.source;
  out.material = law.material;
  out.fit_shift_name = law.fit_shift_name;
  out.wlf_shift_name = law.wlf_shift_name;
  const Dataset mine = data.select(law.material);
  if (mine.points.empty())
    throw Error(data.source + ": no points of material '" + law.material + "' to predict");
  const double Tlo = law.fitted_T_lo_C, Thi = law.fitted_T_hi_C;
  // Measured temperatures of one isotherm (within temp_tolerance_C) are one group, labelled by
  // their mean (isotherm_grouping.hpp, as the fit groups its own data).
  std::vector<double> Ts;
  for (const auto& m : mine.points) Ts.push_back(m.T_C);
  const IsothermGrouping g =
      group_isotherms(Ts, law.temp_tolerance_C, data.source, "temp_tolerance_C");
  std::map<double, double> label;
  for (std::size_t i = 0; i < Ts.size(); ++i) label[Ts[i]] = g.label_of_point[i];
  std::map<double, std::pair<ErrorAccumulator, ErrorAccumulator>> byT;
  std::map<double, bool> ext;
  ErrorAccumulator all_fit, all_wlf;
  const double tol = std::max(law.temp_tolerance_C, 1e-9);
  const auto abs_phase = [](std::complex<double> z) {
    return std::pair<double, double>{std::abs(z), std::atan2(z.imag(), z.real()) * 180.0 / kPi};
  };
  for (const auto& m : mine.points) {
    PredictedPoint q;
    q.line = m.line;
    q.rep = m.rep;
    q.T_C = m.T_C;
    q.omega_rad_s = m.omega_rad_s;
    q.modulus_Pa = m.modulus_Pa;
    q.phase_deg = m.phase_deg;
    q.extrapolated = m.T_C < Tlo - tol || m.T_C > Thi + tol;
    std::tie(q.modulus_fit_Pa, q.phase_fit_deg) = abs_phase(law.fit(m.T_C, m.omega_rad_s));
    auto& acc = byT[label[m.T_C]];
    acc.first.add(q.modulus_Pa, q.modulus_fit_Pa, q.phase_deg, q.phase_fit_deg);
    all_fit.add(q.modulus_Pa, q.modulus_fit_Pa, q.phase_deg, q.phase_fit_deg);
    if (law.wlf) {
      std::tie(q.modulus_wlf_Pa, q.phase_wlf_deg) = abs_phase(law.wlf(m.T_C, m.omega_rad_s));
      acc.second.add(q.modulus_Pa, q.modulus_wlf_Pa, q.phase_deg, q.phase_wlf_deg);
      all_wlf.add(q.modulus_Pa, q.modulus_wlf_Pa, q.phase_deg, q.phase_wlf_deg);
    }
    ext[label[m.T_C]] = ext[label[m.T_C]] || q.extrapolated;
    out.points.push_back(q);
  }
  for (const auto& [T, acc] : byT)
    out.per_temperature.push_back(
        PredictionAtT{T, ext[T], acc.first.summary(), acc.second.summary()});
  out.overall_fit_shift = all_fit.summary();
  out.overall_wlf_shift = all_wlf.summary();
  return out;
}

}  // namespace vedem::calibrate
