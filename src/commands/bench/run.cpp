// run_bench: `vedem bench` as a library function (commands/bench.hpp): the bench specimen and
// system, then each section in turn, bench.json rewritten after each; at the end summary.json
// (listing bench.json). The output directory follows run/output_dir.hpp: a previous run is refused
// without --overwrite, and a bench that fails leaves nothing new.
#include <algorithm>
#include <filesystem>
#include <optional>
#include <set>

#include "commands/bench/context.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/core/version.hpp"
#include "vedem/run/option_error.hpp"
#include "vedem/run/output_dir.hpp"
#include "vedem/run/run_summary.hpp"
#include "vedem/run/work_queue.hpp"

namespace vedem {

namespace {

const std::vector<std::string> kSections{"frequency",   "solvers", "cvode",    "explicit",
                                         "creep",       "peer",    "accuracy", "sweep",
                                         "cvode_sweep", "scaling", "mscr",     "scaling_amg"};
const std::set<std::string> kQuickSections{"frequency", "solvers", "cvode",
                                           "explicit",  "creep",   "scaling"};

// A bench.json without a vedem summary.json beside it (a bench that was killed, or one from before
// bench wrote summary.json) is a previous run as well: refused in OutputDir's words unless
// --overwrite. Read-only, so every MPI rank checks it and all stop together.
void refuse_previous_bench(const BenchOptions& o) {
  const std::filesystem::path json = std::filesystem::path(o.out_dir) / "bench.json";
  std::error_code ec;
  if (o.overwrite || holds_vedem_run(o.out_dir) || !std::filesystem::exists(json, ec)) return;
  throw Error("--out = \"" + o.out_dir + "\" holds the outputs of a previous vedem run (" +
              json.string() +
              "); vedem bench does not mix or delete them: rerun with --overwrite to replace it, "
              "or choose another --out");
}

}  // namespace

void BenchOptions::validate() const {
  if (out_dir.empty())
    throw_option_error({"BenchOptions::out_dir", "--out"}, "\"\"", "name a directory");
  for (const auto& name : sections)
    if (std::find(kSections.begin(), kSections.end(), name) == kSections.end())
      throw_option_error({"BenchOptions::sections", "--sections"}, "\"" + name + "\"",
                         "be one of frequency, solvers, cvode, explicit, creep, peer, "
                         "accuracy, sweep, cvode_sweep, scaling, mscr, scaling_amg");
  if (specimen_particles != 0 && specimen_particles < 50)
    throw_option_error({"BenchOptions::specimen_particles", "--particles"},
                       std::to_string(specimen_particles), "be at least 50 (or 0: the default)");
  for (int n : scaling_particles)
    if (n < 50)
      throw_option_error({"BenchOptions::scaling_particles", "--scaling-particles"},
                         std::to_string(n), "be at least 50 (each count)");
  if (scaling_cvode_max_particles < -1)
    throw_option_error({"BenchOptions::scaling_cvode_max_particles", "--scaling-cvode-max"},
                       std::to_string(scaling_cvode_max_particles),
                       "be at least -1 (-1: the default)");
  if (scaling_solves_max_particles < -1)
    throw_option_error({"BenchOptions::scaling_solves_max_particles", "--scaling-solves-max"},
                       std::to_string(scaling_solves_max_particles),
                       "be at least -1 (-1: every count)");
}

BenchRun run_bench(const BenchOptions& options) {
  options.validate();
  const bool root = process_world().rank == 0;
  refuse_previous_bench(options);
  // complete or absent: a failure (an exception out of a section) removes what this run wrote
  std::optional<OutputDir> out;
  if (root)
    out.emplace(options.out_dir, "vedem bench", OutputDirPolicy{options.overwrite, false, false});
  const auto t0 = bench::Clock::now();
  BenchRun run;
  bench::json& rep = run.report;
  rep["version"] = kVersion;
  rep["machine"] = bench::machine_json();
  rep["load_1min_start"] = bench::load1();
  rep["quick"] = options.quick;
  rep["status"] = "running";
  bench::Context c(options, rep);
  c.root = root;
  c.particles =
      options.specimen_particles > 0 ? options.specimen_particles : (options.quick ? 500 : 3642);
  c.freqs = options.quick ? std::vector<double>{1.0, 100.0}
                          : std::vector<double>{0.01, 0.1, 1.0, 10.0, 100.0};
  auto ts = bench::Clock::now();
  c.specimen = std::make_unique<Specimen>(bench::seed002_specimen(c.particles));
  c.sys = std::make_unique<DemSystem>(*c.specimen, bench::seed002_bonds(), SystemOptions{});
  rep["specimen"] = {
      {"what", "seed 002 random Laguerre specimen (seed 1), cell diameters 0.35-0.40 mm"},
      {"particles", c.specimen->particles.size()},
      {"diameter_m", c.specimen->diameter_m},
      {"height_m", c.specimen->height_m},
      {"free_particles", c.sys->free_particles()},
      {"contacts", c.sys->contacts().size()},
      {"states", c.sys->state_size()},
      {"jacobian_nonzeros", "not assembled (yet): set at the end if a section assembled it"},
      {"law", "seed 002 M-0 at 30 C, 9-element GK, delta 1.91, alpha 1, rigid plates"},
      {"strain", bench::kStrain},
      {"build_s", seconds_since(ts)}};
  c.say("vedem bench" + std::string(options.quick ? " --quick" : "") + ": " +
        std::to_string(c.specimen->particles.size()) + " particles, " +
        std::to_string(c.sys->state_size()) + " states" + bench::load_tag());
  c.save();
  for (const std::string& name : kSections) {
    const bool wanted = options.sections.empty()
                            ? (!options.quick || kQuickSections.count(name))
                            : std::find(options.sections.begin(), options.sections.end(), name) !=
                                  options.sections.end();
    if (!wanted) continue;
    // Under MPI the other ranks take part in the sections with work items (cvode, cvode_sweep)
    // only.
    if (!root && name != "cvode" && name != "cvode_sweep") continue;
    c.say(name + ":");
    const auto t1 = bench::Clock::now();
    const double l0 = bench::load1();
    bench::json s;
    if (name == "frequency")
      s = bench::section_frequency(c);
    else if (name == "solvers")
      s = bench::section_solvers(c);
    else if (name == "cvode")
      s = bench::section_cvode(c);
    else if (name == "explicit")
      s = bench::section_explicit(c);
    else if (name == "creep")
      s = bench::section_creep(c);
    else if (name == "peer")
      s = bench::section_peer(c);
    else if (name == "accuracy")
      s = bench::section_accuracy(c);
    else if (name == "mscr")
      s = bench::section_mscr(c);
    else if (name == "scaling")
      s = bench::section_scaling(c);
    else if (name == "scaling_amg")
      s = bench::section_scaling_amg(c);
    else if (name == "sweep")
      s = bench::section_sweep(c);
    else if (name == "cvode_sweep")
      s = bench::section_cvode_sweep(c);
    s["section_wall_s"] = seconds_since(t1);
    s["load_1min_start"] = l0;
    s["load_1min_end"] = bench::load1();
    rep["sections"][name] = s;
    c.save();
  }
  if (c.sys->jacobian_assembled())
    rep["specimen"]["jacobian_nonzeros"] = c.sys->jacobian().nnz();
  else
    rep["specimen"]["jacobian_nonzeros"] = "not assembled (no section ran on the full Jacobian)";
  run.wall_s = seconds_since(t0);
  rep["wall_s"] = run.wall_s;
  rep["load_1min_end"] = bench::load1();
  rep["ranks"] = process_world().size;
  rep["status"] = "complete";
  c.save();
  if (root) {
    nlohmann::ordered_json inputs = {{"quick", options.quick},
                                     {"sections", options.sections},
                                     {"specimen_particles", c.particles}};
    nlohmann::ordered_json results = {{"status", "complete"}, {"ranks", process_world().size}};
    write_run_summary(options.out_dir, "bench", inputs, results, run.wall_s,
                      {(std::filesystem::path(options.out_dir) / "bench.json").string()});
    out->commit();
  }
  return run;
}

}  // namespace vedem
