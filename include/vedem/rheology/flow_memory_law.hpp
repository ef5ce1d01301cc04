// vedem::FlowMemoryLaw: the generalized Kelvin law extended by flow-induced loss of elastic memory,
// the nonlinear law of vedem (shear or axial; SI: Pa, Pa s, strains [-], s).
//
// The linear GK law (gk_model.hpp) in series: free spring E_m, free dashpot C_m, Kelvin elements
// (E_i, C_i). The extension: each Kelvin element stores a recoverable strain q_i, and while the
// material flows (the free dashpot moves at the rate g_v = sigma / C_m) the stored strain is
// converted into a permanent offset p_i at the rate |g_v| / gamma_c:
//   strain        gamma   = sigma / E_m + g_flow + sum_i (q_i + p_i)
//   flow          dg_flow/dt = sigma / C_m
//   Kelvin        dq_i/dt = (sigma - E_i q_i) / C_i - r q_i
//   memory loss   dp_i/dt = r q_i,          r = |sigma| / (C_m gamma_c)   [1/s]
// gamma_c [-] (the memory strain) is the flow strain over which a Kelvin element forgets a
// fraction 1 - 1/e of what it stores. The product r q_i ~ sigma^2 makes the law nonlinear: at a
// small stress (flow strain per load << gamma_c) it is the linear GK law; without gamma_c (or for
// a solid, which does not flow) it is exactly that law. Under stress control every element
// obeys a scalar linear ODE driven by sigma(t) alone, so constant stress has the exact solution
//   k_i = 1/tau_i + r,  q_inf = sigma / (C_i k_i),  q_i(t) = q_inf + (q_i(0) - q_inf) e^{-k_i t}
//   p_i(t) = p_i(0) + r (q_inf t + (q_i(0) - q_inf) (1 - e^{-k_i t}) / k_i).
// The rival hypothesis, kept for the diagnosis of creep data (macroscopic only; the DEM bonds
// carry the memory law): a stress-thinning free dashpot, C_m(sigma) = C_m / (1 + |sigma| /
// sigma_t) (thinning_stress_Pa = sigma_t), which makes the flow faster under a larger stress but
// leaves the recovery of the Kelvin elements alone. Both are constant under constant stress, so
// the exact solution above holds with the flow rate sigma / C_m(sigma).
// Why vedem extends the bonds with the memory law: see docs/mscr.md.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "vedem/rheology/gk_model.hpp"

namespace vedem {

struct FlowMemoryLaw {
  GKModel model = GKModel::maxwell(1.0, 1.0);
  std::optional<double> memory_strain;       // gamma_c [-] (> 0); nullopt: no memory loss
  std::optional<double> thinning_stress_Pa;  // sigma_t [Pa] (> 0); nullopt: Newtonian flow
  bool is_linear() const {
    return model.is_solid() || (!memory_strain.has_value() && !thinning_stress_Pa.has_value());
  }
  // The free dashpot's viscosity at a stress [Pa s] (C_m without thinning).
  double flow_viscosity_Pa_s(double sigma_Pa) const;
  void validate() const;  // throws vedem::Error naming the field, its value and the rule
};

// The internal state of the macroscopic law: flow strain, stored and permanent Kelvin strains.
struct FlowMemoryState {
  double flow = 0.0;
  std::vector<double> q, p;  // per Kelvin element
  static FlowMemoryState at_rest(const FlowMemoryLaw& law);
};

// Total strain at stress sigma_Pa (the free spring answers at once).
double flow_memory_strain(const FlowMemoryLaw& law, const FlowMemoryState& s, double sigma_Pa);

// Exact advance over dt_s >= 0 at constant stress sigma_Pa.
void advance_constant_stress(const FlowMemoryLaw& law, FlowMemoryState& s, double sigma_Pa,
                             double dt_s);

// Advance from t0_s to t1_s under a stress history sigma(t) by `substeps` steps of the
// exponential midpoint rule (sigma and r frozen at each step's midpoint, each element advanced
// exactly): unconditionally stable for any tau_i, second order in the step. Used for the load
// ramps of a DEM run; between ramps the stress is constant and advance_constant_stress is exact.
void advance_stress_history(const FlowMemoryLaw& law, FlowMemoryState& s,
                            const std::function<double(double)>& sigma_Pa, double t0_s, double t1_s,
                            int substeps);

// The flow viscosity of a linear law on the time scale of one creep-recovery cycle [Pa s]: the
// stress times the creep time over the strain a single cycle leaves unrecovered,
//   eta_cr = creep_s / (J(creep_s + recovery_s) - J(recovery_s)).
// It counts as flow whatever the law does not give back within the cycle, whichever element
// carries it: C_m itself when every Kelvin element recovers within recovery_s, less when a slow
// Kelvin element also creeps (a fit to data that end within that element's retardation time
// cannot tell it from a dashpot). Throws vedem::Error for non-positive times.
double creep_recovery_flow_viscosity(const GKModel& model, double creep_s, double recovery_s);

// The memory strain of a law from a constant counted in creep-recovery flow strain: memory is
// lost at the rate |sigma| / (eta_cr gamma_cr) whichever element flows, which the law's own
// rate |sigma| / (C_m gamma_c) gives with gamma_c = gamma_cr eta_cr / C_m (<= gamma_cr).
// nullopt for a solid (no free dashpot: the law stays linear).
std::optional<double> memory_strain_from_cycle_constant(const GKModel& model, double gamma_cr,
                                                        double creep_s, double recovery_s);

}  // namespace vedem
