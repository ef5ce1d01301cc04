#include "vedem/diagnose/dem/bonds.hpp"

#include <cmath>
#include <optional>

#include "vedem/core/format.hpp"
#include "vedem/experiment/delta_calibration.hpp"
#include "vedem/experiment/plate_tests.hpp"

namespace vedem::diagnose::dem {

using calibrate::ModulusKind;

GKModel law_at(const ExtendedModel& m, std::size_t g, ModulusKind kind) {
  const double bT = m.vertical ? std::pow(10.0, m.log10_bT[g]) : 1.0;
  const double aT = std::pow(10.0, m.log10_aT[g]);
  // The shear law at this temperature (with a second mechanism, both chains in one, the second's
  // times moved by its own relative shift).
  const GKModel shear = m.shear_law_at(static_cast<int>(g));
  if (kind == ModulusKind::axial && m.has_axial_rows)
    return (m.axial ? *m.axial : shear.scaled(m.axial_ratio)).scaled(bT).time_scaled(aT);
  return shear.scaled(bT).time_scaled(aT);
}

BondMaterial bond_at(const ExtendedModel& m, std::size_t g, ModulusKind kind, double delta,
                     double alpha) {
  if (m.axial)
    return BondMaterial{law_at(m, g, ModulusKind::axial), law_at(m, g, ModulusKind::shear), delta,
                        1.0};
  return BondMaterial{law_at(m, g, kind), std::nullopt, delta, alpha};
}

std::string bonds_text(const ExtendedModel& m, ModulusKind kind, double alpha) {
  if (m.axial)
    return "Model I: normal chains from the axial law, tangential chains from the shear law";
  return std::string("Model II: the ") +
         (kind == ModulusKind::shear ? "shear law"
          : m.has_axial_rows ? "axial law c G* (c = " + format_significant(m.axial_ratio, 4) + ")"
                             : "law") +
         " in every bond, tangential = alpha " + format_significant(alpha, 3) + " x normal";
}

BondDelta bond_delta(const Specimen& specimen, const SystemOptions& so, double alpha,
                     const ExtendedModel& m, ModulusKind kind, double f_Hz) {
  const std::size_t ref = static_cast<std::size_t>(m.ref_group);
  const GKModel law_ref = law_at(m, ref, kind);
  BondDelta out;
  if (!m.axial) {
    const DeltaCalibration dc = calibrate_delta(specimen, law_ref, alpha, so, {f_Hz});
    out.delta = dc.delta;
    out.spread = dc.spread;
  } else {
    const DemSystem sys(specimen, BondMaterials(bond_at(m, ref, kind, 1.0, alpha)), so);
    const FrequencyPoint fp = frequency_point_exact(sys, f_Hz, false);
    out.delta = law_ref.modulus_abs_Pa(omega_from_hz(f_Hz)) / fp.modulus_Pa;
  }
  return out;
}

}  // namespace vedem::diagnose::dem
