#include "vedem/rheology/flow_memory_law.hpp"

#include <cmath>

#include "vedem/core/error.hpp"

namespace vedem {

void FlowMemoryLaw::validate() const {
  if (memory_strain && !(*memory_strain > 0.0 && std::isfinite(*memory_strain)))
    throw Error("memory_strain = " + format_value(*memory_strain) +
                " must be positive and finite (the flow strain over which a Kelvin element "
                "forgets 1 - 1/e of its stored strain)");
  if (thinning_stress_Pa && !(*thinning_stress_Pa > 0.0 && std::isfinite(*thinning_stress_Pa)))
    throw Error("thinning_stress_Pa = " + format_value(*thinning_stress_Pa) +
                " must be positive and finite (the stress at which the flow viscosity halves)");
}

double FlowMemoryLaw::flow_viscosity_Pa_s(double sigma) const {
  const double C = model.Cm_Pa_s();
  return thinning_stress_Pa ? C / (1.0 + std::abs(sigma) / *thinning_stress_Pa) : C;
}

FlowMemoryState FlowMemoryState::at_rest(const FlowMemoryLaw& law) {
  FlowMemoryState s;
  s.q.assign(law.model.kelvin_count(), 0.0);
  s.p.assign(law.model.kelvin_count(), 0.0);
  return s;
}

double flow_memory_strain(const FlowMemoryLaw& law, const FlowMemoryState& s, double sigma) {
  double g = s.flow;
  if (law.model.has_free_spring()) g += sigma / law.model.Em_Pa();
  for (std::size_t i = 0; i < s.q.size(); ++i) g += s.q[i] + s.p[i];
  return g;
}

namespace {

// The memory-loss rate r = |flow rate| / gamma_c [1/s]; 0 without memory loss.
double memory_rate(const FlowMemoryLaw& law, double sigma) {
  if (!law.memory_strain || law.model.is_solid()) return 0.0;
  return std::abs(sigma) / (law.flow_viscosity_Pa_s(sigma) * *law.memory_strain);
}

// Exact advance of every Kelvin element over dt at constant sigma and r (header formulas). For
// k dt << 1 the factor (1 - e^{-k dt}) / k is evaluated as dt (1 - k dt / 2 + ...) through
// expm1 to keep its relative accuracy.
void advance_elements(const FlowMemoryLaw& law, FlowMemoryState& s, double sigma, double r,
                      double dt) {
  const auto& kel = law.model.kelvin();
  for (std::size_t i = 0; i < kel.size(); ++i) {
    const double k = 1.0 / kel[i].tau_s() + r;
    const double q_inf = sigma / (kel[i].C_Pa_s * k);
    const double one_minus_e = -std::expm1(-k * dt);
    const double dq = s.q[i] - q_inf;
    if (r > 0.0) s.p[i] += r * (q_inf * dt + dq * one_minus_e / k);
    s.q[i] = q_inf + dq * (1.0 - one_minus_e);
  }
}

}  // namespace

void advance_constant_stress(const FlowMemoryLaw& law, FlowMemoryState& s, double sigma,
                             double dt) {
  if (!(dt >= 0.0))
    throw Error("advance_constant_stress: dt_s = " + format_value(dt) + " must be >= 0");
  if (law.model.has_free_dashpot()) s.flow += sigma / law.flow_viscosity_Pa_s(sigma) * dt;
  advance_elements(law, s, sigma, memory_rate(law, sigma), dt);
}

void advance_stress_history(const FlowMemoryLaw& law, FlowMemoryState& s,
                            const std::function<double(double)>& sigma_Pa, double t0, double t1,
                            int substeps) {
  if (!(t1 >= t0))
    throw Error("advance_stress_history: t1_s = " + format_value(t1) +
                " must be >= t0_s = " + format_value(t0));
  if (substeps < 1)
    throw Error("advance_stress_history: substeps = " + std::to_string(substeps) + " must be >= 1");
  const double h = (t1 - t0) / substeps;
  for (int j = 0; j < substeps; ++j) {
    const double sigma = sigma_Pa(t0 + (j + 0.5) * h);
    advance_constant_stress(law, s, sigma, h);
  }
}

double creep_recovery_flow_viscosity(const GKModel& model, double creep_s, double recovery_s) {
  if (!(creep_s > 0.0 && std::isfinite(creep_s)))
    throw Error("creep_recovery_flow_viscosity: creep_s = " + format_value(creep_s) +
                " must be positive and finite");
  if (!(recovery_s > 0.0 && std::isfinite(recovery_s)))
    throw Error("creep_recovery_flow_viscosity: recovery_s = " + format_value(recovery_s) +
                " must be positive and finite");
  // J(tc + tr) - J(tr) term by term (the difference of the sums loses digits when the free spring
  // dominates): tc / C_m + sum_i (e^{-tr/tau_i} - e^{-(tc+tr)/tau_i}) / E_i.
  double unrecovered = model.has_free_dashpot() ? creep_s / model.Cm_Pa_s() : 0.0;
  for (const KelvinElement& k : model.kelvin()) {
    const double tau = k.tau_s();
    unrecovered += std::exp(-recovery_s / tau) * -std::expm1(-creep_s / tau) / k.E_Pa;
  }
  return unrecovered > 0.0 ? creep_s / unrecovered : INFINITY;
}

std::optional<double> memory_strain_from_cycle_constant(const GKModel& model, double gamma_cr,
                                                        double creep_s, double recovery_s) {
  if (!(gamma_cr > 0.0 && std::isfinite(gamma_cr)))
    throw Error("memory_strain_from_cycle_constant: gamma_cr = " + format_value(gamma_cr) +
                " must be positive and finite");
  if (model.is_solid()) return std::nullopt;
  return gamma_cr * creep_recovery_flow_viscosity(model, creep_s, recovery_s) / model.Cm_Pa_s();
}

}  // namespace vedem
