#include <cstdio>

#include "vedem/integrate/integrator.hpp"

namespace vedem {

std::string IntegratorSummary::one_line() const {
  char buf[320];
  if (integrator == "explicit") {
    std::snprintf(buf, sizeof buf, "explicit: %ld steps of %.3g s, mass scale %g, %.3g s wall",
                  steps, dt_s, mass_scale, wall_s);
  } else {
    std::snprintf(
        buf, sizeof buf,
        "%s+%s: %ld steps, %ld rhs, %ld jac, %ld factorizations, %ld newton (%ld conv fails), "
        "%ld error-test fails, order %d, last step %.3g s, %.3g s wall",
        integrator.c_str(), linear_solver.c_str(), steps, rhs_evals, jac_evals, factorizations,
        newton_iters, newton_conv_fails, error_test_fails, last_order, last_step_s, wall_s);
    std::string line = buf;
    char more[64];
    if (factor_reuses > 0) {
      std::snprintf(more, sizeof more, ", %ld stored factors reused", factor_reuses);
      line += more;
    }
    if (linear_iterations > 0) {
      std::snprintf(more, sizeof more, ", %ld CG iterations", linear_iterations);
      line += more;
    }
    return line;
  }
  return buf;
}

}  // namespace vedem
