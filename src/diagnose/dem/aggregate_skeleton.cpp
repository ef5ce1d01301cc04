#include "vedem/diagnose/dem/aggregate_skeleton.hpp"

#include <cmath>

#include "vedem/core/constants.hpp"
#include "vedem/diagnose/dem/moduli.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/rheology/gk_from_prony.hpp"
#include "vedem/scenario/build.hpp"
#include "vedem/specimen/phases.hpp"
#include "vedem/system/bond_material.hpp"

namespace vedem::diagnose::dem {

AggregateChoice aggregate_choice(const Scenario& sc, const std::optional<double>& option) {
  AggregateChoice c;
  for (const auto& ph : sc.specimen.phases)
    if (ph.name == "aggregate") {
      c.fraction = ph.volume_fraction;
      c.seed = ph.seed;
      c.source = "scenario [[specimen.phases]] aggregate";
    }
  if (option) {
    c.fraction = *option;
    c.source = "--dem-aggregate-fraction";
  }
  return c;
}

TwoPhaseSpecimen two_phase_specimen(const Specimen& specimen, const AggregateChoice& choice) {
  TwoPhaseSpecimen t{specimen, 0.0, 0, 0, 0.0};
  assign_phases_random(t.specimen, {"mastic", "aggregate"},
                       {1.0 - choice.fraction, choice.fraction}, choice.seed);
  t.fraction_achieved = phase_volume_fractions(t.specimen).at(1);
  const auto& particles = t.specimen.particles;
  for (const auto& p : particles) t.aggregate_particles += p.phase == 1 ? 1 : 0;
  for (const auto& b : t.specimen.bonds)
    t.skeleton_bonds += particles[static_cast<std::size_t>(b.i)].phase == 1 &&
                                particles[static_cast<std::size_t>(b.j)].phase == 1
                            ? 1
                            : 0;
  t.skeleton_coordination =
      t.aggregate_particles > 0 ? 2.0 * t.skeleton_bonds / t.aggregate_particles : 0.0;
  return t;
}

DemSystem two_phase_system(const Specimen& two_phase, const SystemOptions& so, double delta,
                           double alpha, const GKModel& mastic, const GKModel& skeleton) {
  BondMaterials bm;
  bm.set(0, 0, BondMaterial{mastic, std::nullopt, delta, alpha});
  bm.set(0, 1, BondMaterial{mastic, std::nullopt, delta, alpha});
  bm.set(1, 1, BondMaterial{skeleton, std::nullopt, delta, alpha});
  return DemSystem(two_phase, bm, so);
}

std::complex<double> quasi_static_modulus(const DemSystem& sys, double f_Hz, int* solves) {
  const FrequencyPoint fp = frequency_point_exact(sys, f_Hz, false);
  ++*solves;
  return complex_modulus(fp);
}

PlateauConstant plateau_constant(const Specimen& two_phase, const SystemOptions& so, double delta,
                                 double alpha, const GKModel& liquid, double G_e_Pa, double lo_Hz,
                                 int* solves) {
  PlateauConstant p;
  double w0 = omega_from_hz(lo_Hz) / 100.0;
  for (int i = 0; i < 60 && std::abs(liquid.modulus(w0)) > 1e-6 * G_e_Pa; ++i) w0 /= 10.0;
  p.f0_Hz = w0 / (2 * kPi);
  const DemSystem sys =
      two_phase_system(two_phase, so, delta, alpha, liquid, with_parallel_spring(liquid, G_e_Pa));
  p.c = quasi_static_modulus(sys, p.f0_Hz, solves).real() / G_e_Pa;
  p.c_check = quasi_static_modulus(sys, p.f0_Hz / 100.0, solves).real() / G_e_Pa;
  p.percolates = std::isfinite(p.c) && p.c > 0.0 && std::abs(p.c_check / p.c - 1.0) <= 1e-3;
  return p;
}

}  // namespace vedem::diagnose::dem
