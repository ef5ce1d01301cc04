#include "vedem/rheology/prony.hpp"

#include <algorithm>
#include <cmath>

#include "vedem/core/error.hpp"

namespace vedem {

double PronySeries::relaxation_modulus_Pa(double t) const {
  double G = G_e_Pa;
  for (const auto& e : elements) G += e.G_Pa * std::exp(-t / e.lambda_s);
  return G;
}

std::complex<double> PronySeries::modulus(double omega) const {
  std::complex<double> G = G_e_Pa;
  for (const auto& e : elements) {
    const std::complex<double> iwl(0.0, omega * e.lambda_s);
    G += e.G_Pa * iwl / (1.0 + iwl);
  }
  return G;
}

double PronySeries::glassy_modulus_Pa() const {
  double G = G_e_Pa;
  for (const auto& e : elements) G += e.G_Pa;
  return G;
}

namespace {

// The GK compliance on the negative real axis, s = -p (p > 0), written with retardation rates
// r_i = 1/tau_i: J(-p) = 1/Em - 1/(p Cm) + sum_i (1/E_i) r_i / (r_i - p). It increases strictly
// with p between its poles (p = 0 with a free dashpot, p = r_i).
struct RealAxisCompliance {
  double inv_Em = 0.0;
  double inv_Cm = 0.0;        // 0 for a solid
  std::vector<double> rate;   // r_i, ascending, distinct
  std::vector<double> inv_E;  // 1/E_i of the elements merged at that rate

  double value(double p) const {
    double J = inv_Em - (inv_Cm > 0.0 ? inv_Cm / p : 0.0);
    for (std::size_t i = 0; i < rate.size(); ++i) J += inv_E[i] * rate[i] / (rate[i] - p);
    return J;
  }
  // dJ/dp > 0.
  double slope(double p) const {
    double d = inv_Cm > 0.0 ? inv_Cm / (p * p) : 0.0;
    for (std::size_t i = 0; i < rate.size(); ++i) {
      const double q = rate[i] - p;
      d += inv_E[i] * rate[i] / (q * q);
    }
    return d;
  }
};

// The zero of the increasing function f on (lo, hi), f(lo+) = -inf or < 0, f(hi-) > 0: bisection in
// log p (the bracket may span many decades), to the resolution of doubles.
double find_zero(const RealAxisCompliance& f, double lo, double hi) {
  for (int it = 0; it < 400; ++it) {
    const double mid = (lo > 0.0) ? std::sqrt(lo * hi) : 0.5 * hi;
    if (!(mid > lo && mid < hi)) break;
    if (f.value(mid) < 0.0)
      lo = mid;
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

PronySeries to_prony(const GKModel& model) {
  if (!model.has_free_spring())
    throw Error("to_prony: a " + model.kind() +
                " law has no free spring, so its relaxation modulus has an instantaneous viscous "
                "part that no Prony series represents");
  RealAxisCompliance f;
  f.inv_Em = 1.0 / model.Em_Pa();
  f.inv_Cm = model.has_free_dashpot() ? 1.0 / model.Cm_Pa_s() : 0.0;
  // Elements with the same retardation time act as one element of compliance sum 1/E_i.
  std::vector<std::pair<double, double>> rates;
  for (const auto& k : model.kelvin()) rates.emplace_back(1.0 / k.tau_s(), 1.0 / k.E_Pa);
  std::sort(rates.begin(), rates.end());
  for (const auto& [r, invE] : rates) {
    if (!f.rate.empty() && std::abs(r - f.rate.back()) <= 1e-12 * r) {
      f.inv_E.back() += invE;
    } else {
      f.rate.push_back(r);
      f.inv_E.push_back(invE);
    }
  }

  PronySeries out;
  out.G_e_Pa = model.equilibrium_modulus_Pa();
  // Brackets: (0, r_1) only for a liquid, then (r_k, r_{k+1}), then (r_N, inf).
  std::vector<std::pair<double, double>> brackets;
  if (f.inv_Cm > 0.0) brackets.emplace_back(0.0, f.rate.empty() ? -1.0 : f.rate.front());
  for (std::size_t k = 0; k + 1 < f.rate.size(); ++k)
    brackets.emplace_back(f.rate[k], f.rate[k + 1]);
  if (!f.rate.empty()) brackets.emplace_back(f.rate.back(), -1.0);
  for (auto [lo, hi] : brackets) {
    if (hi < 0.0) {  // open to the right: J -> 1/Em > 0 as p -> inf
      hi = std::max(lo, f.inv_Cm > 0.0 ? f.inv_Cm / f.inv_Em : 1.0) * 2.0;
      while (f.value(hi) <= 0.0) hi *= 2.0;
    }
    const double p = find_zero(f, lo, hi);
    // Residue of G = 1/J at s = -p is 1/J'(s) with J'(s) = -slope(p); g p = -residue.
    out.elements.push_back({1.0 / (p * f.slope(p)), 1.0 / p});
  }
  return out;
}

}  // namespace vedem
