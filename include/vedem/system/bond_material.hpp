// vedem::BondMaterial and vedem::BondMaterials: which macroscopic law each bond carries.
// A bond between particles of phases a and b carries, in its normal direction, the contact chain
//   k = E A / L * delta,  c = C A / L * delta      (seed 002 eqs 36-37; A [m^2], L [m])
// of the macroscopic GK law of the pair (a, b); its two tangential directions carry alpha times the
// normal chain ("Model II") or the chain of a separate tangential law ("Model I", seed 000).
// Particle-plate contacts either bond the particle rigidly to the plate or carry a linear elastic
// wall law k_n = E_wall A / L * delta, k_s = alpha_wall k_n (seed 002's wall contacts).
// Optional Coulomb friction of a bond (contact/contact_law.hpp): its tangential force is limited to
// mu max(0, -f_n) (none in tension), with a regularised viscoplastic slip in the ODE form,
//   ds/dt = (|f_t| - mu max(0, -f_n))_+ / eta_slip * f_t / |f_t|,  eta_slip = k_m,t * slip_time_s,
// so the excess tangential force relaxes in about slip_time_s [s]. With slip_time_s given, the
// explicit integrator's incremental form integrates the same regularised law; without it the ODE
// form uses 1e-6 s and the incremental form the rate-independent Coulomb return mapping (the limit
// slip_time_s -> 0). Friction makes the assembled system nonlinear (its Jacobian depends on the
// state). Wall contacts have none.
// Optional flow memory (rheology/flow_memory_law.hpp at contact level, contact/gk_chain.hpp): with
// memory_strain = gamma_c [-], every chain of the bond (normal and tangential) gets the memory
// displacement u_c = gamma_c L [m] (L the bond length), and each Kelvin element's stored
// displacement turns into a permanent offset at the rate |flow rate| / u_c while the free dashpot
// flows. It acts only on laws with a free dashpot and Kelvin elements (otherwise the bond is the
// linear one); where it acts the assembled system is nonlinear, like with friction. Wall contacts
// have none.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>

#include "vedem/rheology/gk_model.hpp"

namespace vedem {

struct BondMaterial {
  BondMaterial(GKModel normal_law, std::optional<GKModel> tangential_law = std::nullopt,
               double delta_ = 1.0, double alpha_ = 1.0)
      : normal(std::move(normal_law)),
        tangential(std::move(tangential_law)),
        delta(delta_),
        alpha(alpha_) {}
  GKModel normal;                     // macroscopic law (E [Pa], C [Pa s]) of the normal direction
  std::optional<GKModel> tangential;  // Model I: its own tangential law; absent: alpha x normal
  double delta = 1.0;                 // calibrated adjustment factor [-]
  double alpha = 1.0;                 // tangential / normal stiffness ratio [-] (Model II)
  std::optional<double> friction_mu;  // Coulomb coefficient [-], >= 0; absent: no friction
  std::optional<double> slip_time_s;  // eta_slip / k_m,t [s], > 0 (needs friction_mu); see above
  std::optional<double> memory_strain;  // gamma_c [-], > 0; absent: no flow memory (see above)
  // delta, alpha positive and finite; friction_mu >= 0 and finite; slip_time_s > 0, only with
  // friction; memory_strain positive and finite.
  void validate() const;
};

struct WallLaw {
  double E_Pa = 0.0;  // modulus of the elastic wall contact
  double delta = 1.0;
  double alpha = 1.0;  // shear / normal
  void validate() const;
};

class BondMaterials {
 public:
  // The law of every pair not set otherwise (nullopt: pairs must be set one by one).
  explicit BondMaterials(std::optional<BondMaterial> default_law = std::nullopt);
  // The law of the unordered phase pair (a, b).
  void set(int phase_a, int phase_b, BondMaterial law);
  // Throws vedem::Error naming the pair (with phase names when given) if no law is set.
  const BondMaterial& get(int phase_a, int phase_b, const std::string& name_a = "",
                          const std::string& name_b = "") const;
  // The same laws without the flow-memory extension (memory_strain cleared): the linear part, on
  // which the frequency-domain solver can work (e.g. to choose a density scale).
  BondMaterials without_memory() const;
  bool has_memory() const;  // some law carries memory_strain

 private:
  std::optional<BondMaterial> default_;
  std::map<std::pair<int, int>, BondMaterial> pairs_;
};

}  // namespace vedem
