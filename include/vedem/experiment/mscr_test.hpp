// vedem MSCR as a DEM test: the multiple stress creep and recovery protocol (rheology/mscr.hpp,
// AASHTO T 350) run stress-controlled on a DemSystem with a loaded plate, and the exact response of
// the macroscopic law to the same (ramped) load for comparison. SI units: Pa, s, strains [-].
//
// Load: the nominal plate stress (shear stress at the rim in torsion)
//   tau(t) = sum_k s_k (r(t - t_k) - r(t - t_k - creep_s)),  t_k = MscrProtocol::cycle_start_s(k),
// r = smooth_ramp over ramp_s (plate_tests.hpp; 0 before its start), s_k the stress of cycle k.
// T 350 assumes steps; the smooth ramp keeps the lightly damped inertial modes quiet (see
// CreepOptions). Readings (the three strains of MscrCycle): e0 at t_k (load not yet on), ec at
// t_k + creep_s (not yet off), er at t_{k+1} (the next cycle's e0): the load is exactly at its
// plateau at each, as T 350 reads them.
// The run is load_history_test (plate_tests.hpp) with a restart of the integrator at every ramp's
// start: each ramp is taken from a fresh start, and no integrator steps into a ramp with the large
// steps of the phase before it. Checkpoints, stops and progress as for creep (CheckpointPolicy).
// Strain-time curve: samples_per_phase times in each creep and each recovery phase, log-spaced
// from ramp_s after the phase's start (the ramp's end) to its end (a reading), plus t = 0.
#pragma once

#include <functional>
#include <vector>

#include "vedem/experiment/plate_tests.hpp"
#include "vedem/rheology/flow_memory_law.hpp"
#include "vedem/rheology/mscr.hpp"

namespace vedem {

struct MscrTestOptions {
  MscrProtocol protocol;
  double ramp_s = 1e-3;        // each load and unload rises or falls smoothly over this time
  int samples_per_phase = 16;  // curve samples per creep and per recovery phase, >= 2
  // Throws vedem::Error naming the field, its value and the rule: the protocol's rules, ramp_s > 0
  // and below creep_s and recovery_s (each pulse reaches its plateau before it is removed, and
  // has been removed before the next), samples_per_phase in [2, 10000].
  void validate() const;
};

// The nominal plate stress tau(t) [Pa] of the protocol (above); 0 for t <= 0.
double mscr_stress_Pa(const MscrTestOptions& opt, double t_s);

// The curve's sample times (t > 0, increasing): per cycle k, samples_per_phase times in its creep
// phase then as many in its recovery phase, each phase's last at its end (t_k + creep_s, then
// t_{k+1}, exactly as cycle_start_s gives them).
std::vector<double> mscr_sample_times(const MscrTestOptions& opt);

// The times at which a ramp starts after t = 0 (every t_k + creep_s and every t_k, k >= 1),
// increasing: the integrator restarts there.
std::vector<double> mscr_restart_times(const MscrTestOptions& opt);

struct MscrTestResult {
  MscrResult mscr;                  // evaluate_mscr of the readings (rheology/mscr.hpp)
  std::vector<HistoryPoint> curve;  // t = 0 (at rest), then every sample time: strain, stress_Pa;
                                    // value = strain
  IntegratorSummary summary;        // summed over the run's integrators
  double wall_s = 0.0;
};

// Needs a DemSystem with a loaded plate in torsion or axially (the axial run reads the axial
// strain and nominal axial stress; T 350 defines the test in shear). From rest, or from
// checkpoints.resume (a checkpoint of an "mscr" test).
MscrTestResult mscr_test(const DemSystem& system, const MscrTestOptions& opt,
                         const IntegratorFactory& make,
                         const CheckpointPolicy& checkpoints = CheckpointPolicy{});

// The macroscopic law's response to the same ramped load, at the curve's sample times
// (mscr_sample_times) and as an MSCR evaluation of its readings:
//   linear law: gamma(t) = sum_k s_k (J_r(t - t_k) - J_r(t - t_k - creep_s)), J_r(u) the ramp
//   convolution of J (experiment/ramp_convolution.hpp; 0 for u <= 0); every sample lies at or after
//   the end of each ramp, where J_r is exact to the quadrature (1e-14);
//   nonlinear law (FlowMemoryLaw with memory_strain): the law integrated through each ramp by
//   advance_stress_history (ramp_substeps steps of its second-order exponential midpoint rule)
//   and exactly between ramps (advance_constant_stress).
// A DEM that carries the linear law in every bond with rigid plates gives this times one constant
// (the geometric factor delta absorbs); T 350's idealised steps are predict_mscr
// (rheology/mscr.hpp).
struct MscrPrediction {
  MscrResult mscr;
  std::vector<double> t_s;     // mscr_sample_times
  std::vector<double> strain;  // at each
};
MscrPrediction mscr_ramped_prediction(const FlowMemoryLaw& law, const MscrTestOptions& opt,
                                      int ramp_substeps = 200);

}  // namespace vedem
