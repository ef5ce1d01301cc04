// The test spectrum shared by the rheology tests: a 9-element GK law with retardation times
// 1e-5 .. 1e3 s and binder-like strengths (E_i = 2e8 Pa / 2^i), a liquid (free dashpot 5e9 Pa s)
// or a solid, free spring 3e8 Pa.
#pragma once

#include <cmath>
#include <vector>

#include "vedem/rheology/gk_model.hpp"

namespace vedem::testing {

inline GKModel wide_gk(bool solid) {
  std::vector<KelvinElement> k;
  for (int i = 0; i < 9; ++i) {
    const double tau = std::pow(10.0, -5.0 + i);
    const double E = 2e8 / std::pow(2.0, i);
    k.push_back({E, E * tau});
  }
  return solid ? GKModel::solid(3e8, k) : GKModel::generalized_kelvin(3e8, 5e9, k);
}

}  // namespace vedem::testing
