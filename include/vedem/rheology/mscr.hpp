// vedem MSCR: the multiple stress creep and recovery test (AASHTO T 350-19, the edition without
// conditioning cycles; ASTM D7405-20 is the same) as a protocol, its evaluation, and the
// prediction of a macroscopic law. Stresses in Pa, strains [-], compliances in 1/Pa in code
// (the data file's Jnr is in 1/kPa: multiply by 1e3 to compare), times in s.
//
// Protocol: cycles of creep_s under a constant shear stress then recovery_s at zero stress;
// conditioning_cycles at the first stress (T 350-14 and TP 70: 10; T 350-19: 0), then `cycles`
// at each stress of stresses_Pa in order, one after another without rest.
// Evaluation per cycle (T 350 section 11), with e0 the strain at the start of the cycle, ec at the
// end of creep, er at the end of recovery:
//   e1 = ec - e0,  e10 = er - e0,  R = (e1 - e10) / e1  [fraction],  Jnr = e10 / stress  [1/Pa]
// R and Jnr at a stress are the means over its `cycles` (conditioning cycles are not counted);
//   R_diff = (R_low - R_high) / R_low,  Jnr_diff = (Jnr_high - Jnr_low) / Jnr_low
// for the first and last stress.
#pragma once

#include <vector>

#include "vedem/rheology/flow_memory_law.hpp"

namespace vedem {

struct MscrProtocol {
  std::vector<double> stresses_Pa = {100.0, 3200.0};
  int cycles = 10;  // evaluated cycles per stress
  double creep_s = 1.0;
  double recovery_s = 9.0;
  int conditioning_cycles = 0;  // at the first stress, before its evaluated cycles
  void validate() const;        // throws vedem::Error naming the field, its value and the rule

  int total_cycles() const;
  double period_s() const { return creep_s + recovery_s; }
  double duration_s() const { return total_cycles() * period_s(); }
  double cycle_start_s(int k) const { return k * period_s(); }  // k = 0-based over all cycles
  double cycle_stress_Pa(int k) const;
  // -1 for a conditioning cycle, else the index into stresses_Pa.
  int cycle_stress_index(int k) const;
};

// The three strains T 350 reads in cycle k.
struct MscrCycle {
  int k = 0;
  double stress_Pa = 0.0;
  int stress_index = -1;  // -1: conditioning
  double e0 = 0.0, ec = 0.0, er = 0.0;
  double R() const { return ((ec - e0) - (er - e0)) / (ec - e0); }
  double Jnr_1_Pa() const { return (er - e0) / stress_Pa; }
};

struct MscrStressResult {
  double stress_Pa = 0.0;
  double R_fraction = 0.0;  // mean over the evaluated cycles
  double Jnr_1_Pa = 0.0;    // mean over the evaluated cycles
  double Jnr_1_kPa() const { return Jnr_1_Pa * 1e3; }
};

struct MscrResult {
  std::vector<MscrStressResult> per_stress;  // in the protocol's order
  std::vector<MscrCycle> cycles;             // every cycle, conditioning included
  double R_diff_fraction = 0.0;              // (R_first - R_last) / R_first
  double Jnr_diff_fraction = 0.0;            // (Jnr_last - Jnr_first) / Jnr_first
  // The entry for a stress (within 1e-9 relative); throws vedem::Error naming it when absent.
  const MscrStressResult& at(double stress_Pa) const;
};

// T 350 evaluation of measured or simulated cycle strains (one entry per cycle, in order).
MscrResult evaluate_mscr(const MscrProtocol& protocol, const std::vector<MscrCycle>& cycles);

// The protocol applied to a macroscopic law with ideal load steps (T 350 assumes the stress is
// applied and removed at once). Linear law: the exact superposition of the creep compliance,
//   gamma(t) = sum_k stress_k (J(t - t_k) - J(t - t_k - creep_s)),
// nonlinear law: the exact constant-stress solution cycle by cycle (flow_memory_law.hpp).
MscrResult predict_mscr(const FlowMemoryLaw& law, const MscrProtocol& protocol);

// The strain-time curve of the same prediction at the given times (s, increasing, within the
// protocol), for plots: exact at each time.
std::vector<double> mscr_strain_curve(const FlowMemoryLaw& law, const MscrProtocol& protocol,
                                      const std::vector<double>& times_s);

}  // namespace vedem
