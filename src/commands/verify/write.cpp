// The outputs of `vedem verify` (write.hpp).
#include "commands/verify/write.hpp"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "vedem/core/version.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/io/csv.hpp"

namespace vedem::verify_command {

void write_verify_outputs(const VerifyRun& run, const VerifyOptions& opt) {
  std::filesystem::create_directories(opt.out_dir);
  nlohmann::ordered_json j;
  j["vedem_version"] = kVersion;
  j["command"] = "verify";
  j["quick"] = opt.quick;
  j["passed"] = run.failed == 0;
  j["failed"] = run.failed;
  j["wall_s"] = run.wall_s;
  std::ostringstream csv;
  csv << "id,measured,rule,target,bound,unit,passed,wall_s,what\n";
  for (const auto& c : run.cases) {
    nlohmann::ordered_json e;
    e["id"] = c.id;
    e["what"] = c.what;
    e["measured"] = std::isfinite(c.measured) ? nlohmann::ordered_json(c.measured)
                                              : nlohmann::ordered_json(nullptr);
    e["rule"] = c.rule;
    if (c.rule == "within") e["target"] = c.target;
    e["bound"] = c.bound;
    e["unit"] = c.unit;
    e["passed"] = c.passed;
    e["wall_s"] = c.wall_s;
    j["cases"].push_back(e);
    csv << c.id << ',' << io::csv_number(c.measured) << ',' << c.rule << ','
        << io::csv_number(c.target) << ',' << io::csv_number(c.bound) << ',' << c.unit << ','
        << (c.passed ? 1 : 0) << ',' << io::csv_number(c.wall_s) << ",\"" << c.what << "\"\n";
  }
  const std::filesystem::path dir(opt.out_dir);
  j["files"] = {(dir / "verify.csv").string(), (dir / "summary.json").string()};
  io::write_file_atomic((dir / "verify.csv").string(), csv.str());
  io::write_file_atomic((dir / "summary.json").string(), j.dump(2) + "\n");
}

}  // namespace vedem::verify_command
