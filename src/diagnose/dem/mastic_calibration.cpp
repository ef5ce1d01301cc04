#include "vedem/diagnose/dem/mastic_calibration.hpp"

#include <algorithm>
#include <complex>

#include "vedem/calibrate/fit_model.hpp"
#include "vedem/core/format.hpp"
#include "vedem/diagnose/dem/aggregate_skeleton.hpp"
#include "vedem/diagnose/dem/moduli.hpp"
#include "vedem/rheology/gk_from_prony.hpp"

namespace vedem::diagnose::dem {

namespace {

using Complex = std::complex<double>;

// The quasi-static two-phase DEM with mastic law L on the grid (*dem), its errors against the
// target (*e) and the largest |G*_DEM / G*_target - 1| (returned).
double mismatch(const TwoPhaseBonds& b, const GKModel& L, const GKModel& target,
                const std::vector<double>& grid, std::vector<Complex>* dem,
                calibrate::ErrorSummary* e, int* solves) {
  const DemSystem sys =
      two_phase_system(*b.specimen, b.so, b.delta, b.alpha, L, with_parallel_spring(L, b.E_a_Pa));
  calibrate::ErrorAccumulator acc;
  double worst = 0.0;
  dem->clear();
  for (double f : grid) {
    const Complex x = target.modulus(omega_from_hz(f)), y = quasi_static_modulus(sys, f, solves);
    dem->push_back(y);
    acc.add(std::abs(x), std::abs(y), arg_deg(x), arg_deg(y));
    worst = std::max(worst, std::abs(y / x - 1.0));
  }
  *e = acc.summary();
  return worst;
}

}  // namespace

MasticCalibration calibrate_mastic(const TwoPhaseBonds& bonds, const GKModel& L0,
                                   const GKModel& target, const std::vector<double>& grid,
                                   int* solves) {
  constexpr int kMaxIterations = 6;
  MasticCalibration out;
  GKModel L = L0;
  std::vector<Complex> dem;
  double worst = mismatch(bonds, L, target, grid, &dem, &out.interaction, solves);
  out.calibrated = out.interaction;
  out.iterations = 0;
  for (int it = 0; it < kMaxIterations; ++it) {
    std::vector<calibrate::MasterPoint> corrected;
    bool valid = true;
    for (std::size_t i = 0; i < grid.size() && valid; ++i) {
      const double w = omega_from_hz(grid[i]);
      const Complex t = L.modulus(w) + target.modulus(w) - dem[i];
      const double ph = arg_deg(t);
      valid = std::abs(t) > 0.0 && ph > 0.0 && ph <= 90.0;
      corrected.push_back({w, std::abs(t), ph});
    }
    if (!valid) {
      out.note =
          "stopped: the corrected mastic modulus left the passive range (phase "
          "outside (0, 90] deg) at iteration " +
          std::to_string(it + 1);
      break;
    }
    const calibrate::ModelFit fit =
        calibrate::fit_gk(corrected, calibrate::selection_grid_limit(corrected, 0));
    std::vector<Complex> dem_next;
    calibrate::ErrorSummary e_next;
    const double worst_next = mismatch(bonds, fit.model, target, grid, &dem_next, &e_next, solves);
    if (!(worst_next < worst)) {
      out.note = "stopped at iteration " + std::to_string(it + 1) +
                 ": the largest mismatch would not fall (" + format_significant(worst, 3) + " -> " +
                 format_significant(worst_next, 3) + ")";
      break;
    }
    L = fit.model;
    dem = std::move(dem_next);
    worst = worst_next;
    out.calibrated = e_next;
    out.iterations = it + 1;
  }
  if (out.note.empty())
    out.note = std::to_string(out.iterations) + " iterations (the most allowed)";
  out.law = L;
  return out;
}

}  // namespace vedem::diagnose::dem
