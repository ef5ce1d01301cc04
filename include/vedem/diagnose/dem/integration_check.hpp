// vedem::diagnose::dem integration check: how far the scenario's time-domain integrator (cvode or
// explicit) is from the exact frequency-domain steady state, and how well its signal is read, on
// the baseline's bonds at the Tref isotherm.
//   frequencies      the lowest and highest physical frequency of the Tref isotherm's points
//   error            seed 002 errors of frequency_point_time against frequency_point_exact (with
//                    the scenario's inertia) at those frequencies [%, deg]
//   signal reading   the largest change between the last two single cycles of those runs: relative
//                    amplitude [-] and phase [deg] (the harmonic fit's floor)
// With kind = "frequency" nothing is measured: the steady state is solved for (no time stepping,
// no signal), so the integration term is 0 and the signal reading does not apply (reason says so).
// Units: Hz, %, deg, s.
#pragma once

#include <string>
#include <vector>

#include "vedem/calibrate/dataset.hpp"
#include "vedem/calibrate/fit_errors.hpp"
#include "vedem/diagnose/extended_model.hpp"
#include "vedem/scenario/scenario.hpp"
#include "vedem/specimen/specimen.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem::diagnose::dem {

struct DemIntegrationCheck {
  bool measured = false;
  std::string integrator, reason;
  std::vector<double> freq_Hz;
  calibrate::ErrorSummary error;            // time domain vs frequency-domain exact
  double max_cycle_amplitude_change = 0.0;  // relative, last two single cycles
  double max_cycle_phase_change_deg = 0.0;
  double wall_s = 0.0;
};

// sc: the scenario's [test] (strain, cycles, samples) and [integrator]; m and delta: the law and
// its bonds' delta (bonds.hpp); points: the rows of `kind`.
DemIntegrationCheck integration_check(const Scenario& sc, const Specimen& specimen,
                                      const SystemOptions& so, double alpha, const ExtendedModel& m,
                                      double delta, const std::vector<DataPoint>& points,
                                      calibrate::ModulusKind kind);

}  // namespace vedem::diagnose::dem
