// Phase assignment: which material each particle is made of (Particle::phase indexes
// Specimen::phase_names; phase 0 is the matrix, e.g. the mastic).
//   random:     particles are drawn without replacement in a random order and given phase p until
//               the phase's volume reaches f_p V_total, V_total = sum of all particle volumes;
//   inclusions: particles whose reference point x satisfies |x - c| <= rho for any given sphere
//               (c, rho) get the named phase, so an aggregate is a cluster of bonded particles.
// Particle volumes are taken as mass_kg: every generator in this module uses one density, so mass
// fractions equal volume fractions. Units SI (m).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "vedem/specimen/specimen.hpp"

namespace vedem {

// Replaces spec.phase_names by `names` (names[0] is the matrix) and assigns phases at random.
// volume_fractions has one entry per name, each in [0, 1], summing to 1 within 1e-9; the matrix
// takes whatever the other phases leave. Phases 1, 2, ... are filled in order from one shuffled
// particle list (std::mt19937_64 seeded with `seed`, our own index mapping): a particle is added
// while doing so brings the phase's volume closer to its target, so each phase lands within half
// a particle volume of f_p V_total unless the particles run out. Throws vedem::Error on size
// mismatch, empty or duplicate names, or fractions out of range.
void assign_phases_random(Specimen& spec, const std::vector<std::string>& names,
                          const std::vector<double>& volume_fractions, unsigned seed);

// Gives phase `name` (appended to spec.phase_names unless present) to every particle whose
// reference point lies inside (or on) at least one of the spheres {centre_m, radius_m}. Other
// particles keep their phase. Throws vedem::Error for an empty name or a non-finite centre or a
// negative or non-finite radius.
void assign_phase_inclusions(Specimen& spec, const std::string& name,
                             const std::vector<std::pair<Vec3, double>>& spheres);

}  // namespace vedem
