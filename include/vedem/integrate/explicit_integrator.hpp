// vedem::ExplicitIntegrator: velocity Verlet for the particle DOFs with each contact chain
// advanced by its exact-exponential incremental update (GKChain::step) over the step:
//   v+ = v + dt/2 a(t);  q(t+dt) = q + dt v+;  f(t+dt) = step(u(t), u(t+dt), dt, z);
//   a(t+dt) = M^-1 (-sum B^T f);  v(t+dt) = v+ + dt/2 a(t+dt).
// Critical step dt_crit = 2 / w_max with w_max the largest natural frequency of the glassy
// (instantaneous) stiffness; dt = safety * dt_crit. Mass scaling, when used, is set on the
// DemSystem (SystemOptions::mass_scale) and reported in the summary.
// Nonlinear contacts take their whole law's step (ContactLaw::step): Coulomb friction by its
// return mapping; flow memory (BondMaterial::memory_strain) by Strang splitting of the memory
// transfer around the exact linear chain step, half of it at the rates of the start force and
// half at those of the end force (each half exact at its frozen rate: q <- q e^{-r dt/2},
// p <- p + q (1 - e^{-r dt/2})), so the contact update stays second order in dt (measured in
// tests/integrate/test_flow_memory_integration.cpp).
#pragma once

#include <array>
#include <vector>

#include "vedem/integrate/integrator.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem {

struct ExplicitOptions {
  double safety = 0.5;  // dt = safety * 2 / w_max, in (0, 1]
  double dt_s = 0.0;    // if > 0: this step instead (must not exceed the critical step)
  void validate() const;
};

class ExplicitIntegrator final : public Integrator {
 public:
  ExplicitIntegrator(const DemSystem& system, PlateInput input, const ExplicitOptions& options);
  void reset(double t0, const std::vector<double>& y0) override;
  // Takes equal steps no longer than dt() that land exactly on tout.
  void advance(double tout, std::vector<double>& y) override;
  // Polled every 64 steps once every_wall_s of wall time has passed since the last poll.
  void set_interrupt(std::function<bool()> poll, double every_wall_s) override;
  bool interrupted() const override { return interrupted_; }
  double time() const override { return t_; }
  IntegratorSummary summary() const override;
  double dt() const { return dt_; }
  double critical_dt() const { return dt_crit_; }

 private:
  void step(double h);
  const DemSystem& sys_;
  PlateInput input_;
  double dt_ = 0.0, dt_crit_ = 0.0, t_ = 0.0;
  std::vector<double> y_, a_, f_;
  std::function<bool()> poll_;
  double poll_every_s_ = 0.0;
  bool interrupted_ = false;
  // Exact-exponential step coefficients of every law for the step coeffs_h_ (recomputed only
  // when the step changes, so a step costs no exponentials).
  std::vector<std::array<GKChain::StepCoefficients, 2>> coeffs_;
  double coeffs_h_ = -1.0;
  long steps_ = 0;
  double wall_s_ = 0.0;
};

}  // namespace vedem
