// vedem run summary: the summary.json that every command's output directory holds (docs/DESIGN.md
// section 4 pins its stable core for `vedem simulate`; fit and diagnose write one as well, beside
// their detailed fit.json / diagnosis.json):
//   {"vedem_version", "command", "status": "complete", "inputs": {...}, "results": {...},
//    "wall_s": seconds of wall time, "files": [...]}
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vedem {

// Writes dir/summary.json atomically.
void write_run_summary(const std::string& dir, const std::string& command,
                       const nlohmann::ordered_json& inputs, const nlohmann::ordered_json& results,
                       double wall_s, const std::vector<std::string>& files);

}  // namespace vedem
