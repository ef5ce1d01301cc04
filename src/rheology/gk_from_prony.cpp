// to_gk, with_parallel_spring (gk_from_prony.hpp).
#include "vedem/rheology/gk_from_prony.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "vedem/core/error.hpp"

namespace vedem {

namespace {

// G*(-p) and its slope on the negative real axis (see the header), with merged distinct rates.
struct RealAxisModulus {
  double G_e = 0.0;
  std::vector<double> rate, g;  // rho_j ascending, g_j

  double value(double p) const {
    double G = G_e;
    for (std::size_t j = 0; j < rate.size(); ++j) G += g[j] * p / (p - rate[j]);
    return G;
  }
  // S(p) = -dG/dp > 0.
  double slope(double p) const {
    double S = 0.0;
    for (std::size_t j = 0; j < rate.size(); ++j) {
      const double q = p - rate[j];
      S += g[j] * rate[j] / (q * q);
    }
    return S;
  }
};

// The zero of the decreasing function on (lo, hi) (value > 0 near lo, < 0 near hi): bisection in
// log p (the bracket may span many decades; lo = 0 halves towards 0), to the resolution of doubles.
double find_zero(const RealAxisModulus& f, double lo, double hi) {
  for (int it = 0; it < 2000; ++it) {
    const double mid = lo > 0.0 ? std::sqrt(lo * hi) : 0.5 * hi;
    if (!(mid > lo && mid < hi)) break;
    if (f.value(mid) > 0.0)
      lo = mid;
    else
      hi = mid;
  }
  return lo > 0.0 ? std::sqrt(lo * hi) : 0.5 * hi;
}

}  // namespace

GKModel to_gk(const PronySeries& s) {
  if (!(std::isfinite(s.G_e_Pa) && s.G_e_Pa >= 0.0))
    throw Error("to_gk: G_e_Pa = " + format_value(s.G_e_Pa) + " must be >= 0 and finite");
  std::vector<std::pair<double, double>> rg;
  for (std::size_t j = 0; j < s.elements.size(); ++j) {
    const auto& e = s.elements[j];
    const std::string k = "to_gk: elements[" + std::to_string(j + 1) + "].";
    if (!(std::isfinite(e.G_Pa) && e.G_Pa > 0.0))
      throw Error(k + "G_Pa = " + format_value(e.G_Pa) + " must be positive and finite");
    if (!(std::isfinite(e.lambda_s) && e.lambda_s > 0.0))
      throw Error(k + "lambda_s = " + format_value(e.lambda_s) + " must be positive and finite");
    rg.emplace_back(1.0 / e.lambda_s, e.G_Pa);
  }
  if (rg.empty()) {
    if (!(s.G_e_Pa > 0.0)) throw Error("to_gk: a Prony series needs G_e_Pa > 0 or an element");
    return GKModel::solid(s.G_e_Pa, {});
  }
  std::sort(rg.begin(), rg.end());
  RealAxisModulus f;
  f.G_e = s.G_e_Pa;
  for (const auto& [r, g] : rg) {
    if (!f.rate.empty() && std::abs(r - f.rate.back()) <= 1e-12 * r) {
      f.g.back() += g;
    } else {
      f.rate.push_back(r);
      f.g.push_back(g);
    }
  }
  double Gg = s.G_e_Pa, eta0 = 0.0;
  for (std::size_t j = 0; j < f.rate.size(); ++j) {
    Gg += f.g[j];
    eta0 += f.g[j] / f.rate[j];
  }
  std::vector<KelvinElement> kelvin;
  auto add = [&](double p) {
    const double S = f.slope(p);
    kelvin.push_back(KelvinElement{p * S, S});
  };
  if (s.G_e_Pa > 0.0) add(find_zero(f, 0.0, f.rate.front()));
  for (std::size_t j = 0; j + 1 < f.rate.size(); ++j) add(find_zero(f, f.rate[j], f.rate[j + 1]));
  if (s.G_e_Pa > 0.0) return GKModel::solid(Gg, std::move(kelvin));
  return GKModel::generalized_kelvin(Gg, eta0, std::move(kelvin));
}

GKModel with_parallel_spring(const GKModel& law, double E_Pa) {
  if (!(std::isfinite(E_Pa) && E_Pa >= 0.0))
    throw Error("with_parallel_spring: E_Pa = " + format_value(E_Pa) + " must be >= 0 and finite");
  PronySeries p = to_prony(law);
  p.G_e_Pa += E_Pa;
  return to_gk(p);
}

}  // namespace vedem
