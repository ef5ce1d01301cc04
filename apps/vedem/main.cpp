// vedem: the command-line program (docs/DESIGN.md section 4). One subcommand per file
// (commands.hpp). Exit status: 0 on success (and for --help, --version), 1 on any failure, with one
// line "vedem <cmd>: error: <reason>" on stderr.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>

#include "commands.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/version.hpp"

namespace vedem::cli {

GlobalOptions& global_options() {
  static GlobalOptions options;
  return options;
}

void say(const std::string& line) {
  if (!global_options().quiet) std::cout << line << "\n" << std::flush;
}

void warn(const std::string& command, const std::string& text) {
  std::cerr << command << ": warning: " << text << std::endl;
}

}  // namespace vedem::cli

namespace {

// "vedem <cmd>" for the subcommand being run, "vedem" before one is known.
std::string program_label(const CLI::App& app) {
  std::string label = "vedem";
  const CLI::App* at = &app;
  while (true) {
    const auto subs = at->get_subcommands();
    if (subs.empty()) break;
    at = subs.front();
    label += " " + at->get_name();
  }
  return label;
}

// One line: newlines inside a message become "; ".
std::string one_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  for (std::size_t p; (p = s.find('\n')) != std::string::npos;) s.replace(p, 1, "; ");
  return s;
}

// CHOLMOD's supernodal factorization (Debian's SuiteSparse 5.12) runs its assembly loops with a
// compiled-in OpenMP num_threads(4) clause, which OMP_NUM_THREADS cannot lower: on 2 cores, with a
// factorization every 20-40 CVODE steps, the 4 threads cost 180,000 context switches and about 13 %
// of the CPU time of a seed 002 DSR point, more with two points (ranks or --threads) at once. Only
// OMP_THREAD_LIMIT caps such a clause, and libgomp reads it when it is loaded, before main(): so
// the program sets it and runs itself again (same pid, same arguments), unless the user set it.
void limit_openmp_threads(char** argv) {
  if (std::getenv("OMP_THREAD_LIMIT")) return;
  if (setenv("OMP_THREAD_LIMIT", "1", 1) != 0) return;
  execv("/proc/self/exe", argv);
  // exec failed: carry on with CHOLMOD's threads (correct, only slower).
}

}  // namespace

int main(int argc, char** argv) {
  limit_openmp_threads(argv);
  CLI::App app{"vedem: implicit viscoelastic DEM of asphalt mastics and mixtures", "vedem"};
  app.set_version_flag("--version", std::string("vedem ") + vedem::kVersion);
  app.add_flag("-q,--quiet", vedem::cli::global_options().quiet,
               "Print nothing on success (errors still go to stderr)");
  app.require_subcommand(1);
  app.fallthrough();  // --quiet may come after the subcommand too

  vedem::cli::register_curve(app);
  vedem::cli::register_specimen(app);
  vedem::cli::register_fit(app);
  vedem::cli::register_simulate(app);
  vedem::cli::register_diagnose(app);
  vedem::cli::register_verify(app);
  vedem::cli::register_bench(app);
  vedem::cli::register_mscr(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string reason = one_line(e.what());
    if (app.get_subcommands().empty() && argc > 1 && argv[1][0] != '-') {
      std::string names;
      const CLI::App& defined = app;
      for (const CLI::App* sub : defined.get_subcommands([](const CLI::App*) { return true; }))
        names += (names.empty() ? "" : ", ") + sub->get_name();
      reason = "unknown command '" + std::string(argv[1]) + "' (commands: " + names + ")";
    }
    std::cerr << program_label(app) << ": error: " << reason << " (run with --help for usage)\n";
    return 1;
  } catch (const vedem::Error& e) {
    std::cerr << program_label(app) << ": error: " << one_line(e.what()) << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << program_label(app) << ": error: " << one_line(e.what()) << "\n";
    return 1;
  }
  return 0;
}
