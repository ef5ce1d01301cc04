// vedem::diagnose::dem plateau split: a solid GK law (no free dashpot, equilibrium modulus G_e)
// written exactly as its plateau plus a liquid law,
//   G*(w) = G_e + G*_L(w),
// through its Prony series (rheology/prony.hpp): without G_e the series has positive relaxation
// strengths and no plateau, a liquid, converted back to GK (to_gk, gk_from_prony.hpp). The split's
// own error (G_e + L against the law, seed 002 errors on a frequency grid) is round-off in
// practice. Units: Pa, Hz.
#pragma once

#include <vector>

#include "vedem/calibrate/fit_errors.hpp"
#include "vedem/rheology/gk_model.hpp"

namespace vedem::diagnose::dem {

struct PlateauSplit {
  double G_e_Pa = 0.0;                          // the law's equilibrium modulus
  GKModel liquid = GKModel::maxwell(1.0, 1.0);  // L
  calibrate::ErrorSummary error;                // G_e + L vs the law on grid_Hz
};

// solid: a law with is_solid(); grid_Hz: where the split is checked.
PlateauSplit split_plateau(const GKModel& solid, const std::vector<double>& grid_Hz);

}  // namespace vedem::diagnose::dem
