#include "vedem/diagnose/dem/integration_check.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/diagnose/dem/bonds.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/run/integrator_factory.hpp"

namespace vedem::diagnose::dem {

DemIntegrationCheck integration_check(const Scenario& sc, const Specimen& specimen,
                                      const SystemOptions& so, double alpha, const ExtendedModel& m,
                                      double delta, const std::vector<DataPoint>& points,
                                      calibrate::ModulusKind kind) {
  DemIntegrationCheck c;
  if (sc.integrator.kind == IntegratorKind::frequency) {
    c.integrator = "frequency";
    c.reason =
        "frequency-domain integrator: exact (the steady state is solved for, no time stepping, no "
        "signal "
        "to read)";
    return c;
  }
  const auto t0 = std::chrono::steady_clock::now();
  c.integrator = sc.integrator.kind == IntegratorKind::cvode ? "cvode" : "explicit";
  const std::size_t ref = static_cast<std::size_t>(m.ref_group);
  std::vector<double> fs;
  for (const auto& p : points)
    if (static_cast<std::size_t>(p.group) == ref) fs.push_back(p.omega_rad_s / (2 * kPi));
  if (fs.empty()) {
    c.reason = std::string("no ") + calibrate::modulus_kind_name(kind) +
               " points on the reference isotherm";
    return c;
  }
  std::sort(fs.begin(), fs.end());
  c.freq_Hz = {fs.front()};
  if (fs.back() > fs.front() * (1 + 1e-9)) c.freq_Hz.push_back(fs.back());
  const DemSystem sys(specimen, BondMaterials(bond_at(m, ref, kind, delta, alpha)), so);
  DynamicTestOptions dyn;
  dyn.strain = sc.test.strain;
  dyn.ramp_cycles = sc.test.ramp_cycles;
  dyn.steady_cycles = sc.test.cycles;
  dyn.fit_cycles = std::max(1, std::min(2, sc.test.cycles - 1));
  dyn.samples_per_cycle = sc.test.samples_per_cycle;
  dyn.validate();
  const IntegratorFactory make = integrator_factory(sc.integrator, sc.test.strain);
  calibrate::ErrorAccumulator acc;
  for (double f : c.freq_Hz) {
    const FrequencyPoint exact = frequency_point_exact(sys, f, sc.integrator.inertia);
    const FrequencyPoint td = frequency_point_time(sys, f, dyn, make);
    acc.add(exact.modulus_Pa, td.modulus_Pa, exact.phase_deg, td.phase_deg);
    c.max_cycle_amplitude_change =
        std::max(c.max_cycle_amplitude_change, std::abs(td.cycle_amplitude_change));
    c.max_cycle_phase_change_deg =
        std::max(c.max_cycle_phase_change_deg, std::abs(td.cycle_phase_change_deg));
  }
  c.error = acc.summary();
  c.measured = true;
  c.reason = c.integrator +
             " vs the frequency-domain answer at the lowest and highest frequency of the " +
             format_value(m.T_C[ref]) + " C isotherm (baseline law)";
  c.wall_s = seconds_since(t0);
  return c;
}

}  // namespace vedem::diagnose::dem
