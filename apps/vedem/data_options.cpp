// The --data, --temp-tolerance and --replicates options shared by `vedem fit` and
// `vedem diagnose`.
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "vedem/calibrate/data_files.hpp"
#include "vedem/io/csv.hpp"

namespace vedem::cli {

void add_data_option(CLI::App* sub, std::string& data, const std::string& help) {
  sub->add_option("--data", data, help)
      ->required()
      ->check(CLI::Validator(
          [](std::string& v) {
            if (calibrate::is_glob(v)) return std::string();  // expanded when read
            return CLI::ExistingFile(v);
          },
          "FILE or GLOB"));
}

void add_temp_tolerance_option(CLI::App* sub, double& tolerance_C) {
  sub->add_option("--temp-tolerance", tolerance_C,
                  "Measured temperatures differing by less than this (C) form one isotherm, "
                  "labelled by their mean (a chain of neighbours; refused when it spans more than "
                  "2x the tolerance); 0: every distinct temperature is an isotherm")
      ->default_str("1")
      ->check(CLI::Validator(
          [](std::string& v) {
            const std::optional<double> t = io::parse_finite_double(v);
            if (t && *t >= 0.0) return std::string();
            return "--temp-tolerance = " + v + " must be a temperature difference >= 0 C";
          },
          "C >= 0"));
}

void add_replicates_option(CLI::App* sub, std::vector<int>& replicates, const std::string& help) {
  sub->add_option("--replicates", replicates, help)
      ->delimiter(',')
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            // CLI11's PositiveNumber would print its bound, the largest double (309 digits).
            char* end = nullptr;
            const long n = std::strtol(v.c_str(), &end, 10);
            if (v.empty() || *end != '\0' || n < 1)
              return v + " must be a whole number >= 1 (replicates are numbered from 1)";
            return std::string();
          },
          "INT>=1"));
}

}  // namespace vedem::cli
