// vedem::diagnose::extended_point_law: a law of a diagnosis (baseline or extended) as the
// calibrate::PointLaw that predicts other measured points of the material (e.g. the grading
// checks of data/tfhrc_ptf_htpg_lanes1-5.csv), inside and beyond the diagnosed temperatures:
//   G*(T, w) = 1 / (J*_1(aT(T) w) + J*_2(aT(T) d(T) w)),   log10 d(T) = s (T - T_0) / 10
// (J*_2 = 0 with one mechanism; extended_model.hpp). aT(T) twice: the free shifts of the
// diagnosis as a table (linear in T between and beyond its isotherms), and the WLF law fitted to
// them. The instrument inertia K of a diagnosis is not part of the law and is left out.
// Units: Pa, rad/s, C.
#pragma once

#include <string>

#include "vedem/calibrate/point_prediction.hpp"
#include "vedem/diagnose/extended_model.hpp"

namespace vedem::diagnose {

// Throws vedem::Error when the law has vertical shifts (their extrapolation in temperature is not
// defined). The shear law is the one predicted.
calibrate::PointLaw extended_point_law(const ExtendedModel& m, const std::string& material,
                                       double temp_tolerance_C);

}  // namespace vedem::diagnose
