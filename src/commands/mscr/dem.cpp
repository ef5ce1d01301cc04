// run_mscr_dem (dem.hpp).
#include "commands/mscr/dem.hpp"

#include <chrono>

#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/experiment/delta_calibration.hpp"
#include "vedem/run/integrator_factory.hpp"
#include "vedem/scenario/build.hpp"
#include "vedem/scenario/scenario.hpp"

namespace vedem::mscr_command {

MscrDemRun run_mscr_dem(const std::string& path, const calibrate::MscrPrediction& p,
                        const MscrProtocol& protocol,
                        const std::function<void(const std::string&)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  ScenarioReadOptions ro;
  ro.load_materials = false;  // the bonds carry the fitted law, not the scenario's [material]
  Scenario s = read_scenario(path, ro);
  if (s.test.kind != TestKind::mscr)
    throw Error(path +
                ": --dem needs a scenario with [test] kind = \"mscr\" (its specimen, "
                "plates, ramp and integrator are used), not \"" +
                std::string(test_kind_name(s.test.kind)) + "\"");
  if (s.integrator.kind == IntegratorKind::frequency)
    throw Error(path +
                ": --dem needs a time integrator ([integrator] kind = \"cvode\" or "
                "\"explicit\")");
  MscrDemRun out;
  out.scenario = path;
  out.alpha = s.material.law.alpha_source == "scenario" ? s.material.law.alpha : 1.0;
  if (progress) progress("vedem mscr: building the specimen of " + path + " ...");
  const BuiltSpecimen built = build_specimen(s);
  out.particles = built.specimen.particles.size();
  const SystemOptions so = make_system_options(s);  // a loaded plate (mscr)
  SystemOptions prescribed = so;
  prescribed.drive = PlateDrive::prescribed;
  const GKModel& law = p.fit.model;
  // delta at the ends of the protocol's band (0.01 and 1 Hz ~ 0.06..6 rad/s).
  const DeltaCalibration dc =
      calibrate_delta(built.specimen, law, out.alpha, prescribed, {0.01, 1.0});
  out.delta = dc.delta;
  out.delta_spread = dc.spread;
  out.build_s = seconds_since(t0);

  MscrTestOptions opt;
  opt.protocol = protocol;
  opt.ramp_s = s.test.ramp_s;
  opt.samples_per_phase = s.test.samples_per_phase;
  opt.validate();
  const double strain_scale = protocol.stresses_Pa.front() * law.creep_compliance(protocol.creep_s);
  out.rtol = s.integrator.rtol;
  const auto run_law = [&](bool extended) {
    MscrDemLawRun r;
    r.law = extended ? "extended" : "linear";
    BondMaterial b(law, std::nullopt, dc.delta, out.alpha);
    if (extended) b.memory_strain = p.extended.memory_strain;
    const DemSystem sys(built.specimen, BondMaterials(b), so);
    out.contacts = sys.contacts().size();
    IntegratorSpec spec = s.integrator;
    // Flow-memory bonds are nonlinear: CVODE solves them with KLU at the state.
    if (extended && spec.kind == IntegratorKind::cvode) spec.linear_solver = LinearSolverKind::klu;
    out.integrator = std::string(spec.kind == IntegratorKind::cvode ? "cvode" : "explicit");
    if (progress)
      progress("vedem mscr: DEM, " + r.law + " bonds, " + std::to_string(out.particles) +
               " particles, " + std::to_string(protocol.total_cycles()) + " cycles ...");
    CheckpointPolicy pol;
    if (progress) {
      pol.progress_every_s = 10.0;
      pol.progress = [&](const TestProgress& tp) {
        progress("vedem mscr: DEM " + r.law + ": simulated " + format_significant(tp.t_s, 3) +
                 " of " + format_significant(tp.end_s, 3) + " s, " + std::to_string(tp.steps) +
                 " steps, " + format_significant(tp.wall_s, 3) + " s");
      };
    }
    r.dem = mscr_test(sys, opt, integrator_factory(spec, strain_scale), pol);
    r.macro_ramped = mscr_ramped_prediction(extended ? p.extended : p.linear, opt).mscr;
    return r;
  };
  out.linear = run_law(false);
  out.extended = run_law(true);
  return out;
}

}  // namespace vedem::mscr_command
