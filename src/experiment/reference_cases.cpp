#include "vedem/experiment/reference_cases.hpp"

#include "vedem/specimen/cubic_array.hpp"

namespace vedem {

GKModel m0_30C() {
  const double k = 1e3;  // the table is in kPa and kPa s
  return GKModel::generalized_kelvin(3.4e5 * k, 3e3 * k,
                                     {{2.3e5 * k, 230 * k},
                                      {1.2e5 * k, 1.2e3 * k},
                                      {2.7e4 * k, 2.7e3 * k},
                                      {5.9e3 * k, 5.9e3 * k},
                                      {1.3e3 * k, 1.3e4 * k},
                                      {350 * k, 3.5e4 * k},
                                      {190 * k, 1.9e5 * k},
                                      {5.2 * k, 5.2e4 * k},
                                      {4.5e3 * k, 4.5e8 * k}});
}

Specimen small_cubic(double diameter_m, double height_m) {
  CubicArrayOptions o;
  o.diameter_m = diameter_m;
  o.height_m = height_m;
  o.radius_m = 2e-4;
  o.mass_basis = CubicArrayOptions::MassBasis::cell;
  return make_cubic_array(o);
}

BondMaterials uniform_bonds(const GKModel& law, double delta, double alpha) {
  return BondMaterials(BondMaterial{law, std::nullopt, delta, alpha});
}

}  // namespace vedem
