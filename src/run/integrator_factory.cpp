#include "vedem/run/integrator_factory.hpp"

#include <memory>
#include <utility>

#include "vedem/core/error.hpp"

namespace vedem {

IntegratorFactory cvode_factory(const CvodeOptions& options) {
  return [options](const DemSystem& s, PlateInput in) {
    return std::make_unique<CvodeIntegrator>(s, std::move(in), options);
  };
}

IntegratorFactory cvode_factory(const CvodeOptions& options, double strain) {
  return [options, strain](const DemSystem& s, PlateInput in) {
    return std::make_unique<CvodeIntegrator>(s, std::move(in),
                                             scales_for_plate_test(s, strain, options));
  };
}

IntegratorFactory explicit_factory(const ExplicitOptions& options) {
  return [options](const DemSystem& s, PlateInput in) {
    return std::make_unique<ExplicitIntegrator>(s, std::move(in), options);
  };
}

FrequencySolverOptions frequency_options(const IntegratorSpec& spec) {
  FrequencySolverOptions o;
  if (spec.linear_solver == LinearSolverKind::amg) o.preconditioner = FrequencyPreconditioner::amg;
  o.validate();
  return o;
}

IntegratorFactory integrator_factory(const IntegratorSpec& spec, double strain) {
  switch (spec.kind) {
    case IntegratorKind::cvode: {
      CvodeOptions o;
      o.rtol = spec.rtol;
      o.max_order = spec.max_order;
      o.linear_solver =
          spec.linear_solver == LinearSolverKind::klu ? LinearSolver::klu : LinearSolver::condensed;
      if (spec.linear_solver == LinearSolverKind::amg)
        o.condensed.particle_solver = ParticleSolver::amg;
      o.validate();
      return cvode_factory(o, strain);
    }
    case IntegratorKind::explicit_verlet: {
      ExplicitOptions o;
      o.safety = spec.safety;
      o.validate();
      return explicit_factory(o);
    }
    case IntegratorKind::frequency:
      break;
  }
  throw Error(
      "integrator_factory: [integrator] kind = \"frequency\" has no time integrator (the steady "
      "state is "
      "solved for); use kind = \"cvode\" or \"explicit\" for a time-domain run");
}

}  // namespace vedem
