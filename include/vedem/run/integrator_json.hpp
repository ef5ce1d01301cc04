// vedem run: an integrator's counters (IntegratorSummary, integrate/integrator.hpp) as JSON and
// back, the one writer of the "counters" object in summary.json, item files and checkpoints:
// integrator, linear_solver, steps, rhs_evals, jac_evals, factorizations, newton_iters,
// newton_conv_fails, error_test_fails, last_order, last_step_s [s], dt_s [s], mass_scale [-],
// wall_s [s].
#pragma once

#include <nlohmann/json.hpp>

#include "vedem/integrate/integrator.hpp"

namespace vedem {

nlohmann::json integrator_summary_to_json(const IntegratorSummary& s);

// The inverse; a missing or mistyped field throws nlohmann::json's exception naming it.
IntegratorSummary integrator_summary_from_json(const nlohmann::json& j);

}  // namespace vedem
