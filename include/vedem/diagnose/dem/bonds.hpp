// vedem::diagnose::dem bonds: which contact law a diagnosed model puts in the DEM's bonds, and the
// delta that calibrates it.
//   law at group g      X*_g(w) = bT_g X*(aT_g w) of the test's rows: the shear law for shear rows;
//                       for axial rows beside shear rows the separate axial chain, or c G*; for
//                       data with axial rows only, the law itself (ExtendedModel::predict without
//                       the replicate factors and the instrument's inertia)
//   Model II            the law of the test's own rows in every bond, tangential = alpha x normal:
//                       with one delta it reproduces that law exactly (the identity); for axial
//                       rows it is c G*, so the uniaxial DEM's E*/G* is the fitted c, not a DEM
//                       prediction
//   Model I (direct)    for a model with a separate axial chain (normal_shear_mismatch): normal
//                       chains from the axial law E*, tangential chains from the shear law G*,
//                       each k = X A / L delta with one delta (k_t / k_n = G* / E*, about 1/3).
//                       On a cubic array torsion strains only the tangential chains of the vertical
//                       bonds and uniaxial loading only the normal ones, so the DEM is the law
//                       there; on a random packing both chains act in both tests, and the departure
//                       is the DEM's homogenisation error. model_I.hpp calibrates the better form.
//   delta               at Tref and one frequency f: Model II by calibrate_delta (one quasi-static
//                       solve); Model I by the same rule, delta = |X*_law(f)| / |X*_DEM,delta=1(f)|
// Units: Pa, Hz.
#pragma once

#include <cstddef>
#include <string>

#include "vedem/calibrate/dataset.hpp"
#include "vedem/diagnose/extended_model.hpp"
#include "vedem/rheology/gk_model.hpp"
#include "vedem/specimen/specimen.hpp"
#include "vedem/system/bond_material.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem::diagnose::dem {

// bT_g X*(aT_g w) for rows of `kind` at temperature group g.
GKModel law_at(const ExtendedModel& m, std::size_t g, calibrate::ModulusKind kind);

// The bond of the DEM of m in a test of `kind` at group g (Model I direct with a separate axial
// chain, else Model II with the scenario's alpha).
BondMaterial bond_at(const ExtendedModel& m, std::size_t g, calibrate::ModulusKind kind,
                     double delta, double alpha);

// "Model I: ..." or "Model II: ...": the bond_at rule in words.
std::string bonds_text(const ExtendedModel& m, calibrate::ModulusKind kind, double alpha);

struct BondDelta {
  double delta = 0.0;
  double spread = 0.0;  // calibrate_delta's spread over its frequencies (0 for Model I)
};

// delta of the bonds of m at its reference group, one quasi-static solve at f_Hz (reduced).
BondDelta bond_delta(const Specimen& specimen, const SystemOptions& so, double alpha,
                     const ExtendedModel& m, calibrate::ModulusKind kind, double f_Hz);

}  // namespace vedem::diagnose::dem
