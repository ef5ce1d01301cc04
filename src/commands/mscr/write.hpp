// The outputs of `vedem mscr` (commands/mscr.hpp): mscr.json, the CSV curves and cycles, plots,
// report.md and summary.json; or, with --fit-constants, the constants file and its record.
#pragma once

#include <string>
#include <vector>

#include "vedem/commands/mscr.hpp"

namespace vedem::mscr_command {

void write_outputs(MscrRun& run, const MscrRunOptions& opt,
                   const calibrate::MscrPredictionOptions& po, double wall_s);
std::vector<std::string> report_lines(const MscrRun& run, const MscrRunOptions& opt, double wall_s);

// "0.1" for 100 Pa: the stress in kPa as the MSCR data file's column names write it.
std::string kpa_label(double stress_Pa);

}  // namespace vedem::mscr_command
