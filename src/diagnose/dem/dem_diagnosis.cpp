#include "vedem/diagnose/dem/dem_diagnosis.hpp"

#include <vector>

#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/diagnose/dem/bonds.hpp"
#include "vedem/scenario/build.hpp"

namespace vedem::diagnose::dem {

using calibrate::ModulusKind;

void DemDiagnosisOptions::validate() const {
  if (frequencies_per_temperature < 2)
    throw Error("DemDiagnosisOptions: frequencies_per_temperature = " +
                std::to_string(frequencies_per_temperature) + " must be at least 2");
  if (aggregate_fraction && !(*aggregate_fraction > 0.0 && *aggregate_fraction < 1.0))
    throw Error("DemDiagnosisOptions: aggregate_fraction = " + format_value(*aggregate_fraction) +
                " must lie in (0, 1)");
}

namespace {

// The rows of the scenario's kind; vedem::Error when there are none.
std::vector<DataPoint> rows_of_kind(const Diagnosis& d, bool axial, const std::string& path) {
  const ModulusKind kind = axial ? ModulusKind::axial : ModulusKind::shear;
  std::vector<DataPoint> rows;
  for (const auto& p : d.points)
    if (p.kind == kind) rows.push_back(p);
  if (rows.empty())
    throw Error("--dem " + path +
                (axial ? ": a uniaxial scenario is compared with the data's axial rows (Estar_Pa), "
                         "and the data have none; give a dsr scenario for shear rows"
                       : ": a dsr scenario is compared with the data's shear rows (Gstar_Pa), and "
                         "the data have none; give a uniaxial scenario for axial rows"));
  return rows;
}

// Model I bonds of the extended law calibrated on the specimen; when that succeeds their run
// replaces the direct mapping's, which is kept as extended_direct.
void model_I_step(const Specimen& specimen, const SystemOptions& so, const Diagnosis& d,
                  const std::vector<DataPoint>& rows, ModulusKind kind, int per_T,
                  DemDiagnosis& out) {
  out.model_I = calibrate_model_I(specimen, so, d.extended, d.points);
  if (!out.model_I->done) return;
  DemLawRun r = model_I_run(specimen, so, out.inertia, d.extended, *out.model_I, rows, kind, per_T);
  out.extended_direct = std::move(out.extended);
  out.extended = std::move(r);
  out.bonds_extended =
      "Model I calibrated on this specimen: normal and tangential bond laws (delta 1) that "
      "make its quasi-static DEM the shear law in torsion and the axial law in axial loading";
}

}  // namespace

DemDiagnosis diagnose_dem(const Scenario& sc, const std::string& path, const Diagnosis& d,
                          const DemDiagnosisOptions& options) {
  options.validate();
  const auto& progress = options.progress;
  const int per_T = options.frequencies_per_temperature;
  DemDiagnosis out;
  out.scenario = path;
  out.axial = sc.test.kind == TestKind::uniaxial;
  const ModulusKind kind = out.axial ? ModulusKind::axial : ModulusKind::shear;
  const std::vector<DataPoint> rows = rows_of_kind(d, out.axial, path);
  out.alpha = sc.material.law.alpha_source == "scenario" ? sc.material.law.alpha : 1.0;
  out.inertia = sc.integrator.inertia;
  if (progress) progress("vedem diagnose: building the specimen of " + path + " ...");
  const BuiltSpecimen built = build_specimen(sc);
  out.particles = built.specimen.particles.size();
  SystemOptions so = make_system_options(sc);
  so.drive = PlateDrive::prescribed;
  if (progress)
    progress("vedem diagnose: DEM of the baseline law on " + std::to_string(out.particles) +
             " particles ...");
  out.baseline =
      dem_law_run(built.specimen, so, out.alpha, out.inertia, d.baseline.model, rows, kind, per_T);
  out.bonds_baseline = bonds_text(d.baseline.model, kind, out.alpha);
  if (progress) progress("vedem diagnose: DEM of the extended law ...");
  out.extended =
      dem_law_run(built.specimen, so, out.alpha, out.inertia, d.extended, rows, kind, per_T);
  out.bonds_extended = bonds_text(d.extended, kind, out.alpha);
  if (d.extended.axial) {
    if (progress)
      progress("vedem diagnose: Model I bonds calibrated on the specimen (torsion and axial) ...");
    model_I_step(built.specimen, so, d, rows, kind, per_T, out);
  }
  if (d.extended.shear_law_at(d.extended.ref_group).is_solid() && !out.axial) {
    const AggregateChoice ac = aggregate_choice(sc, options.aggregate_fraction);
    if (progress)
      progress(
          "vedem diagnose: DEM of the liquid mastic law with an elastic aggregate skeleton "
          "(volume fraction " +
          format_significant(ac.fraction, 3) + ", " + ac.source + ") ...");
    out.aggregate =
        dem_aggregate_run(built.specimen, so, out.alpha, out.inertia, d.extended, rows, per_T, ac);
  }
  if (sc.integrator.kind != IntegratorKind::frequency && progress)
    progress("vedem diagnose: time-domain integration check ...");
  out.integration = integration_check(sc, built.specimen, so, out.alpha, d.baseline.model,
                                      out.baseline.delta, rows, kind);
  out.budget = error_budget(out.baseline, out.integration);
  return out;
}

}  // namespace vedem::diagnose::dem
