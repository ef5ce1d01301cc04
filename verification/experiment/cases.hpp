// Shared set-ups of the verification cases: small specimens and the seed 002 M-0 law.
#pragma once

#include <cmath>

#include "vedem/experiment/plate_tests.hpp"
#include "vedem/integrate/cvode_integrator.hpp"
#include "vedem/rheology/gk_model.hpp"
#include "vedem/specimen/cubic_array.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem::verification {

// Seed 002 Table 2, M-0 at 30 C, in SI (retardation times 1e-3 .. 1e5 s).
inline GKModel m0_30C() {
  const double k = 1e3;
  return GKModel::generalized_kelvin(
      3.4e5 * k, 3e3 * k,
      {{2.3e5 * k, 230 * k}, {1.2e5 * k, 1.2e3 * k}, {2.7e4 * k, 2.7e3 * k}, {5.9e3 * k, 5.9e3 * k},
       {1.3e3 * k, 1.3e4 * k}, {350 * k, 3.5e4 * k}, {190 * k, 1.9e5 * k}, {5.2 * k, 5.2e4 * k},
       {4.5e3 * k, 4.5e8 * k}});
}

// A cubic array cylinder: D = 4 mm, 5 layers of r = 0.2 mm spheres (345 particles, 207 free).
inline Specimen small_cubic(double diameter_m = 4e-3, double height_m = 2e-3) {
  CubicArrayOptions o;
  o.diameter_m = diameter_m;
  o.height_m = height_m;
  o.radius_m = 2e-4;
  o.mass_basis = CubicArrayOptions::MassBasis::cell;
  return make_cubic_array(o);
}

inline BondMaterials uniform(const GKModel& law, double delta = 1.9, double alpha = 0.5) {
  return BondMaterials(BondMaterial{law, std::nullopt, delta, alpha});
}

// An integrator factory for the plate tests: CVODE with these options.
inline IntegratorFactory cvode_factory(const CvodeOptions& o) {
  return [o](const DemSystem& s, PlateInput in) { return std::make_unique<CvodeIntegrator>(s, std::move(in), o); };
}

}  // namespace vedem::verification
