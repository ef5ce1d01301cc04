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
//
// Flow memory (optional; the contact form of rheology/flow_memory_law.hpp). A memory displacement
// u_c [m] (u_c = gamma_c L from the memory strain gamma_c [-] and the bond length L) makes each
// Kelvin element's stored displacement q_i = u_i turn into a permanent offset p_i while the free
// dashpot flows. The state is then q_1..q_N, u_vp, p_1..p_N (the p_i appended, so the offsets of
// the linear layout stay valid), and
//   f        = k_m (u - sum_i (q_i + p_i) - u_vp)
//   dq_i/dt  = (f - k_i q_i) / c_i - r q_i,   dp_i/dt = r q_i,   du_vp/dt = f / c_m
//   r        = sqrt(F^2 + f_eps^2) / (c_m u_c)   [1/s]
// with F = |f| for a chain on its own (the normal direction); a contact's two tangential chains
// share one rate from F = |(f_t1, f_t2)| (contact_law.hpp), so the law does not depend on the
// choice of tangent axes. |.| is smoothed with f_eps = kMemoryForceEpsilon k_m u_c, so the rate
// and its Jacobian are smooth everywhere; the smoothing adds a rate of at most
// kMemoryForceEpsilon / tau_m (tau_m = c_m / k_m), i.e. 1e-12 of the free spring's own rate. The
// memory acts only with a free dashpot and at least one Kelvin element: otherwise (or without
// u_c) the chain is exactly the linear chain above, with the same states (has_memory() false).
// The memory terms r q_i are second order in the amplitude, so the linearization at rest, and
// stiffness(), are those of the linear chain.
#pragma once

#include <complex>
#include <optional>
#include <vector>

#include "vedem/rheology/gk_model.hpp"

namespace vedem {

// f_eps / (k_m u_c): the smoothing of |f| in the memory rate (header comment).
constexpr double kMemoryForceEpsilon = 1e-12;

class GKChain {
 public:
  // From contact-level parameters: a GKModel whose "moduli" are stiffnesses [N/m] and "viscosities"
  // damping coefficients [N s/m]. Throws vedem::Error if the law has no free spring.
  explicit GKChain(const GKModel& contact_law);
  // k = E A / L * delta from a macroscopic law (E [Pa], C [Pa s]); A [m^2], L [m], delta [-].
  static GKChain from_macro(const GKModel& macro, double area_m2, double length_m, double delta);
  // The same with flow memory: u_c = memory_strain * length_m (memory_strain = gamma_c [-], > 0;
  // nullopt: the linear chain).
  static GKChain from_macro(const GKModel& macro, double area_m2, double length_m, double delta,
                            std::optional<double> memory_strain);
  // This chain with the memory displacement u_c [m] (> 0, finite; throws vedem::Error naming
  // memory_displacement_m otherwise). Without a free dashpot or Kelvin elements the result is
  // the linear chain (has_memory() false).
  GKChain with_memory(double memory_displacement_m) const;

  double k_m() const { return k_m_; }
  bool has_dashpot() const { return c_m_ > 0.0; }
  double c_m() const { return c_m_; }  // 0 when absent
  const std::vector<double>& k() const { return k_; }
  const std::vector<double>& c() const { return c_; }
  int kelvin_count() const { return static_cast<int>(k_.size()); }
  // Flow memory acts (u_c set, a free dashpot and Kelvin elements present).
  bool has_memory() const { return u_c_ > 0.0 && has_dashpot() && kelvin_count() > 0; }
  double memory_displacement_m() const { return has_memory() ? u_c_ : 0.0; }  // u_c, 0 if none
  // Index of p_1 in z (= kelvin_count() + 1); meaningful with memory.
  int memory_offset() const { return kelvin_count() + 1; }
  int internal_count() const {
    return kelvin_count() + (has_dashpot() ? 1 : 0) + (has_memory() ? kelvin_count() : 0);
  }
  // The same chain with every stiffness and damping times factor (tangential = alpha x normal);
  // u_c is a displacement and stays.
  GKChain scaled(double factor) const;
  GKModel as_model() const;  // the linear law (the memory is not part of a GKModel)

  // Memory rate r [1/s] for the force (f1, f2) [N]: sqrt(f1^2 + f2^2 + f_eps^2) / (c_m u_c);
  // f2 = 0 for a chain on its own. 0 without memory. dr/df_k = f_k / ((c_m u_c)^2 r).
  double memory_rate(double f1, double f2 = 0.0) const;
  // The memory transfer over dt at a frozen rate r (exact for constant r; f does not change,
  // since each q_i + p_i is kept): q_i <- q_i e^{-r dt}, p_i <- p_i + q_i (1 - e^{-r dt}).
  // Nothing without memory.
  void transfer_memory(double r, double dt, double* z) const;

  // ODE form. z has internal_count() entries, dz the same. With memory the rate is the chain's
  // own, memory_rate(f).
  double force(double u, const double* z) const;
  void rates(double u, const double* z, double* dz) const;
  // Jacobian blocks of the ODE form of the linear chain, all constant (a chain with memory has a
  // state-dependent Jacobian, ContactLaw::jacobian: this throws vedem::Error for it):
  //   df/du = k_m, df/dz_j = -k_m,
  //   d(dz_i)/du = k_m / c_i, d(dz_i)/dz_j = -(k_m + k_i [i == j]) / c_i,
  //   d(dz_vp)/du = k_m / c_m, d(dz_vp)/dz_j = -k_m / c_m.
  // dz_du has internal_count() entries; dz_dz is row-major internal_count()^2.
  void rate_jacobian(double* dz_du, double* dz_dz) const;

  // Incremental form for explicit stepping: advance z over dt with u moving linearly from u0 to
  // u1, the force assumed linear over the step (exact exponential for each Kelvin element,
  // trapezoidal for the free dashpot, the end force solved for in closed form); returns f at the
  // end of the step. Second order in dt; exact when the force history is linear.
  // With memory: Strang splitting of the memory transfer around that linear step,
  //   transfer_memory(r(f0), dt/2); linear step to f1; transfer_memory(r(f1), dt/2),
  // each half exact at its frozen rate (the transfer leaves f unchanged), so second order in dt.
  // The p_i are constant during the linear step (they enter the end force like the dashpot).
  double step(double u0, double u1, double dt, double* z) const;

  // --- Additions to the fixed API (same update, split up for callers that need the parts) ---
  // Per-step coefficients for a fixed dt, so that repeated steps cost no exponentials. Over a
  // step with the force linear from f0 to f1, element i moves exactly to
  //   z_i(dt) = e_i z_i + w0_i f0 + w1_i f1,   e_i = exp(-h_i), h_i = dt / tau_i,
  //   w0_i = (1 - e_i - g_i) / k_i, w1_i = g_i / k_i, g_i = 1 - (1 - e_i) / h_i,
  // and the free dashpot by the trapezoidal rule z_vp(dt) = z_vp + dt (f0 + f1) / (2 c_m).
  struct StepCoefficients {
    double dt = 0.0;
    std::vector<double> e, w0, w1;  // per Kelvin element
    double half_dt_over_cm = 0.0;   // dt / (2 c_m), 0 without a free dashpot
    double stiffness = 0.0;         // df1/du1 of the step [N/m] (seed 002 eq 8: C_t^-1)
  };
  StepCoefficients step_coefficients(double dt) const;  // dt >= 0 [s]
  double step(double u0, double u1, const StepCoefficients& coeffs, double* z) const;
  // df1/du1 of step() for this dt [N/m]: the pseudo-elastic stiffness 1 / (1/k_m + sum w1_i + dt/(2
  // c_m)).
  double step_stiffness(double dt) const;
  // The end-of-step force when the step starts at force f0 (not necessarily force(u0, z), e.g.
  // for a contact that is open or slipping) and ends at displacement u1; z is not changed.
  double trial_force(double f0, double u1, const StepCoefficients& coeffs, const double* z) const;
  // Advance z over the step with the force linear from f0 to f1 (force control); the chain's
  // displacement afterwards is displacement(f1, z). The linear part only: the memory transfer
  // (transfer_memory) is the caller's, as step() does it.
  void advance(double f0, double f1, const StepCoefficients& coeffs, double* z) const;
  // The displacement u for which force(u, z) = f: u = f / k_m + sum z [m].
  double displacement(double f, const double* z) const;
  // rates() with the force given instead of computed from u (for a contact held at another force).
  void rates_at_force(double f, const double* z, double* dz) const;
  // The same with the memory rate r [1/s] given (a tangential pair's shared rate).
  void rates_at_force_and_rate(double f, double r, const double* z, double* dz) const;

  std::complex<double> stiffness(
      double omega_rad_s) const;  // k*(w) [N/m]; omega >= 0 (k*(0) = 0 with c_m)

 private:
  double k_m_ = 0.0, c_m_ = 0.0;
  double u_c_ = 0.0;  // memory displacement [m], 0: none
  std::vector<double> k_, c_;
};

}  // namespace vedem
