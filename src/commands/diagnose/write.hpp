// The outputs of `vedem diagnose` (the files listed in commands/diagnose.hpp), written from the
// plain results of run_diagnose: the diagnosis, the DEM diagnoses and the options they came from.
#pragma once

#include <chrono>

#include "vedem/commands/diagnose.hpp"

namespace vedem::diagnose_output {

// Writes every file into options.out_dir (created when missing; vedem::Error when it cannot be),
// each atomically, and records them in run.files (and the plots' note in run.plot_note);
// summary.json's wall time runs from t_run.
void write_outputs(const DiagnoseRunOptions& options, std::chrono::steady_clock::time_point t_run,
                   DiagnoseRun& run);

}  // namespace vedem::diagnose_output
