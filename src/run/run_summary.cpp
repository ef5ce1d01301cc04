#include "vedem/run/run_summary.hpp"

#include <filesystem>

#include "vedem/core/version.hpp"
#include "vedem/io/atomic_file.hpp"

namespace vedem {

void write_run_summary(const std::string& dir, const std::string& command,
                       const nlohmann::ordered_json& inputs, const nlohmann::ordered_json& results,
                       double wall_s, const std::vector<std::string>& files) {
  nlohmann::ordered_json j;
  j["vedem_version"] = kVersion;
  j["command"] = command;
  j["status"] = "complete";
  j["inputs"] = inputs;
  j["results"] = results;
  j["wall_s"] = wall_s;
  j["files"] = files;
  io::write_file_atomic((std::filesystem::path(dir) / "summary.json").string(), j.dump(2) + "\n");
}

}  // namespace vedem
