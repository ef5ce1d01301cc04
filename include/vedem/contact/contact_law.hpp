// vedem::ContactLaw: the force-displacement law of one contact in its local frame (normal n,
// tangents t1, t2), built from GK chains (gk_chain.hpp), in an ODE form and an incremental form.
//
// Sign convention. u = (u_n, u_t1, u_t2) [m] is the displacement of particle j relative to
// particle i in the contact frame; u_n > 0 opens the contact (tension), u_n < 0 closes it. The
// force f = (f_n, f_t1, f_t2) [N] is the force the contact exerts to resist u: f = k u for a
// spring, so f_n > 0 is tension, f_n < 0 compression. Particle j receives -f and particle i +f.
//
// Per direction d, a GK chain (normal chain in n; the tangential chain in t1 and in t2, either
// alpha x normal, "Model II", or its own set, "Model I"):
//   f_n  = k_m,n (u_n - sum z_n)                        (bonded, or closed after breaking)
//   f_tk = k_m,t (u_tk - s_k - sum z_tk),  k = 1, 2      (s_k the slip, 0 without friction)
//   dz_i/dt = (f_d - k_i z_i) / c_i,  dz_vp/dt = f_d / c_m
// Options (ContactOptions):
// - Coulomb friction mu [-] (off by default): the tangential force is limited by
//   mu max(0, -f_n) (no tangential force in tension). ODE form: a regularised viscoplastic slip
//   with rate  ds/dt = (|f_t| - mu max(0, -f_n))_+ / eta_slip * f_t / |f_t|,  eta_slip [N s/m]
//   (default k_m,t x 1e-6 s, i.e. excess tangential force relaxes in about a microsecond).
//   Incremental form: a return mapping, |f_t| capped at mu max(0, -f_n) with the excess slipped
//   (the rate-independent limit eta_slip -> 0); when slip_viscosity_N_s_m is given, the same
//   regularised law as the ODE form instead: over a step the excess over the cap relaxes with
//   tau = eta_slip / k_step (exact for a linear trial history), so both forms solve one law.
// - Tension cut-off, tensile strength [N] (off by default: the bond carries any tension). When
//   the normal force exceeds it the bond breaks, irreversibly (a flag, not an ODE state); a broken
//   contact carries only compression: f_n = min(0, k_m,n (u_n - sum z_n)), and while it is open
//   (f_n = 0) the normal chain relaxes at zero force. The cut-off acts on the normal direction
//   only; use friction with it for a contact that loses its tangential force when it opens.
// - A purely linear elastic law (k_n, k_s [N/m]; seed 002's particle-wall law): chains that are
//   one free spring each, with no internal states.
// - Flow memory, carried by the chains (GKChain::with_memory, gk_chain.hpp): each Kelvin
//   element's stored displacement q_i turns into a permanent offset p_i at the rate r while the
//   free dashpot flows, dq_i/dt = ... - r q_i, dp_i/dt = r q_i. The normal chain's rate is its
//   own, r_n = sqrt(f_n^2 + f_eps^2) / (c_m,n u_c); the two tangential chains share ONE rate from
//   the tangential force vector, r_t = sqrt(f_t1^2 + f_t2^2 + f_eps^2) / (c_m,t u_c), so the law
//   is invariant to the choice of (t1, t2). The ODE form's Jacobian then depends on the state
//   (through r and dr/df); the incremental form splits the memory transfer around the chains'
//   linear step (Strang: half at the start force, half at the end force; second order).
//
// State layout of a contact (internal_count() entries): the normal chain's states (its Kelvin
// displacements, then its free dashpot's, then, with memory, its permanent offsets), then the t1
// chain's, then the t2 chain's, then the slips s_1, s_2 [m] when friction is on. The ODE and
// incremental forms share it.
#pragma once

#include <array>
#include <complex>
#include <optional>
#include <vector>

#include "vedem/contact/gk_chain.hpp"

namespace vedem {

using Vec3 = std::array<double, 3>;  // (n, t1, t2) components

constexpr double kDefaultSlipTime_s =
    1e-6;  // eta_slip = k_m,t x this when slip_viscosity_N_s_m is absent

struct ContactOptions {
  std::optional<double> friction_mu;  // Coulomb coefficient [-], >= 0; absent: no friction
  // eta_slip, > 0. Absent: k_m,t x 1e-6 s in the ODE form, the rate-independent return mapping in
  // the incremental form; given: the regularised law in both.
  std::optional<double> slip_viscosity_N_s_m;
  std::optional<double> tensile_strength_N;  // bond tensile strength [N], >= 0; absent: no cut-off
  // Throws vedem::Error naming the field, its value and the rule.
  void validate() const;
};

// Analytic Jacobian blocks of the ODE form of one contact, row-major, m = internal_count():
// df_du 3x3, df_dz 3 x m, dz_du m x 3, dz_dz m x m ("dz" the internal rates).
struct ContactJacobian {
  int m = 0;
  std::array<double, 9> df_du{};
  std::vector<double> df_dz, dz_du, dz_dz;
  void resize(int internal_count);
};

// What the incremental form carries per contact between steps.
struct ContactState {
  std::vector<double> z;  // the state layout above
  bool broken = false;    // tension cut-off exceeded (irreversible)
};

class ContactLaw {
 public:
  // Model II: tangential chain = alpha x normal chain (alpha > 0).
  static ContactLaw model_II(const GKChain& normal, double alpha,
                             const ContactOptions& options = {});
  // Model I: the tangential directions have their own chain.
  static ContactLaw model_I(const GKChain& normal, const GKChain& tangential,
                            const ContactOptions& options = {});
  // Linear elastic (particle-wall): f_n = k_n u_n, f_t = k_s u_t; k_n, k_s > 0 [N/m].
  static ContactLaw linear_elastic(double k_n_N_m, double k_s_N_m,
                                   const ContactOptions& options = {});

  const GKChain& normal() const { return normal_; }
  const GKChain& tangential() const { return tangential_; }
  const ContactOptions& options() const { return options_; }
  bool has_friction() const { return options_.friction_mu.has_value(); }
  bool has_tension_cutoff() const { return options_.tensile_strength_N.has_value(); }
  // Either chain carries flow memory (then the ODE form is nonlinear).
  bool has_memory() const { return normal_.has_memory() || tangential_.has_memory(); }
  // The memory rates [1/s] at the force f: r_n = normal().memory_rate(f_n), r_t =
  // tangential().memory_rate(f_t1, f_t2) (0 for a chain without memory).
  double normal_memory_rate(const Vec3& f) const { return normal_.memory_rate(f[0]); }
  double tangential_memory_rate(const Vec3& f) const { return tangential_.memory_rate(f[1], f[2]); }
  double eta_slip() const { return eta_slip_; }  // [N s/m], meaningful with friction

  // State layout.
  int internal_count() const { return slip_offset() + (has_friction() ? 2 : 0); }
  int offset(int direction) const;  // 0 = n, 1 = t1, 2 = t2: first index of that chain's states
  int slip_offset() const { return normal_.internal_count() + 2 * tangential_.internal_count(); }
  ContactState initial_state() const;  // all zero, intact

  // --- ODE form (z: internal_count() states; broken: the bond flag, constant during a solve) ---
  Vec3 force(const Vec3& u, const double* z, bool broken = false) const;
  void rates(const Vec3& u, const double* z, bool broken, double* dz) const;
  void jacobian(const Vec3& u, const double* z, bool broken, ContactJacobian& J) const;
  // Every entry that may be nonzero in some regime (stick or slip, intact, closed or open, any
  // memory rate) set to 1, the others to 0: a fixed sparsity pattern for the assembled Jacobian.
  void jacobian_pattern(ContactJacobian& P) const;
  // Bond breaking for an implicit integrator: margin = tensile strength - normal chain force,
  // continuous, negative when the bond must break (a CVODE root function); 1 when there is no
  // cut-off or the bond is already broken. break_if_exceeded sets broken when the margin is < 0
  // and returns true if it broke now.
  double bond_margin(const Vec3& u, const double* z, bool broken = false) const;
  bool break_if_exceeded(const Vec3& u, const double* z, bool& broken) const;

  // --- Incremental form for explicit stepping ---
  // Advance the state over dt with u moving linearly from u0 to u1 and return f at the end. Per
  // direction the GK chain's exact-exponential step (GKChain::step); then the tension cut-off
  // (if the intact bond's end force exceeds the strength it breaks; a broken contact whose end
  // force would be tensile ends the step at f_n = 0, the chain relaxing at zero force) and the
  // Coulomb return mapping (if |f_t| > mu max(0, -f_n) at the end of the step, f_t is scaled back
  // onto the cap along its own direction, the chains advance at that force and the difference
  // goes into the slip; with slip_viscosity_N_s_m given, f_t is scaled back only to the cap plus
  // the relaxed excess, see the header). With memory, half of the memory transfer
  // (GKChain::transfer_memory) at the rates of the start force before all that and half at the
  // rates of the end force after it (Strang splitting; the transfer does not change the force).
  // Afterwards force(u1, s.z, s.broken) equals the returned force.
  struct StepCoefficients {
    GKChain::StepCoefficients normal, tangential;
  };
  StepCoefficients step_coefficients(double dt) const;
  Vec3 step(const Vec3& u0, const Vec3& u1, const StepCoefficients& coeffs, ContactState& s) const;
  Vec3 step(const Vec3& u0, const Vec3& u1, double dt, ContactState& s) const;
  // The same step on a state held elsewhere (z: internal_count() entries, e.g. inside an
  // assembled state vector), with the normal and tangential chains' coefficients given apart.
  Vec3 step(const Vec3& u0, const Vec3& u1, const GKChain::StepCoefficients& normal,
            const GKChain::StepCoefficients& tangential, double* z, bool& broken) const;

  // Bonded linear stiffness per direction, k*(w) [N/m] (no friction, no cut-off).
  std::complex<double> normal_stiffness(double omega_rad_s) const {
    return normal_.stiffness(omega_rad_s);
  }
  std::complex<double> tangential_stiffness(double omega_rad_s) const {
    return tangential_.stiffness(omega_rad_s);
  }

 private:
  ContactLaw(GKChain normal, GKChain tangential, const ContactOptions& options);
  double normal_chain_force(double u_n, const double* z) const;

  GKChain normal_, tangential_;
  ContactOptions options_;
  double eta_slip_ = 0.0;
};

}  // namespace vedem
