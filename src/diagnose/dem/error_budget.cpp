#include "vedem/diagnose/dem/error_budget.hpp"

namespace vedem::diagnose::dem {

ErrorBudget error_budget(const DemLawRun& baseline, const DemIntegrationCheck& integration) {
  ErrorBudget b;
  b.model_form = baseline.model_form;
  b.dem_homogenisation = baseline.dem_vs_law;
  b.integration_measured = integration.measured;
  b.integrator = integration.integrator;
  b.integration_reason = integration.reason;
  b.signal_measured = integration.measured;
  if (integration.measured) {
    b.integration = integration.error;
    b.signal_amplitude_pct = 100.0 * integration.max_cycle_amplitude_change;
    b.signal_phase_deg = integration.max_cycle_phase_change_deg;
  }
  b.total = baseline.dem_vs_data;
  return b;
}

}  // namespace vedem::diagnose::dem
