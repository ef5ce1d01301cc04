// run_specimen: `vedem specimen` as a library function (commands/specimen.hpp).
#include <chrono>

#include "commands/specimen/write.hpp"
#include "vedem/commands/specimen.hpp"
#include "vedem/run/option_error.hpp"
#include "vedem/run/output_dir.hpp"
#include "vedem/run/packing_progress.hpp"

namespace vedem {

void SpecimenOptions::validate() const {
  if (scenario.empty())
    throw_option_error({"SpecimenOptions::scenario", "scenario"}, "\"\"", "name a scenario file");
  if (out_dir.empty())
    throw_option_error({"SpecimenOptions::out_dir", "--out"}, "\"\"", "name an output directory");
}

SpecimenRun run_specimen(const SpecimenOptions& options) {
  options.validate();
  specimen_command::SpecimenResult r;
  r.started = std::chrono::steady_clock::now();
  r.scenario = read_scenario(options.scenario);
  // Everything is built and measured before the output directory is touched: bad input leaves
  // nothing behind.
  r.built = build_specimen(
      r.scenario,
      packing_progress_monitor(options.progress, options.stop_requested, "vedem specimen: "));
  const Specimen& s = r.built.specimen;
  r.stats = specimen_stats(s);
  // The assembled DEM system of the scenario's material (contacts at the test temperature).
  const BondMaterials materials = make_bond_materials(r.scenario, s);
  r.system = measure_system(s, materials, make_system_options(r.scenario), 3, 5);
  SpecimenRun run;
  // complete or absent: a failure while writing removes what this run wrote (output_dir.hpp)
  OutputDir dir(options.out_dir, "vedem specimen",
                OutputDirPolicy{options.overwrite, false, false});
  run.summary = specimen_command::write_specimen_outputs(r, options.out_dir);
  dir.commit();
  run.lines = specimen_command::specimen_report(r, options.out_dir);
  return run;
}

SpecimenRun run_specimen(const std::string& scenario_path, const std::string& out_dir) {
  SpecimenOptions o;
  o.scenario = scenario_path;
  o.out_dir = out_dir;
  return run_specimen(o);
}

}  // namespace vedem
