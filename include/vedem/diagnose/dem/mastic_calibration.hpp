// vedem::diagnose::dem mastic calibration: the mastic law of the aggregate-phase DEM calibrated in
// the composite, as delta is for one phase.
//   interaction   with the mastic law L0 (the solid law minus G_e, plateau_split.hpp) the
//                 quasi-static two-phase DEM equals G_e + G*_L0 only at the ends of the spectrum:
//                 where the mastic is stiff it holds the skeleton's non-affine (floppy) modes, so
//                 the skeleton adds more than c E_a. Its size is the two-phase DEM against the
//                 target law on the grid (seed 002 errors).
//   iteration     L_k+1 = the liquid GK fit (calibrate fit_gk) of L_k + G*_target - G*_DEM,k on the
//                 grid, kept while it lowers the largest |G*_DEM / G*_target - 1|, at most 6 times;
//                 it stops when the corrected modulus is no longer passive (phase outside (0, 90]
//                 deg: no mastic can undo a skeleton that stiff), keeping the last law.
// Units: Pa, Hz, deg.
#pragma once

#include <string>
#include <vector>

#include "vedem/calibrate/fit_errors.hpp"
#include "vedem/rheology/gk_model.hpp"
#include "vedem/specimen/specimen.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem::diagnose::dem {

// The two-phase DEM of aggregate_skeleton.hpp: its specimen, options, delta, alpha and the
// skeleton spring E_a in parallel with the mastic law in aggregate-aggregate bonds.
struct TwoPhaseBonds {
  const Specimen* specimen = nullptr;
  SystemOptions so;
  double delta = 1.0, alpha = 1.0;
  double E_a_Pa = 0.0;
};

struct MasticCalibration {
  GKModel law = GKModel::maxwell(1.0, 1.0);  // the last accepted L (L0 when none was)
  calibrate::ErrorSummary interaction;       // with L0
  calibrate::ErrorSummary calibrated;        // with law
  int iterations = 0;
  std::string note;  // how it ended
};

// target: the law the two-phase DEM must give (bT = 1, reduced frequency); grid_Hz: where.
MasticCalibration calibrate_mastic(const TwoPhaseBonds& bonds, const GKModel& L0,
                                   const GKModel& target, const std::vector<double>& grid_Hz,
                                   int* solves);

}  // namespace vedem::diagnose::dem
