// vedem::diagnose::dem aggregate phase: the DEM of a solid extended law (no_terminal_flow: no free
// dashpot, equilibrium modulus G_e) with its plateau carried by an elastic aggregate skeleton
// instead of by every bond's law.
//   1. split     G*_ext(w) = G_e + G*_L0(w) exactly (plateau_split.hpp), checked on the grid of 4
//                reduced frequencies per decade over the data's range (frequencies.hpp)
//   2. specimen  the two-phase specimen at the chosen aggregate fraction (aggregate_skeleton.hpp);
//                delta = calibrate_delta of L0 on the one-phase specimen (one law in every bond:
//                the identity makes it law independent), at bT = 1 and reduced frequency
//   3. skeleton  the plateau constant c (aggregate_skeleton.hpp); E_a = G_e / c. A skeleton that
//                does not percolate rigidly is reported (done = false, with the reason) and not run
//   4. mastic    L calibrated in the composite against the extended law (mastic_calibration.hpp)
//   5. DEM       the two-phase DEM at every isotherm (law_run.hpp dem_points), both laws shifted by
//                the extended law's aT and bT (its plateau is bT G_e), read against the extended
//                law
// With E_a -> 0 this is the one-law DEM of L, so the skeleton is the only change.
// Units: Pa, Hz, deg, s.
#pragma once

#include <string>
#include <vector>

#include "vedem/calibrate/fit_errors.hpp"
#include "vedem/diagnose/dem/aggregate_skeleton.hpp"
#include "vedem/diagnose/dem/law_run.hpp"
#include "vedem/diagnose/extended_model.hpp"
#include "vedem/rheology/gk_model.hpp"

namespace vedem::diagnose::dem {

struct DemAggregateRun {
  bool done = false;        // the skeleton percolated and the DEM was run
  bool percolates = false;  // c > 0 and the same at f_0 and f_0 / 100
  std::string reason;       // why not, when !done
  double volume_fraction = 0.0, volume_fraction_achieved = 0.0;
  std::string fraction_source;  // "--dem-aggregate-fraction" | "scenario ..." | "default"
  unsigned seed = 1;
  int aggregate_particles = 0, skeleton_bonds = 0;
  double skeleton_coordination = 0.0;  // 2 x skeleton bonds / aggregate particles
  double G_e_Pa = 0.0;                 // the extended law's equilibrium modulus (at bT = 1)
  GKModel mastic_law = GKModel::maxwell(1.0, 1.0);    // L (calibrated in the composite when done)
  GKModel skeleton_law = GKModel::maxwell(1.0, 1.0);  // L in parallel with E_a (when done)
  calibrate::ErrorSummary decomposition;              // G_e + L0 vs the extended law
  // Quasi-static two-phase DEM vs the extended law on the calibration grid: with L0 (the
  // skeleton-mastic interaction) and with the calibrated mastic law.
  calibrate::ErrorSummary interaction, mastic_calibration;
  int mastic_iterations = 0;
  std::string mastic_note;
  double calibration_freq_Hz = 0.0;  // f_0 (reduced)
  double c = 0.0, c_check = 0.0;     // at f_0 and f_0 / 100
  double E_a_Pa = 0.0;               // G_e / c
  DemLawRun run;                     // errors against the data and the extended law; delta of L
};

// m: the solid extended law; shear: the data's shear rows.
DemAggregateRun dem_aggregate_run(const Specimen& specimen, const SystemOptions& so, double alpha,
                                  bool inertia, const ExtendedModel& m,
                                  const std::vector<DataPoint>& shear, int per_T,
                                  const AggregateChoice& choice);

}  // namespace vedem::diagnose::dem
