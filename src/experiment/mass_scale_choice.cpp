#include "vedem/experiment/mass_scale_choice.hpp"

#include <chrono>
#include <cmath>
#include <complex>

#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/integrate/frequency_solver.hpp"
#include "vedem/rheology/gk_model.hpp"

namespace vedem {

void MassScaleOptions::validate() const {
  target.validate();
  if (!(budget_fraction > 0.0 && budget_fraction <= 1.0))
    throw Error("MassScaleOptions::budget_fraction = " + format_value(budget_fraction) +
                " must be in (0, 1]");
  if (!(resolution > 1.0) || !std::isfinite(resolution))
    throw Error("MassScaleOptions::resolution = " + format_value(resolution) +
                " must be a finite ratio above 1");
  if (!(max_scale >= 1.0) || !std::isfinite(max_scale))
    throw Error("MassScaleOptions::max_scale = " + format_value(max_scale) +
                " must be finite and at least 1");
  if (!(loaded_plate_inertia >= 0.0) || !std::isfinite(loaded_plate_inertia))
    throw Error("MassScaleOptions::loaded_plate_inertia = " + format_value(loaded_plate_inertia) +
                " must be 0 (a prescribed plate) or a positive, finite inertia");
}

double history_equivalent_frequency_Hz(double first_output_time_s) {
  require_positive_finite("first output time [s]", first_output_time_s);
  return 1.0 / (2.0 * kPi * first_output_time_s);
}

MassScaleChoice choose_mass_scale(const DemSystem& system, double freq_Hz,
                                  const MassScaleOptions& o) {
  o.validate();
  require_positive_finite("freq_Hz", freq_Hz);
  if (system.options().mass_scale != 1.0)
    throw Error("choose_mass_scale needs the system at its physical masses (mass_scale 1), not " +
                format_value(system.options().mass_scale));
  const auto t0 = std::chrono::steady_clock::now();
  const double omega = omega_from_hz(freq_Hz);
  FrequencySolver solver(system, true);
  MassScaleChoice c;
  c.freq_Hz = freq_Hz;
  // The quantity the test reads, at mass scale s: the plate stiffness, or with a loaded plate the
  // stiffness the load sees, R* - w^2 s I (its inverse is the compliance; same phase error and
  // relative error in magnitude).
  auto response = [&](double s) {
    return solver.solve(omega).plate_stiffness - omega * omega * s * o.loaded_plate_inertia;
  };
  const std::complex<double> ref = response(1.0);
  c.solves = 1;
  struct Departure {
    double phase_deg, rel;
  };
  auto departure = [&](double s) {
    solver.set_inertia_scale(s);
    const std::complex<double> r = response(s);
    ++c.solves;
    return Departure{std::abs(std::arg(r / ref)) * kDegPerRad,
                     std::abs(std::abs(r) / std::abs(ref) - 1.0)};
  };
  auto meets = [&](const Departure& d) {
    if (o.target.phase_deg && !(d.phase_deg <= o.budget_fraction * *o.target.phase_deg))
      return false;
    return !o.target.rel || d.rel <= o.budget_fraction * *o.target.rel;
  };
  double lo = 1.0, hi = 0.0;
  Departure dlo{0.0, 0.0}, dhi{0.0, 0.0};
  while (lo < o.max_scale) {
    const double s = std::min(10.0 * lo, o.max_scale);
    const Departure d = departure(s);
    if (!meets(d)) {
      hi = s;
      dhi = d;
      break;
    }
    lo = s;
    dlo = d;
  }
  if (hi > 0.0) {
    while (hi / lo > o.resolution) {
      const double mid = std::sqrt(lo * hi);
      const Departure d = departure(mid);
      if (meets(d)) {
        lo = mid;
        dlo = d;
      } else {
        hi = mid;
        dhi = d;
      }
    }
  }
  c.mass_scale = lo;
  c.phase_error_deg = dlo.phase_deg;
  c.modulus_error_rel = dlo.rel;
  c.capped = hi == 0.0;
  if (!c.capped) {
    c.failed_scale = hi;
    c.failed_phase_error_deg = dhi.phase_deg;
    c.failed_modulus_error_rel = dhi.rel;
  }
  c.wall_s = seconds_since(t0);
  return c;
}

}  // namespace vedem
