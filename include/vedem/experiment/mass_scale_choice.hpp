// vedem::choose_mass_scale: the density (mass) scaling explicit DEM users apply, chosen by
// measurement instead of by hand.
//
// Explicit velocity Verlet is stable for dt < 2 / w_max, and w_max ~ 1 / sqrt(mass): multiplying
// every mass and inertia by s (SystemOptions::mass_scale) lengthens the stable step, and so cuts
// the steps of a run, by sqrt(s). The price is inertia: the plate reaction at drive frequency w
// departs from the physical-mass one by about s (w / w_in)^2 (relative; w_in the assembly's lowest
// inertial mode). That departure is measured here on the specimen itself by the frequency-domain
// solver (frequency_solver.hpp, with inertia, M times s), with the physical-mass answer (s = 1) as
// the reference:
//   d_phase(s) = |phase(s) - phase(1)| [deg],  d_rel(s) = | |G*(s)| / |G*(1)| - 1 | [-]
// and the largest s is returned for which
//   d_phase <= budget_fraction * target.phase_deg and d_rel <= budget_fraction * target.rel
// (each where set).
// Search: s = 1, 10, 100, ... until one fails (or max_scale is reached), then bisection in log s
// between the last that passed and the first that failed until they are within `resolution` of
// each other; the one that passed is returned, so the choice meets the budget and lies within
// `resolution` below the largest scale that meets it (on a departure that grows with s, as it does
// below the first inertial resonance).
//
// budget_fraction (default 1/2): the rest of the accuracy target is left to the time-domain run's
// own errors (the start-up transient left in the cycles read, the step's truncation error).
//
// Dynamic tests (DSR, uniaxial) are measured at their drive frequency, with budget_fraction 1/2.
// Creep and relaxation are histories read from their first output time t1 on: they are measured
// at the equivalent frequency f = 1 / (2 pi t1) (angular frequency 1 / t1;
// history_equivalent_frequency_Hz), creep's loaded plate included through loaded_plate_inertia,
// with the whole target as budget (kHistoryInertiaBudget = 1: a history is read point by point, no
// start-up transient is fitted away, and the explicit step error is orders below the inertia's).
// The rule was calibrated on explicit creep runs (1 kPa, ramp 1e-3 s, read from t1 = 1e-3 s, target
// 1e-3) on two small specimens: the largest scale meeting the target was about 3 times the chosen
// one on both (cubic array: chosen 178, largest 500-800; jittered two-phase lattice: 750 against
// 1600-4000), where f = 1 / t1 chose 20-50 times too low a scale (the inertial lag of a smooth
// ramp vanishes at its end, the largest error comes from its 4th derivative and the ringing).
// tests/experiment/test_mass_scale_choice.cpp checks it (the choice meets the target, 4x fails).
#pragma once

#include <optional>

#include "vedem/experiment/accuracy_target.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem {

struct MassScaleOptions {
  // Phase [deg] and relative |G*| (compliance, modulus) targets; at least one.
  AccuracyTarget target{0.05, std::nullopt};
  double budget_fraction = 0.5;  // share of the targets inertia may take, in (0, 1]
  // > 0: the test drives a loaded plate of this inertia [kg m^2 torsion, kg axial] (creep): the
  // departure is then that of the plate's compliance 1 / (R*(w, s) - w^2 s I), with R* the
  // prescribed-plate stiffness `system` gives; it includes the plate riding on the specimen.
  double loaded_plate_inertia = 0.0;
  double resolution = 1.25;  // bisection stops when hi / lo <= this (> 1)
  double max_scale = 1e12;   // the search stops here (returned if it still passes)
  void validate() const;     // names the field, its value and the rule
};

struct MassScaleChoice {
  double mass_scale = 1.0;
  double freq_Hz = 0.0;  // where the departure was measured
  // Departure at the chosen scale (the predicted inertia error of a run at that scale).
  double phase_error_deg = 0.0, modulus_error_rel = 0.0;
  // The smallest scale tried that failed (0 when the search ended at max_scale) and its departure.
  double failed_scale = 0.0, failed_phase_error_deg = 0.0, failed_modulus_error_rel = 0.0;
  bool capped = false;  // max_scale still met the budget
  int solves = 0;       // frequency-domain solves
  double wall_s = 0.0;
};

// `system`: the assembly at its physical masses (mass_scale 1), with a prescribed plate; a linear
// law (the frequency-domain solver's rule). Throws vedem::Error for invalid options.
MassScaleChoice choose_mass_scale(const DemSystem& system, double freq_Hz,
                                  const MassScaleOptions& options);

// The frequency a creep or relaxation history read from t1 [s] on is measured at: 1 / (2 pi t1)
// [Hz]; and the share of its target inertia may take.
double history_equivalent_frequency_Hz(double first_output_time_s);
inline constexpr double kHistoryInertiaBudget = 1.0;

}  // namespace vedem
