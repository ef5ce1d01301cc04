// vedem plate tests on a DemSystem: dynamic (DSR torsion or uniaxial) frequency points, creep and
// relaxation.
//   DSR:      tau = 2 T / (pi r^3),  gamma = theta r / h,   G* = tau / gamma = 2 h T / (pi r^4
//   theta) uniaxial: sigma = F / (pi r^2),  eps = w / h,           E* = sigma / eps = h F / (pi r^2
//   w)
// (r the specimen radius, h the plate separation). A time-domain point drives the plate with
// s(t) = s0 ramp(t) sin(w t), ramp(t) = smooth_ramp(t, T_r) over ramp_cycles periods, then
// reads the last fit_cycles whole cycles of torque and rotation by least squares (harmonic_fit.hpp)
// and checks that the last two single cycles agree (the start-up transient is gone).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vedem/core/error.hpp"
#include "vedem/integrate/frequency_solver.hpp"
#include "vedem/integrate/integrator.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem {

// Stress per unit plate reaction over strain per unit plate coordinate: G* or E* = factor * R*.
double modulus_factor(const DemSystem& system);
// Plate coordinate s0 for a strain amplitude (gamma at the rim, or axial strain).
double plate_amplitude(const DemSystem& system, double strain);

struct DynamicTestOptions {
  double strain = 5e-5;
  int ramp_cycles = 2;
  int steady_cycles = 3;  // whole cycles after the ramp
  int fit_cycles = 2;     // the last ones, read together
  int samples_per_cycle = 64;
  double cycle_tolerance = 1e-3;  // relative amplitude (and radians of phase) two cycles may differ
  void validate() const;
};

struct FrequencyPoint {
  double freq_Hz = 0.0;
  double modulus_Pa = 0.0;  // |G*| (torsion) or |E*| (axial)
  double phase_deg = 0.0;
  std::string integrator;     // "frequency" | "cvode" | "explicit"
  IntegratorSummary summary;  // time domain only
  int cycles_used = 0;
  double cycle_amplitude_change = 0.0;  // relative, last two single cycles
  double cycle_phase_change_deg = 0.0;
  bool steady = true;  // both changes within cycle_tolerance
  double wall_s = 0.0;
};

using IntegratorFactory = std::function<std::unique_ptr<Integrator>(const DemSystem&, PlateInput)>;

// Exact steady state from the frequency-domain solver (inertia on or off).
FrequencyPoint frequency_point_exact(const DemSystem& system, double freq_Hz, bool inertia,
                                     const FrequencySolverOptions& options = {});
// Time-domain point with the given integrator, from rest.
FrequencyPoint frequency_point_time(const DemSystem& system, double freq_Hz,
                                    const DynamicTestOptions& opt, const IntegratorFactory& make);

struct HistoryPoint {
  double t_s = 0.0;
  double value = 0.0;  // creep: J = strain / stress [1/Pa]; relaxation: G = stress / strain [Pa]
  double strain = 0.0, stress_Pa = 0.0;
};

// Creep and relaxation start from rest and raise the load (or strain) with smooth_ramp over ramp_s,
// then hold it. The value at t is strain / stress (or stress / strain) with the load applied at t,
// so before the ramp ends it is not J(t) or G(t); after it, the exact expectation is the
// convolution X_ramp(t) = int_0^ramp_s X(t - s) r'(s) ds (about X(t - ramp_s / 2) for a slowly
// varying X). The ramp must span many periods of the slowest inertial mode (for a loaded plate,
// the plate on the specimen's spring): the residual ringing is ~840 / (w ramp_s)^4 of the static
// response and barely damped, and an implicit integrator must resolve it once it exceeds rtol
// (measured: a 1e-4 s ramp on a 44 kHz plate mode costs ~1e4 steps per millisecond).
struct CreepOptions {
  double stress_Pa = 1e3;  // held shear (torsion) or axial stress
  double ramp_s = 1e-3;    // the load rises smoothly over this time
  // > 0: creep and recovery. The load is removed from this time on with the same ramp downwards,
  // stress(t) = stress_Pa (r(t) - r(t - unload_at_s)); must be >= ramp_s. 0: held to the end.
  double unload_at_s = 0.0;
  std::vector<double> output_times_s;
  void validate() const;
};
// Needs a DemSystem with a loaded plate. Returns, at the output times, value = strain / stress_Pa
// (the held stress): J(t) while the load is held, the recovering compliance
// J(t) - J(t - unload_at_s) (ramps convolved) after unloading.
std::vector<HistoryPoint> creep_test(const DemSystem& system, const CreepOptions& opt,
                                     const IntegratorFactory& make,
                                     IntegratorSummary* summary = nullptr);

struct RelaxationOptions {
  double strain = 5e-5;
  double ramp_s = 1e-3;
  std::vector<double> output_times_s;
  void validate() const;
};
// Needs a prescribed plate. Returns G(t) at the output times.
std::vector<HistoryPoint> relaxation_test(const DemSystem& system, const RelaxationOptions& opt,
                                          const IntegratorFactory& make,
                                          IntegratorSummary* summary = nullptr);

// ---- Checkpointed time-domain runs (additive: the functions above are unchanged).
// A TestCheckpoint is everything a time-domain plate test needs to continue from simulated time
// t_s: the full state y (positions, velocities, contact internal displacements, as the
// integrator's state vector), where the test stands (next output time or sample), the results
// read so far and the integrator counters of the work before t_s.
// Checkpoints are taken every `every_s` of SIMULATED time (t = k every_s, k = 1, 2, ...). At each
// one the integrator is discarded and a new one is started from (t_s, y) (a cold BDF restart),
// both in an uninterrupted run and in a run resumed from that checkpoint, so the two perform the
// same arithmetic from the same state and agree to round-off. A run with checkpoints differs from
// one without by the restarts (a fresh start from a state carrying the integrator's error), i.e.
// within the integrator tolerance. A stop request (polled after every advance: each sample of a
// dynamic point, each output or checkpoint time of creep/relaxation) throws TestStopped. With
// scheduled checkpoints (every_s > 0) it saves nothing new: the run resumes from its last
// scheduled checkpoint (or from the start) and so equals the uninterrupted run to round-off (the
// work since that checkpoint is done again). Without them (every_s = 0) it first saves an
// unscheduled checkpoint at the current time; resuming from it is a restart there (within the
// integrator tolerance of the uninterrupted run).
struct TestCheckpoint {
  std::string test;       // "creep" | "relaxation" | "dynamic" | LoadHistoryOptions::test
  double t_s = 0.0;       // simulated time of y
  std::vector<double> y;  // full state at t_s
  long next = 0;  // creep/relaxation: index of the next output time; dynamic: next sample (0-based)
  bool scheduled = true;              // false: written on a stop request, between checkpoint times
  std::vector<HistoryPoint> history;  // creep/relaxation: outputs before t_s
  std::vector<double> ts, reaction,
      drive;                   // dynamic: kept samples before t_s (s, reaction, plate input)
  IntegratorSummary counters;  // summed over the integrators used before t_s
};

// Where a running time-domain plate test stands, for a progress line (CheckpointPolicy::progress).
// left_s = wall_s (end_s - t_s) / (t_s - t_start), t_start the simulated time this call started at
// (0, or the checkpoint it resumed from): the wall time per simulated second so far times the
// simulated time still to run (a rough estimate: a step's size changes as the run goes on).
struct TestProgress {
  std::string test;     // "dynamic" | "creep" | "relaxation" | LoadHistoryOptions::test
  double t_s = 0.0;     // simulated time reached [s]
  double end_s = 0.0;   // simulated time the test ends at [s]
  long steps = 0;       // integrator steps so far (with those before a resume)
  double wall_s = 0.0;  // wall time since this call started [s]
  double left_s = 0.0;  // estimated wall time left [s]
};

struct CheckpointPolicy {
  double every_s = 0.0;  // simulated seconds between checkpoints; 0: none (then no restarts)
  const TestCheckpoint* resume = nullptr;           // continue from here (must match the test)
  std::function<void(const TestCheckpoint&)> save;  // called at each checkpoint (may be empty)
  std::function<bool()> stop_requested;             // polled after every advance (may be empty)
  // Called after an advance of the integrator (each sample of a dynamic point, each output or
  // checkpoint time of creep/relaxation) once progress_every_s of wall time passed since the last
  // call (0: after every advance); it only reads, so results are the same with and without it.
  std::function<void(const TestProgress&)> progress;
  double progress_every_s = 5.0;  // wall seconds
  void validate() const;
};

// Thrown on a stop request (after the checkpoint it saves, if any).
class TestStopped : public Error {
 public:
  using Error::Error;
};

// Sums counters (steps, evaluations, wall time) of `more` into `total`; last_* from `more`.
void add_integrator_counters(IntegratorSummary& total, const IntegratorSummary& more);

FrequencyPoint frequency_point_time(const DemSystem& system, double freq_Hz,
                                    const DynamicTestOptions& opt, const IntegratorFactory& make,
                                    const CheckpointPolicy& checkpoints);
std::vector<HistoryPoint> creep_test(const DemSystem& system, const CreepOptions& opt,
                                     const IntegratorFactory& make, IntegratorSummary* summary,
                                     const CheckpointPolicy& checkpoints);
std::vector<HistoryPoint> relaxation_test(const DemSystem& system, const RelaxationOptions& opt,
                                          const IntegratorFactory& make, IntegratorSummary* summary,
                                          const CheckpointPolicy& checkpoints);

// ---- A loaded-plate test under a general stress history: creep_test is one (a held or a held and
// removed load), the MSCR test (mscr_test.hpp) another (a train of creep and recovery pulses).
// The plate load gives the nominal stress stress_Pa(t) (T = tau pi r^3 / 2 in torsion, F = sigma
// pi r^2 axially); the strain (gamma at the rim, or axial) is read at each output time.
// restart_times_s are the times at which the stress starts to change after being constant (the
// start of each load or unload ramp after t = 0). At each one the integrator is discarded and a
// new one started from (t, y) (a cold BDF restart, as at a checkpoint), and every integrator sees
// the stress held beyond the next restart time at its value there, stress_Pa(min(t, t_next)).
// Why: CVODE's normal mode steps past an output time and interpolates back, so without this a
// run that has grown its steps over a constant-load phase steps into the next ramp with them and
// must reject and shrink them there; held beyond t_next, the load it sees is smooth across t_next
// (constant before it), the solution up to t_next is the true one, and each ramp is taken from a
// fresh start with small steps, like the first (measured on a shortened MSCR of a 1838-state
// cubic Burgers assembly, rtol 1e-6: 5483 steps and 56 error-test failures against 5993 and 97
// without restarts, the same errors). Checkpoints and resumes restart at the same times, so a
// resumed run equals the uninterrupted one to round-off, as for creep.
struct LoadHistoryOptions {
  std::string test = "creep";               // its name in checkpoints and progress reports
  std::function<double(double)> stress_Pa;  // nominal stress at t [Pa]; 0 at t = 0 (from rest)
  double reference_stress_Pa = 1.0;         // HistoryPoint::value = strain / this [1/Pa]
  std::vector<double> output_times_s;       // increasing, > 0
  std::vector<double> restart_times_s;      // increasing, > 0 (may be empty: one integrator)
  void validate() const;
};
// Needs a DemSystem with a loaded plate. HistoryPoint: t_s, strain, stress_Pa = stress_Pa(t),
// value = strain / reference_stress_Pa.
std::vector<HistoryPoint> load_history_test(const DemSystem& system, const LoadHistoryOptions& opt,
                                            const IntegratorFactory& make,
                                            IntegratorSummary* summary,
                                            const CheckpointPolicy& checkpoints);

// The smooth ramp x^4 (35 - 84 x + 70 x^2 - 20 x^3), x = t / T, for t < T, 1 after: its first
// three derivatives vanish at both ends, so a load ramped over many inertial periods excites the
// lightly damped inertial modes only at order (w_drive / w_inertial)^4 (a C1 ramp such as
// (1 - cos(pi t / T)) / 2 excites them at order 2, enough to make CVODE resolve their ringing).
double smooth_ramp(double t_s, double T_s);

}  // namespace vedem
