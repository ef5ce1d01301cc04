#include "vedem/experiment/delta_calibration.hpp"

#include <chrono>
#include <cmath>

#include "vedem/core/error.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/experiment/plate_tests.hpp"

namespace vedem {

DeltaCalibration calibrate_delta(const Specimen& specimen, const GKModel& law, double alpha,
                                 const SystemOptions& options, const std::vector<double>& freq_Hz) {
  const auto t0 = std::chrono::steady_clock::now();
  require_positive_finite("alpha", alpha);
  if (freq_Hz.empty())
    throw Error("delta calibration: freq_Hz is empty; give at least one frequency");
  for (double f : freq_Hz) require_positive_finite("freq_Hz", f);
  if (options.drive != PlateDrive::prescribed)
    throw Error("delta calibration needs a prescribed plate (SystemOptions::drive = prescribed)");
  const DemSystem sys(specimen, BondMaterials(BondMaterial{law, std::nullopt, 1.0, alpha}),
                      options);
  DeltaCalibration r;
  r.alpha = alpha;
  for (double f : freq_Hz) {
    const FrequencyPoint p = frequency_point_exact(sys, f, /*inertia=*/false);
    const double w = omega_from_hz(f);
    r.freq_Hz.push_back(f);
    r.delta_at.push_back(law.modulus_abs_Pa(w) / p.modulus_Pa);
    r.max_phase_difference_deg =
        std::max(r.max_phase_difference_deg, std::abs(p.phase_deg - law.phase_deg(w)));
  }
  r.delta = r.delta_at.front();
  for (double d : r.delta_at) r.spread = std::max(r.spread, std::abs(d / r.delta - 1.0));
  r.wall_s = seconds_since(t0);
  return r;
}

}  // namespace vedem
