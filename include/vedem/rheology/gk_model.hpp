// vedem::GKModel: the generalized Kelvin (GK) family of linear viscoelastic laws.
//
// A free spring E_m [Pa], an optional free dashpot C_m [Pa s] and N Kelvin elements
// (spring E_i [Pa] parallel to dashpot C_i [Pa s], retardation time tau_i = C_i / E_i [s]), in
// series:
//   complex compliance  J*(w) = 1/E_m + 1/(i w C_m) + sum_i 1/(E_i + i w C_i)      [1/Pa], w
//   [rad/s] complex modulus     G*(w) = 1/J*(w) = G' + i G''                            [Pa] phase
//   angle         phi   = atan2(-Im J*, Re J*) = atan2(G'', G')             [deg in the API] creep
//   compliance    J(t)  = 1/E_m + t/C_m + sum_i (1 - exp(-t/tau_i)) / E_i  [1/Pa], t [s]
// Burgers is N = 1, Maxwell N = 0, Kelvin-Voigt one element and no free spring, a "solid" has no
// free dashpot (it has an equilibrium modulus). The same law serves shear (G) and axial (E) data.
// The relaxation modulus is in prony.hpp.
#pragma once

#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "vedem/core/constants.hpp"

namespace vedem {

struct KelvinElement {
  double E_Pa = 0.0;    // spring
  double C_Pa_s = 0.0;  // dashpot
  double tau_s() const { return C_Pa_s / E_Pa; }
};

class GKModel {
 public:
  // Em_Pa: the free spring; std::nullopt only for Kelvin-Voigt-like laws without one.
  // Cm_Pa_s: the free dashpot, std::nullopt for a solid. Every given value must be positive and
  // finite; a model needs at least one element. Throws vedem::Error naming the parameter.
  GKModel(std::optional<double> Em_Pa, std::optional<double> Cm_Pa_s,
          std::vector<KelvinElement> kelvin);

  static GKModel generalized_kelvin(double Em_Pa, double Cm_Pa_s,
                                    std::vector<KelvinElement> kelvin);
  static GKModel solid(double Em_Pa, std::vector<KelvinElement> kelvin);  // no free dashpot
  static GKModel burgers(double Em_Pa, double Cm_Pa_s, double E1_Pa, double C1_Pa_s);
  static GKModel maxwell(double Em_Pa, double Cm_Pa_s);
  static GKModel kelvin_voigt(double E_Pa, double C_Pa_s);

  bool has_free_spring() const { return Em_.has_value(); }
  bool has_free_dashpot() const { return Cm_.has_value(); }
  bool is_solid() const { return !Cm_.has_value(); }
  // Throws vedem::Error when absent.
  double Em_Pa() const;
  double Cm_Pa_s() const;
  const std::optional<double>& free_spring() const { return Em_; }
  const std::optional<double>& free_dashpot() const { return Cm_; }
  const std::vector<KelvinElement>& kelvin() const { return kelvin_; }
  std::size_t kelvin_count() const { return kelvin_.size(); }
  // "maxwell" | "burgers" | "kelvin" | "solid_gk" | "gk" (the material-file `kind`).
  std::string kind() const;
  // Number of free parameters (2 per element present).
  int parameter_count() const;

  std::complex<double> compliance(double omega_rad_s) const;  // J* [1/Pa]
  std::complex<double> modulus(double omega_rad_s) const;     // G* [Pa]
  double modulus_abs_Pa(double omega_rad_s) const;            // |G*|
  double phase_deg(double omega_rad_s) const;                 // in [0, 90]
  double storage_Pa(double omega_rad_s) const;                // G'
  double loss_Pa(double omega_rad_s) const;                   // G''
  double creep_compliance(double t_s) const;                  // J(t) [1/Pa]
  // Rate dJ/dt [1/(Pa s)].
  double creep_rate(double t_s) const;
  // lim_{t->inf} 1/J(t): positive for a solid with a free spring, 0 for a liquid.
  double equilibrium_modulus_Pa() const;
  // lim_{t->0+} 1/J(t): E_m, or +inf without a free spring.
  double glassy_modulus_Pa() const;

  // Every spring and dashpot times `factor` (> 0): the model of a contact k = E A/L delta.
  GKModel scaled(double factor) const;
  // Every dashpot times aT (> 0): the model at another temperature under time-temperature
  // superposition, J*_T(w) = J*_ref(aT w).
  GKModel time_scaled(double aT) const;

 private:
  std::optional<double> Em_;
  std::optional<double> Cm_;
  std::vector<KelvinElement> kelvin_;
};

inline double omega_from_hz(double f_Hz) { return 2.0 * kPi * f_Hz; }

}  // namespace vedem
