#include "vedem/calibrate/point_prediction.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "vedem/calibrate/isotherm_grouping.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"

namespace vedem::calibrate {

PointPrediction predict_points(const FitResult& fit, const Dataset& data) {
  if (fit.vertical)
    throw Error(
        "predicting other points needs a fit without vertical shifts (their "
        "extrapolation in temperature is not defined)");
  PointPrediction out;
  out.source = data.source;
  out.material = fit.material;
  const Dataset mine = data.select(fit.material);
  if (mine.points.empty())
    throw Error(data.source + ": no points of material '" + fit.material + "' to predict");
  double Tlo = INFINITY, Thi = -INFINITY;
  for (const auto& p : fit.points) {
    Tlo = std::min(Tlo, p.T_C);
    Thi = std::max(Thi, p.T_C);
  }
  out.fit_shift_name = fit.shift.kind_name() == "table"
                           ? "table (free shifts; linear in T between isotherms and beyond " +
                                 format_value(Tlo) + ".." + format_value(Thi) + " C)"
                           : fit.shift.kind_name();
  if (fit.wlf) out.wlf_shift_name = fit.wlf->text();
  // Measured temperatures of one isotherm (within the fit's temp_tolerance_C) are one group,
  // labelled by their mean (isotherm_grouping.hpp, as the fit groups its own data).
  std::vector<double> Ts;
  for (const auto& m : mine.points) Ts.push_back(m.T_C);
  const IsothermGrouping g =
      group_isotherms(Ts, fit.options.temp_tolerance_C, data.source, "temp_tolerance_C");
  std::map<double, double> label;
  for (std::size_t i = 0; i < Ts.size(); ++i) label[Ts[i]] = g.label_of_point[i];
  std::map<double, std::pair<ErrorAccumulator, ErrorAccumulator>> byT;
  std::map<double, bool> ext;
  ErrorAccumulator all_fit, all_wlf;
  const double tol = std::max(fit.options.temp_tolerance_C, 1e-9);
  for (const auto& m : mine.points) {
    PredictedPoint q;
    q.line = m.line;
    q.rep = m.rep;
    q.T_C = m.T_C;
    q.omega_rad_s = m.omega_rad_s;
    q.modulus_Pa = m.modulus_Pa;
    q.phase_deg = m.phase_deg;
    q.extrapolated = m.T_C < Tlo - tol || m.T_C > Thi + tol;
    const double wr = fit.shift.aT(m.T_C) * m.omega_rad_s;
    q.modulus_fit_Pa = fit.model.modulus_abs_Pa(wr);
    q.phase_fit_deg = fit.model.phase_deg(wr);
    auto& acc = byT[label[m.T_C]];
    acc.first.add(q.modulus_Pa, q.modulus_fit_Pa, q.phase_deg, q.phase_fit_deg);
    all_fit.add(q.modulus_Pa, q.modulus_fit_Pa, q.phase_deg, q.phase_fit_deg);
    if (fit.wlf) {
      const double ww = fit.wlf->function.aT(m.T_C) * m.omega_rad_s;
      q.modulus_wlf_Pa = fit.model.modulus_abs_Pa(ww);
      q.phase_wlf_deg = fit.model.phase_deg(ww);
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
