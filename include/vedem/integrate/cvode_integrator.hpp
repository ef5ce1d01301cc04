// vedem::CvodeIntegrator: variable-order BDF with Newton iteration (SUNDIALS CVODE) on the
// DemSystem ODE, with its analytic constant Jacobian in CSC and the KLU sparse direct solver.
// Absolute tolerances are per state kind: atol = rtol * scale * atol_ratio, with the scale of the
// kind: particle displacements and contact internal displacements (m), particle rotations (rad),
// their rates (velocity scale; angular rates = rotation scale x velocity / displacement scale),
// and the loaded plate's coordinate (rad in torsion, m in axial tests). Scales that are too small
// for a kind (e.g. metres used for radians) make CVODE chase round-off with tiny steps.
#pragma once

#include <memory>
#include <string>

#include "vedem/integrate/condensed_solver.hpp"
#include "vedem/integrate/integrator.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem {

enum class KluOrdering { amd, colamd };
// klu: SUNLinSol_KLU on the full Jacobian; condensed: CondensedSolver (condensed_solver.hpp),
// velocities and internal states eliminated, the particle system factored by CHOLMOD or, with
// CvodeOptions::condensed.particle_solver = amg, solved by multigrid-preconditioned CG to CVODE's
// linear tolerance.
enum class LinearSolver { klu, condensed };

struct CvodeOptions {
  double rtol = 1e-6;
  double displacement_scale_m = 1e-7;  // typical contact displacement
  double velocity_scale_m_s = 1e-7;    // typical particle velocity
  double rotation_scale_rad = 1e-4;    // typical particle rotation (about the strain)
  double plate_scale = 1e-4;           // typical plate coordinate (loaded plate only)
  double atol_ratio = 1e-2;            // atol = rtol * scale * atol_ratio
  int max_order = 5;                   // 1..5
  // true: the internal states of each chain are weighed relative to the elongation of its free
  // spring |f| / k_m (rtol is then a relative tolerance on contact forces; see the .cpp);
  // false: relative to themselves (CVODE's plain vector tolerances).
  bool force_error_weights = true;
  LinearSolver linear_solver = LinearSolver::klu;
  CondensedOptions condensed;  // linear_solver == condensed: direct (CHOLMOD) or amg
  KluOrdering klu_ordering = KluOrdering::amd;  // fill-reducing ordering of the KLU factorization
  bool stability_limit_detection = true;
  long max_steps = 10000000;
  double max_step_s = 0.0;              // 0: no limit
  double initial_step_s = 0.0;          // 0: CVODE's estimate
  long lsetup_frequency = 0;            // 0: CVODE default (20)
  double delta_gamma_max_lsetup = 0.0;  // 0: CVODE default (0.2)
  // CVODE's linear tolerance factor (CVodeSetEpsLin): an iterative solve (amg) must bring the
  // weighted residual below this times the Newton tolerance. 0: CVODE's default (0.05).
  double linear_tolerance_factor = 0.0;
  void validate() const;
};

// The tolerance scales of a plate test at strain amplitude `strain`, on top of `base` (its rtol,
// order and limits are kept):
//   displacements (particles, contact internal states) = strain x L [m], L = (V / N)^(1/3) the
//   particle spacing (V the cylinder volume, N the particle count); rotations = strain [rad];
//   plate coordinate = strain h / r [rad] (torsion) or strain h [m] (axial);
//   velocities = displacement scale x omega_max [m/s] (omega_max = max_frequency_rad_s()).
// Velocities are weighed like those of an inertial mode whose displacement sits at the
// displacement scale. Weighing them with the drive frequency instead (v ~ strain L w) asks CVODE
// to resolve the lightly damped inertial ringing: measured on a 2472-state cubic specimen, BDF5
// then needs steps of ~1e-7 s at 1 Hz, while with these scales it takes ~330 steps per 5-cycle
// frequency point at 0.01, 1 and 100 Hz with errors of 0.025 deg or less.
CvodeOptions scales_for_plate_test(const DemSystem& system, double strain, CvodeOptions base = {});

class CvodeIntegrator final : public Integrator {
 public:
  CvodeIntegrator(const DemSystem& system, PlateInput input, const CvodeOptions& options);
  ~CvodeIntegrator() override;
  void reset(double t0, const std::vector<double>& y0) override;
  bool restart(double t0, const std::vector<double>& y0, PlateInput input) override;
  void advance(double tout, std::vector<double>& y) override;
  double time() const override { return t_; }
  IntegratorSummary summary() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double t_ = 0.0;
};

}  // namespace vedem
