// vedem::CvodeIntegrator: variable-order BDF with Newton iteration (SUNDIALS CVODE) on the
// DemSystem ODE, with its analytic constant Jacobian in CSC and the KLU sparse direct solver.
// Absolute tolerances are per state kind: atol = rtol * scale * atol_ratio with the displacement
// scale for q and z (m, or rad for a torsion plate coordinate) and the velocity scale for v.
#pragma once

#include <memory>
#include <string>

#include "vedem/integrate/integrator.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem {

struct CvodeOptions {
  double rtol = 1e-6;
  double displacement_scale_m = 1e-7;  // typical contact displacement
  double velocity_scale_m_s = 1e-7;    // typical particle velocity
  double plate_scale = 1e-4;           // typical plate coordinate (loaded plate only)
  double atol_ratio = 1e-2;            // atol = rtol * scale * atol_ratio
  int max_order = 5;                   // 1..5
  bool stability_limit_detection = true;
  long max_steps = 10000000;
  double max_step_s = 0.0;             // 0: no limit
  double initial_step_s = 0.0;         // 0: CVODE's estimate
  long lsetup_frequency = 0;           // 0: CVODE default (20)
  double delta_gamma_max_lsetup = 0.0; // 0: CVODE default (0.2)
  void validate() const;
};

class CvodeIntegrator final : public Integrator {
 public:
  CvodeIntegrator(const DemSystem& system, PlateInput input, const CvodeOptions& options);
  ~CvodeIntegrator() override;
  void reset(double t0, const std::vector<double>& y0) override;
  void advance(double tout, std::vector<double>& y) override;
  double time() const override { return t_; }
  IntegratorSummary summary() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double t_ = 0.0;
};

}  // namespace vedem
