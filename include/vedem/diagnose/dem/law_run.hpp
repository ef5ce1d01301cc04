// vedem::diagnose::dem law run: the DEM of one diagnosed law (baseline or extended) over the data's
// points of one kind (shear rows in torsion, axial rows in uniaxial loading), and its errors.
//   per isotherm g      the bonds at bT_g X*(aT_g w), solved in the frequency domain (with the
//                       scenario's inertia: it acts at the PHYSICAL frequency) at up to per_T
//                       chosen physical frequencies of the isotherm's points (frequencies.hpp)
//   ratio               r(f) = X*_DEM(f) / X*_law,g(f) there, read at every point by ratio_at
//   DEM prediction      X*_DEM,p = X*_pred,p + (r(f_p) - 1) f_rep X*_law,g(w_p): the model's own
//                       prediction with its law part multiplied by r (instrument inertia K and the
//                       replicate factor f_rep kept as fitted)
//   errors (seed 002)   model_form = prediction vs data, dem_vs_law = DEM vs prediction (the DEM's
//                       homogenisation error), dem_vs_data = DEM vs data (the total), overall and
//                       per temperature
//   delta               bonds.hpp bond_delta at Tref, one quasi-static solve at the geometric mean
//                       of the points' reduced frequency range
// Units: Pa, Hz, deg, C, s.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "vedem/calibrate/dataset.hpp"
#include "vedem/calibrate/fit_errors.hpp"
#include "vedem/diagnose/extended_model.hpp"
#include "vedem/specimen/specimen.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem::diagnose::dem {

struct DemLawRun {
  std::string law;  // ExtendedModel::describe()
  double delta = 0.0, delta_spread = 0.0;
  int solves = 0;
  double wall_s = 0.0;
  calibrate::ErrorSummary model_form;   // law vs data
  calibrate::ErrorSummary dem_vs_law;   // DEM homogenisation
  calibrate::ErrorSummary dem_vs_data;  // total
  struct PerT {
    double T_C = 0.0;
    calibrate::ErrorSummary law_vs_data, dem_vs_data, dem_vs_law;
  };
  std::vector<PerT> per_temperature;  // the groups with points, ascending
};

// The DEM of group g (its bonds already at bT_g, aT_g).
using SystemAt = std::function<DemSystem(std::size_t g)>;

// The DEM over `points` (all of `kind`) isotherm by isotherm with the systems `system_at` gives:
// fills out.model_form, dem_vs_law, dem_vs_data and per_temperature and adds the solves.
void dem_points(const ExtendedModel& m, const std::vector<DataPoint>& points,
                calibrate::ModulusKind kind, int per_T, bool inertia, const SystemAt& system_at,
                DemLawRun& out);

// The DEM of m with its own bonds (bonds.hpp bond_at, delta from bond_delta) over `points`.
DemLawRun dem_law_run(const Specimen& specimen, const SystemOptions& so, double alpha, bool inertia,
                      const ExtendedModel& m, const std::vector<DataPoint>& points,
                      calibrate::ModulusKind kind, int per_T);

}  // namespace vedem::diagnose::dem
