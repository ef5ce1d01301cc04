// The outputs of `vedem specimen` (commands/specimen.hpp) from its plain result: the specimen
// files, summary.json and the printed report. Internal to the specimen command.
#pragma once

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vedem/run/system_report.hpp"
#include "vedem/scenario/build.hpp"
#include "vedem/scenario/scenario.hpp"
#include "vedem/specimen/specimen_stats.hpp"

namespace vedem::specimen_command {

// What run_specimen found: the scenario, its built specimen, the specimen's figures and the
// assembled system's report.
struct SpecimenResult {
  Scenario scenario;
  BuiltSpecimen built;
  SpecimenStats stats;
  SystemReport system;
  std::chrono::steady_clock::time_point started;  // for summary.json "wall_s"
};

// The files of DIR (created if missing): specimen.txt, specimen.vtk, summary.json, in that order,
// each atomically. Returns summary.json's content.
nlohmann::json write_specimen_outputs(const SpecimenResult& result, const std::string& out_dir);

// The report lines the command prints.
std::vector<std::string> specimen_report(const SpecimenResult& result, const std::string& out_dir);

}  // namespace vedem::specimen_command
