// vedem::Integrator: the time-domain interface shared by the implicit (CVODE) and explicit
// (velocity Verlet) integrators, and the Summary of counters every run reports.
// A run advances the state y of a DemSystem from t to tout; the plate input p(t) is the
// prescribed plate coordinate s(t) [rad or m] or the applied plate load [N m or N].
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace vedem {

using PlateInput = std::function<double(double t_s)>;

struct IntegratorSummary {
  std::string integrator;     // "cvode" | "explicit"
  std::string linear_solver;  // cvode: "klu" | "condensed" | "amg"; explicit: ""
  long steps = 0;
  long rhs_evals = 0;
  long jac_evals = 0;
  long factorizations = 0;  // linear-solver setups (each one a numeric refactorization)
  long factor_reuses = 0;   // cvode, condensed direct: stored factors taken instead of one
  long newton_iters = 0;
  long linear_iterations = 0;  // cvode with linear_solver amg: CG iterations over all solves
  long newton_conv_fails = 0;
  long error_test_fails = 0;
  int last_order = 0;
  double last_step_s = 0.0;
  double dt_s = 0.0;        // explicit: the fixed step
  double mass_scale = 1.0;  // explicit: the mass scaling used (1 = none)
  double wall_s = 0.0;
  std::string one_line() const;
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  // Starts (or restarts) at t0 with state y0.
  virtual void reset(double t0, const std::vector<double>& y0) = 0;
  // Restarts at t0 with state y0 and a new plate input, keeping what the integrator can reuse
  // (CVODE: the condensed solver's stored factors); summary() then counts from this restart.
  // false: not supported (nothing changed; the caller makes a new integrator).
  virtual bool restart(double t0, const std::vector<double>& y0, PlateInput input) {
    (void)t0;
    (void)y0;
    (void)input;
    return false;
  }
  // Advances to tout (> current time) and writes the state there into y. With an interrupt set
  // (below) it may return early: then interrupted(), time() < tout and y is the state at time().
  virtual void advance(double tout, std::vector<double>& y) = 0;
  // An interrupt for long advances: an integrator whose one advance can take minutes (explicit
  // Verlet takes millions of steps per sample at low frequency) calls `poll` about every
  // `every_wall_s` seconds of wall time during an advance, and returns early when it answers true.
  // The poll may also report progress. Integrators whose advances are short (CVODE between two
  // samples or output times) ignore it: their callers poll between advances.
  virtual void set_interrupt(std::function<bool()> poll, double every_wall_s) {
    (void)poll;
    (void)every_wall_s;
  }
  // True when the last advance returned early on the interrupt (then time() < its tout).
  virtual bool interrupted() const { return false; }
  virtual double time() const = 0;
  virtual IntegratorSummary summary() const = 0;
};

}  // namespace vedem
