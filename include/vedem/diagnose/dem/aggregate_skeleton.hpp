// vedem::diagnose::dem aggregate skeleton: the two-phase specimen of the aggregate-phase DEM and
// the stiffness its elastic skeleton gives.
//   fraction      the aggregate volume fraction: the option, else the scenario's
//                 [[specimen.phases]] "aggregate" (fraction and seed), else 0.85, a dense-graded
//                 asphalt mixture's aggregate share (voids in the mineral aggregate, binder and
//                 air, are 13-16 % of its volume). It lies far above the site-percolation threshold
//                 of both packings vedem builds (simple cubic 0.31, random sphere packings
//                 0.2-0.3), and it matters beyond connectivity: bonded spheres without rolling
//                 resistance need a skeleton coordination of about 4 to be rigid, and near that
//                 the skeleton deforms far from affinely, so the mastic, where it is stiff,
//                 stiffens it (measured: on a 300-particle random packing the quasi-static
//                 two-phase DEM departs from G_e + G*_L by up to 28 % at 0.5, 15 % at 0.7 and 6 %
//                 at 0.85, where the mastic calibration takes it to 0.5 %)
//   specimen      the scenario's, its particles re-drawn into "mastic" (phase 0) and "aggregate"
//                 (phase 1) by assign_phases_random; skeleton bonds join two aggregate particles,
//                 coordination = 2 x skeleton bonds / aggregate particles
//   bonds         mastic-mastic and mastic-aggregate: the mastic law L; aggregate-aggregate: the
//                 skeleton law (L in parallel with a spring E_a: the mastic film between two stones
//                 and their elastic contact), all with one delta and alpha
//   plateau c     by linearity the quasi-static DEM with the skeleton law L || E = G_e, at a
//                 frequency f_0 so low that |G*_L| <= 1e-6 G_e (at most 60 decades below the
//                 data's lowest reduced frequency / 100), is c G_e [-]. A rigid skeleton gives the
//                 same c at f_0 / 100; a floppy one is held only by the mastic, whose stiffness
//                 falls with w, so c falls with it. percolates: c finite, positive and
//                 |c(f_0 / 100) / c(f_0) - 1| <= 1e-3.
// Units: Pa, Hz.
#pragma once

#include <complex>
#include <optional>
#include <string>

#include "vedem/rheology/gk_model.hpp"
#include "vedem/scenario/scenario.hpp"
#include "vedem/specimen/specimen.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem::diagnose::dem {

// Where the aggregate volume fraction comes from.
struct AggregateChoice {
  double fraction = 0.85;
  unsigned seed = 1;
  std::string source = "default";  // "--dem-aggregate-fraction" | "scenario ..." | "default"
};

AggregateChoice aggregate_choice(const Scenario& sc, const std::optional<double>& option);

struct TwoPhaseSpecimen {
  Specimen specimen;
  double fraction_achieved = 0.0;  // aggregate volume / particle volume
  int aggregate_particles = 0, skeleton_bonds = 0;
  double skeleton_coordination = 0.0;  // 0 without aggregate particles
};

TwoPhaseSpecimen two_phase_specimen(const Specimen& specimen, const AggregateChoice& choice);

// The DEM of the two-phase specimen with the given mastic and skeleton laws.
DemSystem two_phase_system(const Specimen& two_phase, const SystemOptions& so, double delta,
                           double alpha, const GKModel& mastic, const GKModel& skeleton);

// The quasi-static (inertia off) frequency-domain modulus of sys at f_Hz; adds one to *solves.
std::complex<double> quasi_static_modulus(const DemSystem& sys, double f_Hz, int* solves);

struct PlateauConstant {
  double f0_Hz = 0.0;             // the calibration frequency (reduced)
  double c = 0.0, c_check = 0.0;  // at f_0 and f_0 / 100
  bool percolates = false;
};

// c of the two-phase specimen whose mastic law is `liquid` (L0 of plateau_split.hpp), the
// skeleton spring E = G_e; lo_Hz: the data's lowest reduced frequency.
PlateauConstant plateau_constant(const Specimen& two_phase, const SystemOptions& so, double delta,
                                 double alpha, const GKModel& liquid, double G_e_Pa, double lo_Hz,
                                 int* solves);

}  // namespace vedem::diagnose::dem
