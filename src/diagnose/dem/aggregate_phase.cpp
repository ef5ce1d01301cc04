#include "vedem/diagnose/dem/aggregate_phase.hpp"

#include <chrono>
#include <cmath>

#include "vedem/core/format.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/diagnose/dem/frequencies.hpp"
#include "vedem/diagnose/dem/mastic_calibration.hpp"
#include "vedem/diagnose/dem/plateau_split.hpp"
#include "vedem/experiment/delta_calibration.hpp"
#include "vedem/rheology/gk_from_prony.hpp"

namespace vedem::diagnose::dem {

namespace {

// Why a skeleton that does not percolate rigidly is not run.
std::string floppy_reason(const DemAggregateRun& a) {
  return "the aggregate skeleton does not carry a plateau at volume fraction " +
         format_significant(a.volume_fraction_achieved, 3) + " (" + a.fraction_source +
         "): the quasi-static DEM with the skeleton spring E = G_e gives c = " +
         format_significant(a.c, 3) + " at " + format_significant(a.calibration_freq_Hz, 3) +
         " Hz and " + format_significant(a.c_check, 3) +
         " a hundred times lower (a rigid skeleton gives the same c at both); the skeleton "
         "has " +
         std::to_string(a.skeleton_bonds) + " bonds among " +
         std::to_string(a.aggregate_particles) + " aggregate particles (coordination " +
         format_significant(a.skeleton_coordination, 3) +
         "; bonded spheres without rolling resistance need about 4 to be rigid); a larger "
         "aggregate fraction (--dem-aggregate-fraction) may percolate";
}

}  // namespace

DemAggregateRun dem_aggregate_run(const Specimen& specimen, const SystemOptions& so, double alpha,
                                  bool inertia, const ExtendedModel& m,
                                  const std::vector<DataPoint>& shear, int per_T,
                                  const AggregateChoice& choice) {
  const auto t0 = std::chrono::steady_clock::now();
  DemAggregateRun a;
  a.volume_fraction = choice.fraction;
  a.fraction_source = choice.source;
  a.seed = choice.seed;
  a.run.law = "liquid mastic law in every bond + an elastic aggregate skeleton (" + m.describe() +
              " at the macro level)";
  // 1. The split, on the calibration grid.
  const auto [lo, hi] = reduced_range(m, shear);
  const std::vector<double> grid = calibration_grid(lo, hi);
  const PlateauSplit split = split_plateau(m.shear_law_at(m.ref_group), grid);
  a.G_e_Pa = split.G_e_Pa;
  const GKModel& L0 = split.liquid;
  a.mastic_law = L0;
  a.decomposition = split.error;
  // 2. The two-phase specimen; delta of the mastic law with one law in every bond.
  const TwoPhaseSpecimen two = two_phase_specimen(specimen, choice);
  a.volume_fraction_achieved = two.fraction_achieved;
  a.aggregate_particles = two.aggregate_particles;
  a.skeleton_bonds = two.skeleton_bonds;
  a.skeleton_coordination = two.skeleton_coordination;
  const DeltaCalibration dc = calibrate_delta(specimen, L0, alpha, so, {std::sqrt(lo * hi)});
  a.run.delta = dc.delta;
  a.run.delta_spread = dc.spread;
  a.run.solves = 1;
  // 3. The plateau constant c.
  const PlateauConstant pc =
      plateau_constant(two.specimen, so, dc.delta, alpha, L0, a.G_e_Pa, lo, &a.run.solves);
  a.calibration_freq_Hz = pc.f0_Hz;
  a.c = pc.c;
  a.c_check = pc.c_check;
  a.percolates = pc.percolates;
  if (!a.percolates) {
    a.reason = floppy_reason(a);
    a.run.wall_s = seconds_since(t0);
    return a;
  }
  a.E_a_Pa = a.G_e_Pa / a.c;
  // 4. The mastic law in the composite.
  const TwoPhaseBonds bonds{&two.specimen, so, dc.delta, alpha, a.E_a_Pa};
  const MasticCalibration mc =
      calibrate_mastic(bonds, L0, m.shear_law_at(m.ref_group), grid, &a.run.solves);
  a.interaction = mc.interaction;
  a.mastic_calibration = mc.calibrated;
  a.mastic_iterations = mc.iterations;
  a.mastic_note = mc.note;
  const GKModel& L = mc.law;
  a.mastic_law = L;
  const GKModel skeleton = with_parallel_spring(L, a.E_a_Pa);
  a.skeleton_law = skeleton;
  // 5. The two-phase DEM at every isotherm.
  dem_points(
      m, shear, calibrate::ModulusKind::shear, per_T, inertia,
      [&](std::size_t g) {
        const double bT = m.vertical ? std::pow(10.0, m.log10_bT[g]) : 1.0;
        const double aT = std::pow(10.0, m.log10_aT[g]);
        return two_phase_system(two.specimen, so, dc.delta, alpha, L.scaled(bT).time_scaled(aT),
                                skeleton.scaled(bT).time_scaled(aT));
      },
      a.run);
  a.done = true;
  a.run.wall_s = seconds_since(t0);
  return a;
}

}  // namespace vedem::diagnose::dem
