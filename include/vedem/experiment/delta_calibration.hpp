// vedem delta calibration: the factor delta of k = E A / L delta, c = C A / L delta that makes
// the DEM modulus of a specimen equal the macroscopic one (seed 002 calibrated it per mastic and
// found 1.80-2.00 on its Laguerre specimen).
//
// Every contact's stiffness and damping scale with delta, so the quasi-static DEM modulus is
// delta |G*|_DEM(delta = 1): one frequency-domain solve (inertia off) at delta = 1 gives
//   delta = |G*|_macro(w) / |G*|_DEM,delta=1(w).
// With one GK law in every bond and rigidly bonded plates this is frequency independent (the
// identity of docs/DESIGN.md section 1); `spread` measures how far it is from that over the given
// frequencies, so a specimen with elastic walls or several phases shows a frequency-dependent
// delta.
#pragma once

#include <vector>

#include "vedem/rheology/gk_model.hpp"
#include "vedem/specimen/specimen.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem {

struct DeltaCalibration {
  double delta = 0.0;                     // at the first frequency
  double alpha = 1.0;                     // the tangential/normal ratio it was computed with
  double spread = 0.0;                    // max |delta(f) / delta - 1| over the frequencies
  double max_phase_difference_deg = 0.0;  // max |phase_DEM - phase_macro| over the frequencies
  std::vector<double> freq_Hz, delta_at;  // delta at every frequency
  double wall_s = 0.0;
};

// `law`: the macroscopic law of every bond (Model II with this alpha); `options`: plates and mode
// (the drive must be prescribed; inertia is left out). freq_Hz: at least one, each positive.
DeltaCalibration calibrate_delta(const Specimen& specimen, const GKModel& law, double alpha,
                                 const SystemOptions& options, const std::vector<double>& freq_Hz);

}  // namespace vedem
