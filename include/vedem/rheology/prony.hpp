// vedem::PronySeries: the generalized Maxwell (Prony) form of a GK law, and its exact
// interconversion from the GK compliance.
//   relaxation modulus  G(t)  = G_e + sum_j g_j exp(-t / lambda_j)          [Pa], t [s]
//   complex modulus     G*(w) = G_e + sum_j g_j i w lambda_j / (1 + i w lambda_j)
// G*(s) = 1 / J*(s) is rational in s; its poles -1/lambda_j are the zeros of the GK compliance on
// the negative real axis (one between each pair of GK retardation poles, and one beyond the
// fastest when there is a free spring) and g_j follow from the residues, so the conversion is exact
// to root-finding round-off. G_e is the equilibrium modulus (0 for a liquid), G(0) = E_m.
#pragma once

#include <complex>
#include <vector>

#include "vedem/rheology/gk_model.hpp"

namespace vedem {

struct MaxwellElement {
  double G_Pa = 0.0;      // relaxation strength g_j
  double lambda_s = 0.0;  // relaxation time
};

struct PronySeries {
  double G_e_Pa = 0.0;  // equilibrium modulus
  std::vector<MaxwellElement> elements;

  double relaxation_modulus_Pa(double t_s) const;
  std::complex<double> modulus(double omega_rad_s) const;
  // G(0+) = G_e + sum g_j.
  double glassy_modulus_Pa() const;
};

// Exact interconversion. Needs a free spring (a Kelvin-Voigt law has an instantaneous viscous
// response that no Prony series holds): throws vedem::Error otherwise.
PronySeries to_prony(const GKModel& model);

}  // namespace vedem
