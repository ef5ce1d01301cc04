// Shared set-ups of the verification cases: small specimens and the seed 002 M-0 law.
#pragma once

#include <cmath>

#include "vedem/experiment/plate_tests.hpp"
#include "vedem/experiment/reference_cases.hpp"
#include "vedem/integrate/cvode_integrator.hpp"
#include "vedem/rheology/gk_model.hpp"
#include "vedem/specimen/cubic_array.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem::verification {

// The reference law and specimen live in the library (experiment/reference_cases.hpp), shared
// with `vedem verify`.
using vedem::m0_30C;
using vedem::small_cubic;

inline BondMaterials uniform(const GKModel& law, double delta = 1.9, double alpha = 0.5) {
  return uniform_bonds(law, delta, alpha);
}

// An integrator factory for the plate tests: CVODE with these options.
inline IntegratorFactory cvode_factory(const CvodeOptions& o) {
  return [o](const DemSystem& s, PlateInput in) {
    return std::make_unique<CvodeIntegrator>(s, std::move(in), o);
  };
}

}  // namespace vedem::verification
