// vedem::run_specimen: what `vedem specimen SCENARIO --out DIR` does. Reads the scenario, builds
// (or reads) its specimen with its phases, assembles the DEM system of its material at the test
// temperature (system_report.hpp: counts, state size and split, Jacobian nonzeros, assembly and
// RHS wall times) and only then writes DIR/specimen.txt, DIR/specimen.vtk and DIR/summary.json
// (inputs, specimen, packing report, "system", version), each atomically: bad input leaves nothing.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vedem {

struct SpecimenOptions {
  std::string scenario;  // the scenario file (TOML)
  std::string out_dir;   // --out
  // --overwrite: replace a previous vedem run in out_dir (only the files its summary.json lists);
  // without it such a directory is refused (run/output_dir.hpp).
  bool overwrite = false;
  // A random packing's progress line every 5 s of wall time (may be empty), and its stop: polled
  // at least every 0.2 s, true ends the packing with PackingStopped (may be empty).
  std::function<void(const std::string&)> progress;
  std::function<bool()> stop_requested;
  // Throws vedem::Error (run/option_error.hpp form) for an empty scenario path or out_dir.
  void validate() const;
};

struct SpecimenRun {
  nlohmann::json summary;          // as written to summary.json
  std::vector<std::string> lines;  // the report the command prints
};

// Validates the options, then builds, measures and writes.
SpecimenRun run_specimen(const SpecimenOptions& options);
SpecimenRun run_specimen(const std::string& scenario_path, const std::string& out_dir);

}  // namespace vedem
