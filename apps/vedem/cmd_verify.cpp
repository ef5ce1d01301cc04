// vedem verify: the physics checks of this build against closed forms and exact answers
// (commands/verify.hpp), with a table on stdout and DIR/summary.json, DIR/verify.csv.
#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "vedem/commands/verify.hpp"
#include "vedem/core/error.hpp"

namespace vedem::cli {

void register_verify(CLI::App& app) {
  auto opt = std::make_shared<VerifyOptions>();
  opt->out_dir = "out/verify";
  CLI::App* sub =
      app.add_subcommand("verify", "Checks this build against closed forms and exact answers");
  sub->footer(
      "Cases (measured value, bound from the numerics): GK -> Prony interconversion; one GK "
      "contact's\n"
      "creep vs the closed form; the DEM Jacobian vs finite differences; the frequency-domain "
      "identity\n"
      "(DEM phase = macro phase); a CVODE DSR point vs the exact steady state; and without "
      "--quick\n"
      "CVODE creep and relaxation of a Burgers assembly vs the closed forms and explicit Verlet's\n"
      "convergence order. Writes DIR/summary.json and DIR/verify.csv; exits 1 when a case fails.\n"
      "A few seconds (--quick: about one).\n");
  sub->add_flag("--quick", opt->quick,
                "Leave out the time-domain histories (creep, relaxation, explicit order)");
  sub->add_option("--out", opt->out_dir, "Output directory (created if missing)")
      ->default_str("out/verify");
  sub->add_flag("--overwrite", opt->overwrite,
                "Replace a previous vedem run in --out: removes only the files its summary.json "
                "lists (a directory holding one is refused without it)");
  sub->callback([opt] {
    if (!global_options().quiet)
      opt->progress = [](const std::string& line) { std::cerr << line << std::endl; };
    const VerifyRun run = run_verification(*opt);
    say("vedem verify: " + std::to_string(run.cases.size() - run.failed) + " of " +
        std::to_string(run.cases.size()) + " cases passed in " +
        format_value(std::round(run.wall_s * 10.0) / 10.0) + " s; " + opt->out_dir +
        "/summary.json");
    if (run.failed > 0) {
      std::string names;
      for (const auto& c : run.cases)
        if (!c.passed) names += (names.empty() ? "" : ", ") + c.id;
      throw Error(std::to_string(run.failed) + " verification case(s) failed: " + names + " (see " +
                  opt->out_dir + "/verify.csv)");
    }
  });
}

}  // namespace vedem::cli
