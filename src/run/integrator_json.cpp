#include "vedem/run/integrator_json.hpp"

#include <string>

namespace vedem {

nlohmann::json integrator_summary_to_json(const IntegratorSummary& s) {
  return {{"integrator", s.integrator},
          {"linear_solver", s.linear_solver},
          {"steps", s.steps},
          {"rhs_evals", s.rhs_evals},
          {"jac_evals", s.jac_evals},
          {"factorizations", s.factorizations},
          {"factor_reuses", s.factor_reuses},
          {"newton_iters", s.newton_iters},
          {"linear_iterations", s.linear_iterations},
          {"newton_conv_fails", s.newton_conv_fails},
          {"error_test_fails", s.error_test_fails},
          {"last_order", s.last_order},
          {"last_step_s", s.last_step_s},
          {"dt_s", s.dt_s},
          {"mass_scale", s.mass_scale},
          {"wall_s", s.wall_s}};
}

IntegratorSummary integrator_summary_from_json(const nlohmann::json& j) {
  IntegratorSummary s;
  s.integrator = j.at("integrator").get<std::string>();
  s.linear_solver = j.at("linear_solver").get<std::string>();
  s.steps = j.at("steps").get<long>();
  s.rhs_evals = j.at("rhs_evals").get<long>();
  s.jac_evals = j.at("jac_evals").get<long>();
  s.factorizations = j.at("factorizations").get<long>();
  s.factor_reuses = j.value("factor_reuses", 0L);  // absent in checkpoints before the cache
  s.newton_iters = j.at("newton_iters").get<long>();
  s.linear_iterations = j.value("linear_iterations", 0L);  // absent in checkpoints before amg
  s.newton_conv_fails = j.at("newton_conv_fails").get<long>();
  s.error_test_fails = j.at("error_test_fails").get<long>();
  s.last_order = j.at("last_order").get<int>();
  s.last_step_s = j.at("last_step_s").get<double>();
  s.dt_s = j.at("dt_s").get<double>();
  s.mass_scale = j.at("mass_scale").get<double>();
  s.wall_s = j.at("wall_s").get<double>();
  return s;
}

}  // namespace vedem
