// Contact laws shared by the contact tests: a 9-element GK law with retardation times 1e-5..1e3 s
// (one per decade) and the seed 002 M-0 30 C Burgers law, both at contact level through
// k = E A / L delta with a representative Laguerre facet (A = 3e-8 m^2, L = 3.75e-4 m, delta
// = 1.9).
#pragma once

#include <cmath>
#include <vector>

#include "vedem/contact/gk_chain.hpp"
#include "vedem/rheology/gk_model.hpp"

namespace vedem::testing {

constexpr double kArea = 3e-8, kLength = 3.75e-4, kDelta = 1.9;

inline GKModel gk9_macro() {
  const double E[9] = {2.3e8, 1.2e8, 2.7e7, 5.9e6, 1.3e6, 3.5e5, 1.9e5, 5.2e4, 4.5e4};
  std::vector<KelvinElement> kelvin;
  for (int i = 0; i < 9; ++i)
    kelvin.push_back({E[i], E[i] * std::pow(10.0, i - 5)});  // tau 1e-5..1e3
  return GKModel::generalized_kelvin(3.4e8, 3.0e6, kelvin);
}

inline GKModel burgers_macro() { return GKModel::burgers(7.47e7, 2.53e6, 1.87e6, 1.87e6); }

inline GKChain gk9_chain() { return GKChain::from_macro(gk9_macro(), kArea, kLength, kDelta); }
inline GKChain burgers_chain() {
  return GKChain::from_macro(burgers_macro(), kArea, kLength, kDelta);
}

}  // namespace vedem::testing
