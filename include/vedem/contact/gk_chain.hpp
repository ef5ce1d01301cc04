// vedem::GKChain: one generalized Kelvin law acting in one direction of one contact.
//
// Parameters (contact level, SI): free spring k_m [N/m], optional free dashpot c_m [N s/m], and N
// Kelvin elements (k_i parallel c_i, tau_i = c_i / k_i [s]), in series. From a macroscopic law
// (seed 002 eqs 36-37): k = E A / L * delta, c = C A / L * delta.
//
// Internal state z (length internal_count()): the Kelvin-element displacements u_1..u_N [m], then
// the free-dashpot displacement u_vp [m] when c_m is present. With u the relative displacement of
// the contact in this direction [m]:
//   f       = k_m (u - sum_i u_i - u_vp)                 [N]
//   du_i/dt = (f - k_i u_i) / c_i
//   du_vp/dt = f / c_m
// The complex stiffness is k*(w) = 1 / (1/k_m + 1/(i w c_m) + sum_i 1/(k_i + i w c_i)).
// A contact law needs a free spring (the force is then a function of the state, not of velocities).
#pragma once

#include <complex>
#include <optional>
#include <vector>

#include "vedem/rheology/gk_model.hpp"

namespace vedem {

class GKChain {
 public:
  // From contact-level parameters: a GKModel whose "moduli" are stiffnesses [N/m] and "viscosities"
  // damping coefficients [N s/m]. Throws vedem::Error if the law has no free spring.
  explicit GKChain(const GKModel& contact_law);
  // k = E A / L * delta from a macroscopic law (E [Pa], C [Pa s]); A [m^2], L [m], delta [-].
  static GKChain from_macro(const GKModel& macro, double area_m2, double length_m, double delta);

  double k_m() const { return k_m_; }
  bool has_dashpot() const { return c_m_ > 0.0; }
  double c_m() const { return c_m_; }  // 0 when absent
  const std::vector<double>& k() const { return k_; }
  const std::vector<double>& c() const { return c_; }
  int kelvin_count() const { return static_cast<int>(k_.size()); }
  int internal_count() const { return kelvin_count() + (has_dashpot() ? 1 : 0); }
  // The same chain with every stiffness and damping times factor (tangential = alpha x normal).
  GKChain scaled(double factor) const;
  GKModel as_model() const;

  // ODE form. z has internal_count() entries, dz the same.
  double force(double u, const double* z) const;
  void rates(double u, const double* z, double* dz) const;
  // Jacobian blocks of the ODE form, all constant:
  //   df/du = k_m, df/dz_j = -k_m,
  //   d(dz_i)/du = k_m / c_i, d(dz_i)/dz_j = -(k_m + k_i [i == j]) / c_i,
  //   d(dz_vp)/du = k_m / c_m, d(dz_vp)/dz_j = -k_m / c_m.
  // dz_du has internal_count() entries; dz_dz is row-major internal_count()^2.
  void rate_jacobian(double* dz_du, double* dz_dz) const;

  // Incremental form for explicit stepping: advance z over dt with u moving linearly from u0 to
  // u1, the force assumed linear over the step (exact exponential for each Kelvin element,
  // trapezoidal for the free dashpot, the end force solved for in closed form); returns f at the
  // end of the step. Second order in dt; exact when the force history is linear.
  double step(double u0, double u1, double dt, double* z) const;

  std::complex<double> stiffness(double omega_rad_s) const;  // k*(w) [N/m]

 private:
  double k_m_ = 0.0, c_m_ = 0.0;
  std::vector<double> k_, c_;
};

}  // namespace vedem
