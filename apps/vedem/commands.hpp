// The subcommands of the `vedem` program. Each lives in apps/vedem/cmd_<name>.cpp and adds itself
// to the app with register_<name>(app): its options, its --help text and a callback that does the
// work. A callback reports failure by throwing (vedem::Error or std::exception); main() prints
// "vedem <cmd>: error: <reason>" and exits with 1. To add a command: write cmd_<name>.cpp with
// register_<name>, declare it here and call it in main.cpp.
#pragma once

#include <string>

namespace CLI {
class App;
}

namespace vedem::cli {

// Options of the top-level app, shared by every subcommand.
struct GlobalOptions {
  bool quiet = false;  // --quiet: no progress or summary lines on stdout
};
GlobalOptions& global_options();

// Prints a line to stdout unless --quiet.
void say(const std::string& line);

// Prints "<command>: warning: <text>" on stderr, also under --quiet: a plausibility warning is a
// possible problem with the input, and stderr is for problems.
void warn(const std::string& command, const std::string& text);
// --data of fit and diagnose: an existing file, or a glob ('*', '?' in the file name) that vedem
// expands (calibrate/data_files.hpp); the help text is the caller's.
void add_data_option(CLI::App* sub, std::string& data, const std::string& help);
// --temp-tolerance [C]: measured temperatures closer than this form one isotherm (>= 0).
void add_temp_tolerance_option(CLI::App* sub, double& tolerance_C);
// --replicates LIST: replicate numbers (whole numbers >= 1, comma-separated).
void add_replicates_option(CLI::App* sub, std::vector<int>& replicates, const std::string& help);

void register_curve(CLI::App& app);
void register_specimen(CLI::App& app);
void register_fit(CLI::App& app);
void register_simulate(CLI::App& app);
void register_diagnose(CLI::App& app);
void register_verify(CLI::App& app);
void register_bench(CLI::App& app);
void register_mscr(CLI::App& app);

}  // namespace vedem::cli
