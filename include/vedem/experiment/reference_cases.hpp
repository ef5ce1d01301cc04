// vedem reference cases: the law and the small specimens that the verification cases and
// `vedem verify` run on, so both check the same physics.
//   m0_30C(): seed 002 Table 2, mastic M-0 at 30 C, a 9-element generalized Kelvin law in SI
//             (Em = 340 MPa, Cm = 3 MPa s, retardation times 1e-3 .. 1e5 s).
//   small_cubic(): a cubic-array cylinder of r = 0.2 mm spheres (default 4 mm x 2 mm: 5 layers,
//             345 particles, 207 free), masses from the cell volume.
#pragma once

#include "vedem/rheology/gk_model.hpp"
#include "vedem/specimen/specimen.hpp"
#include "vedem/system/bond_material.hpp"

namespace vedem {

GKModel m0_30C();
Specimen small_cubic(double diameter_m = 4e-3, double height_m = 2e-3);
// Every bond with `law` (Model II).
BondMaterials uniform_bonds(const GKModel& law, double delta = 1.9, double alpha = 0.5);

}  // namespace vedem
