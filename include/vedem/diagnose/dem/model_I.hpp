// vedem::diagnose::dem Model I calibration: seed 000's Model I bonds (a normal law N and a
// tangential law T per bond, delta = 1) found on one specimen for a model with a separate axial
// chain, so that its quasi-static DEM is the shear law G* in torsion and the axial law E* in axial
// loading.
//   grid       4 reduced frequencies per decade over the reduced range of all rows
//   (frequencies.hpp) secant     the DEM's moduli are homogeneous of degree 1 in the bond moduli
//   (n, t) and depend
//              otherwise on rho = t / n alone, so at each frequency a secant iteration on the
//              complex rho solves G*_DEM / E*_DEM = G*_law / E*_law (each step one torsion and one
//              axial solve with passive Maxwell bonds of moduli n = E*_law, t = rho E*_law there),
//              to |residual| <= 1e-8 |G*/E*| (far below the GK fits that follow, ~1e-4 relative)
//   scaling    n and t multiplied by E*_law / E*_DEM
//   fits       N, T = liquid GK fits (calibrate fit_gk) to the n and t found on the grid
//   refusal    no passive bond moduli (phase 0-90 deg) give the ratio: a packing whose shear
//              stiffness owes much to its normal bonds cannot carry a |G*/E*| far below 1/3 (an
//              unconfined isotropic material with a positive bulk modulus has |G/E| >= 1/3); the
//              note says what the packing can carry (tangential 1e-3 x normal to equal)
// model_I_run is then the DEM of the calibrated bonds over the data's points (law_run.hpp), each
// bond law shifted by the model's bT_g and aT_g.
// Units: Pa, Hz, deg, s.
#pragma once

#include <complex>
#include <string>
#include <vector>

#include "vedem/calibrate/dataset.hpp"
#include "vedem/calibrate/fit_errors.hpp"
#include "vedem/diagnose/dem/law_run.hpp"
#include "vedem/diagnose/extended_model.hpp"
#include "vedem/rheology/gk_model.hpp"
#include "vedem/specimen/specimen.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem::diagnose::dem {

struct ModelICalibration {
  bool done = false;
  std::string note;  // how it ended
  int grid_points = 0, solves = 0;
  double wall_s = 0.0;
  GKModel normal = GKModel::maxwell(1.0, 1.0), tangential = GKModel::maxwell(1.0, 1.0);
  calibrate::ErrorSummary normal_fit, tangential_fit;  // GK fits to the bond moduli found
  double alpha_min = 0.0, alpha_max = 0.0;             // |t / n| over the grid
  // The grid (reduced frequencies [Hz]) and the bond moduli n (normal) and t (tangential) [Pa]
  // found at each of its frequencies, up to the first that failed.
  std::vector<double> grid_Hz;
  std::vector<std::complex<double>> bond_n, bond_t;
  // The calibrated bonds' quasi-static DEM on the grid: torsion vs the shear law, axial loading vs
  // the axial law.
  calibrate::ErrorSummary shear, axial;
};

// m must have a separate axial chain (m.axial); so's mode is set per solve; points: all rows (their
// reduced range sets the grid).
ModelICalibration calibrate_model_I(const Specimen& specimen, const SystemOptions& so,
                                    const ExtendedModel& m, const std::vector<DataPoint>& points);

// The DEM of the calibrated bonds (c.done) over `points` (all of `kind`); delta 1, the solves and
// wall time of the calibration included.
DemLawRun model_I_run(const Specimen& specimen, const SystemOptions& so, bool inertia,
                      const ExtendedModel& m, const ModelICalibration& c,
                      const std::vector<DataPoint>& points, calibrate::ModulusKind kind, int per_T);

}  // namespace vedem::diagnose::dem
