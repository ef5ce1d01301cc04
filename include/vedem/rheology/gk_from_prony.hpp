// vedem::to_gk: the exact conversion of a Prony (generalized Maxwell) series back to a GK law, the
// inverse of to_prony (prony.hpp). With relaxation rates rho_j = 1/lambda_j and s = -p (p > 0),
//   G*(-p) = G_e + sum_j g_j p / (p - rho_j)            [Pa]
// falls strictly with p between its poles rho_j, so J* = 1/G* has one real pole in each interval
// (rho_j, rho_j+1) and one in (0, rho_1) when G_e > 0; for G_e = 0 its pole is at s = 0 (the free
// dashpot). Each pole p_k gives a Kelvin element of retardation time tau_k = 1/p_k and, with
// S(p) = sum_j g_j rho_j / (p - rho_j)^2 = dG*/ds,
//   E_k = p_k S(p_k) [Pa],  C_k = S(p_k) [Pa s];
// the free spring is the glassy modulus E_m = G_e + sum_j g_j, the free dashpot (liquid)
// C_m = sum_j g_j lambda_j (the zero-shear viscosity). Exact to root-finding round-off.
// Used to put a spring E in parallel with a GK law L: to_gk({E + G_e(L), to_prony(L).elements}).
#pragma once

#include "vedem/rheology/gk_model.hpp"
#include "vedem/rheology/prony.hpp"

namespace vedem {

// Needs G_e >= 0 and at least one element, every g_j and lambda_j positive and finite (elements
// with the same lambda are merged); throws vedem::Error naming the value otherwise.
GKModel to_gk(const PronySeries& series);

// The GK law of `law` (with a free spring) in parallel with a spring E_Pa >= 0:
// G*(w) = E_Pa + G*_law(w). A liquid law becomes a solid with equilibrium modulus E_Pa.
GKModel with_parallel_spring(const GKModel& law, double E_Pa);

}  // namespace vedem
