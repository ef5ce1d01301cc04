// vedem run: the one place that turns integrator options into an IntegratorFactory, the
// function that experiment/plate_tests.hpp calls to make a time integrator for a DemSystem and a
// plate input. Every command (simulate, diagnose --dem, bench, verify) makes its integrators here.
#pragma once

#include "vedem/experiment/plate_tests.hpp"
#include "vedem/integrate/cvode_integrator.hpp"
#include "vedem/integrate/explicit_integrator.hpp"
#include "vedem/integrate/frequency_solver.hpp"
#include "vedem/scenario/scenario.hpp"

namespace vedem {

// CVODE with `options` as given (tolerance scales included).
IntegratorFactory cvode_factory(const CvodeOptions& options);

// CVODE with the tolerance scales of a plate test of strain amplitude `strain` [-] on the system
// each run is given (scales_for_plate_test), the rest of `options` as given.
IntegratorFactory cvode_factory(const CvodeOptions& options, double strain);

// Explicit velocity Verlet with `options`.
IntegratorFactory explicit_factory(const ExplicitOptions& options);

// The scenario's [integrator] table: cvode (rtol, max_order, linear_solver; scales from `strain`,
// the test's strain amplitude, for creep an estimate) or explicit (safety). Options are
// validated here. A frequency-domain spec has no time integrator: vedem::Error.
IntegratorFactory integrator_factory(const IntegratorSpec& spec, double strain);

// The frequency-domain solver's options of a kind = "frequency" spec: linear_solver = "amg" takes
// the multigrid preconditioner, anything else CHOLMOD's factor.
FrequencySolverOptions frequency_options(const IntegratorSpec& spec);

}  // namespace vedem
