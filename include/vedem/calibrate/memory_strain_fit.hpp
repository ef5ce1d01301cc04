// vedem::calibrate::fit_memory_strain: the one constant of the extended (flow-memory) law that
// the project fits on measured MSCR data of several binders and ships (data/mscr_constants.toml).
// Each binder's law comes from its own sweeps (predict_mscr_from_sweeps); gamma_c is common. It
// minimises the 3.2 kPa misfit measured in units of the targets (20 % on Jnr, 0.03 on R):
//   S(gamma_c) = sum_binders [ln(Jnr_pred / Jnr_meas) / 0.2]^2 + [(R_pred - R_meas) / 0.03]^2
// over log10 gamma_c in [-1, 3] (a scan of 41 points, then golden section in the best bracket).
// Leave-one-out: for each binder, gamma_c fitted on the others predicts it.
#pragma once

#include <string>
#include <vector>

#include "vedem/calibrate/mscr_data.hpp"
#include "vedem/calibrate/mscr_prediction.hpp"

namespace vedem::calibrate {

struct MscrBinderFit {
  std::string material;
  MscrSummary measured;
  MscrPrediction prediction;  // with the extended law at the common gamma_c
};

struct LeaveOneOut {
  std::string material;
  double memory_strain = 0.0;  // fitted without this binder
  MscrResult predicted;        // of this binder at that gamma_c
};

struct MemoryStrainFit {
  double memory_strain = 0.0;
  double objective = 0.0;  // S at the optimum
  std::vector<MscrBinderFit> binders;
  std::vector<LeaveOneOut> leave_one_out;
};

// The 3.2 kPa misfit of one binder (the summand of S).
double mscr_high_stress_misfit(const MscrResult& predicted, const MscrSummary& measured,
                               double high_stress_Pa);

// `base` gives the protocol and fit options; its material and memory_strain are ignored. Every
// material of `measured` must have sweeps; progress (may be empty) gets one line per binder.
MemoryStrainFit fit_memory_strain(const Dataset& sweeps,
                                  const std::vector<MscrMeasurement>& measured,
                                  const MscrPredictionOptions& base,
                                  const std::function<void(const std::string&)>& progress = {});

}  // namespace vedem::calibrate
