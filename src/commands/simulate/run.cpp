// run_simulation and run_simulation_batch: `vedem simulate` as library functions
// (commands/simulate.hpp): the studies, one queue of their items over threads and ranks, then
// each study's outputs.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>

#include "commands/simulate/study.hpp"
#include "vedem/commands/simulate.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/run/option_error.hpp"
#include "vedem/run/output_dir.hpp"
#include "vedem/run/work_queue.hpp"

namespace vedem {

using simulate_command::json;
using simulate_command::line_mutex;
using simulate_command::Study;

namespace {

// The unfinished items of every study over the threads and ranks, lowest frequency first (the
// costly ones), each accepted by its study on rank 0 as it finishes; after_each runs after each
// accepted item. Returns the number of items finished before (resumed) and whether it stopped.
struct QueueOutcome {
  std::size_t finished_before = 0, finished_now = 0, total = 0;
  bool stopped = false;
};

QueueOutcome run_queue(std::vector<std::unique_ptr<Study>>& studies, const SimulateOptions& opt,
                       const std::function<void()>& after_each) {
  const ProcessWorld& world = process_world();
  const bool root = world.rank == 0;
  std::vector<std::pair<std::size_t, std::size_t>> flat;  // (study, item) of every item
  for (std::size_t s = 0; s < studies.size(); ++s)
    for (std::size_t i = 0; i < studies[s]->items().size(); ++i) flat.emplace_back(s, i);
  QueueOutcome q;
  q.total = flat.size();
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < flat.size(); ++k)
    if (!studies[flat[k].first]->finished(flat[k].second)) order.push_back(k);
  auto freq = [&](std::size_t k) {
    return studies[flat[k].first]->items()[flat[k].second].freq_Hz;
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return freq(a) < freq(b); });
  q.finished_before = q.finished_now = flat.size() - order.size();
  if (root && opt.progress && !order.empty() && order.size() < flat.size()) {
    std::lock_guard<std::mutex> g(line_mutex());
    opt.progress("vedem simulate: resuming: " + std::to_string(q.finished_before) + " of " +
                 std::to_string(flat.size()) + " items finished before");
  }
  const auto t_queue = std::chrono::steady_clock::now();
  // "about N s left": the wall time per item finished in this run times the items still to run
  // (a rough estimate: items run lowest frequency first, and those usually cost most).
  auto time_left = [&]() -> std::string {
    const std::size_t here = q.finished_now - q.finished_before, left = q.total - q.finished_now;
    if (here == 0 || left == 0) return "";
    const double per_item = seconds_since(t_queue) / static_cast<double>(here);
    return ", about " + format_significant(per_item * static_cast<double>(left), 4) + " s left";
  };
  auto work = [&](std::size_t k) { return studies[flat[k].first]->work(flat[k].second); };
  std::atomic<bool> halt{false};
  auto done = [&](std::size_t k, const std::string& text) {
    Study& s = *studies[flat[k].first];
    // counted before the progress line is written, so that its estimate includes this item
    const json r = json::parse(text);
    if (r["status"] ==
        "stopped") {  // an item stopped (its rank got the signal): stop the whole run
      q.stopped = true;
      halt = true;
      return;
    }
    ++q.finished_now;
    s.accept(flat[k].second, r, time_left());
    if (after_each) after_each();
  };
  WorkQueueOptions wq;
  wq.threads = opt.threads;
  wq.stop_requested = [&] { return halt || (opt.stop_requested && opt.stop_requested()); };
  run_work_items(order, work, done, wq);
  if (opt.stop_requested && opt.stop_requested() && q.finished_now < q.total) q.stopped = true;
  return q;
}

// A batch scenario's directory name: its file name without the extension.
std::string batch_stem(const Scenario& sc) {
  return std::filesystem::path(sc.source).stem().string();
}

// The batch's summary: every study's state and the totals.
simulate_command::BatchSummary batch_summary(const std::vector<std::unique_ptr<Study>>& studies,
                                             const std::string& status, const SimulateOptions& opt,
                                             std::chrono::steady_clock::time_point t_start) {
  const ProcessWorld& world = process_world();
  simulate_command::BatchSummary b;
  b.status = status;
  for (const auto& s : studies) {
    const json& sj = s->summary();
    simulate_command::BatchScenario e;
    e.scenario = s->source();
    e.name = std::filesystem::path(s->out_dir()).filename().string();
    e.out_dir = s->out_dir();
    e.summary = (std::filesystem::path(s->out_dir()) / "summary.json").string();
    e.status = sj["status"];
    e.test = sj["test"];
    e.items = s->items().size();
    e.finished = sj["work"]["finished"].get<std::size_t>();
    e.item_inputs = json::array();
    for (const auto& w : s->items()) e.item_inputs.push_back(w.inputs);
    e.failed_items = sj["failed_items"];
    b.items += e.items;
    b.finished += e.finished;
    b.failed += sj["failed_items"].size();
    b.resumed = b.resumed || s->resumed();
    b.scenarios.push_back(std::move(e));
  }
  b.ranks = world.size;
  b.threads = opt.threads;
  b.mpi_built = mpi_built();
  b.wall_s = seconds_since(t_start);
  return b;
}

}  // namespace

void SimulateOptions::validate() const {
  if (out_dir.empty())
    throw_option_error({"SimulateOptions::out_dir", "--out"}, "\"\"", "name an output directory");
  if (threads < 1 || threads > 4096)
    throw_option_error({"SimulateOptions::threads", "--threads"}, std::to_string(threads),
                       "be in [1, 4096]");
  if (!(point_progress_every_s >= 0.0) || !std::isfinite(point_progress_every_s))
    throw_option_error({"SimulateOptions::point_progress_every_s", ""},
                       format_value(point_progress_every_s), "be >= 0 and finite");
  if (!(summary_every_s >= 0.0) || !std::isfinite(summary_every_s))
    throw_option_error({"SimulateOptions::summary_every_s", ""}, format_value(summary_every_s),
                       "be >= 0 and finite");
  if (resume && overwrite)
    throw_option_error({"SimulateOptions::overwrite", "--overwrite"}, "true",
                       "not be given with --resume (continue the run, or replace it)");
}

SimulationRun run_simulation(const Scenario& sc, const SimulateOptions& opt) {
  opt.validate();
  const auto t_start = std::chrono::steady_clock::now();
  const bool root = process_world().rank == 0;
  std::vector<std::unique_ptr<Study>> studies;
  studies.push_back(std::make_unique<Study>(sc, opt.out_dir, "", opt));
  Study& study = *studies.front();
  study.prepare();
  const QueueOutcome q = run_queue(studies, opt, nullptr);
  SimulationRun run;
  if (!root) return run;  // the other ranks: rank 0 writes everything

  const std::size_t n = study.items().size(), fin = study.finished_count();
  if (q.stopped) {
    const std::string what = "stopped on request: " + std::to_string(fin) + " of " +
                             std::to_string(n) + " items finished, checkpoints in " +
                             (std::filesystem::path(opt.out_dir) / "checkpoints").string();
    study.stop(what);
    throw SimulationStopped("vedem simulate " + what +
                            "; continue with --resume (same scenario and --out)");
  }
  study.finish();
  run.summary = study.summary();
  run.summary_writes = study.summary_writes();
  run.files = study.files();
  run.lines = study.lines();
  const json& failed = run.summary["failed_items"];
  if (!failed.empty()) {
    const json& f0 = failed[0];
    throw Error(std::to_string(failed.size()) + " of " + std::to_string(n) +
                " items failed (summary.json failed_items; the others are written); first: " +
                f0["id"].get<std::string>() + " " + f0["inputs"].dump() + ": " +
                f0["error"].get<std::string>());
  }
  run.lines.insert(run.lines.begin(),
                   "vedem simulate: " + std::to_string(run.summary["results"].size()) +
                       " results in " + format_significant(seconds_since(t_start), 4) + " s -> " +
                       opt.out_dir + "/summary.json");
  return run;
}

SimulationRun run_simulation_batch(const std::vector<Scenario>& scenarios,
                                   const SimulateOptions& opt) {
  opt.validate();
  if (scenarios.empty()) throw Error("no scenario given");
  const auto t_start = std::chrono::steady_clock::now();
  const ProcessWorld& world = process_world();
  const bool root = world.rank == 0;
  // Each scenario's outputs go to DIR/<stem>: two scenarios with one stem would share a directory.
  for (std::size_t a = 0; a < scenarios.size(); ++a)
    for (std::size_t b = 0; b < a; ++b)
      if (batch_stem(scenarios[a]) == batch_stem(scenarios[b]))
        throw Error("scenarios " + scenarios[b].source + " and " + scenarios[a].source +
                    " have the same name \"" + batch_stem(scenarios[a]) +
                    "\" (each scenario's outputs go to " + opt.out_dir + "/<name>/): rename one");
  const std::filesystem::path dir(opt.out_dir);
  // Every scenario is built before anything is written: bad input leaves nothing.
  std::vector<std::unique_ptr<Study>> studies;
  for (const auto& sc : scenarios)
    studies.push_back(
        std::make_unique<Study>(sc, (dir / batch_stem(sc)).string(), batch_stem(sc), opt));
  const std::string summary_path = (dir / "summary.json").string();
  if (root) {
    OutputDirPolicy policy;
    policy.overwrite = opt.overwrite;
    policy.resume = opt.resume;
    policy.resume_allowed = true;
    OutputDir out(opt.out_dir, "vedem simulate", policy);
    out.commit();
  }
  for (auto& s : studies) s->prepare();
  // Rewrites DIR/summary.json: the scenarios, their items and failures.
  json j;  // as last written
  std::size_t batch_writes = 0;
  auto t_written = std::chrono::steady_clock::now();
  auto write_summary = [&](const std::string& status) {
    j = simulate_command::write_batch_summary(summary_path,
                                              batch_summary(studies, status, opt, t_start));
    ++batch_writes;
    t_written = std::chrono::steady_clock::now();
  };
  if (root) {
    write_summary("running");
    if (opt.progress)
      opt.progress("vedem simulate: batch of " + std::to_string(studies.size()) + " scenarios -> " +
                   opt.out_dir);
  }
  const QueueOutcome q = run_queue(studies, opt, [&] {
    if (seconds_since(t_written) >= opt.summary_every_s) write_summary("running");
  });
  SimulationRun run;
  if (!root) return run;
  if (q.stopped) {
    const std::string what = "stopped on request: " + std::to_string(q.finished_now) + " of " +
                             std::to_string(q.total) +
                             " items finished, checkpoints in each scenario's checkpoints/";
    for (auto& s : studies) s->stop(what);
    write_summary("stopped: " + what);
    throw SimulationStopped("vedem simulate " + what +
                            "; continue with --resume (same scenarios and --out)");
  }
  std::size_t nfailed = 0;
  std::string first_failure;
  for (auto& s : studies) {
    s->finish();
    for (const auto& f : s->files()) run.files.push_back(f);
    for (const auto& l : s->lines())
      run.lines.push_back("  " + std::filesystem::path(s->out_dir()).filename().string() + ": " +
                          l.substr(std::min(l.size(), l.find_first_not_of(' '))));
    const json& failed = s->summary()["failed_items"];
    if (!failed.empty() && first_failure.empty())
      first_failure = s->source() + " " + failed[0]["id"].get<std::string>() + " " +
                      failed[0]["inputs"].dump() + ": " + failed[0]["error"].get<std::string>();
    nfailed += failed.size();
  }
  write_summary(nfailed ? "complete: " + std::to_string(nfailed) + " of " +
                              std::to_string(q.total) + " items failed"
                        : "complete");
  run.files.insert(run.files.begin(), summary_path);
  run.summary = j;
  run.summary_writes = batch_writes;
  for (const auto& s : studies) run.summary_writes += s->summary_writes();
  if (nfailed)
    throw Error(
        std::to_string(nfailed) + " of " + std::to_string(q.total) +
        " items failed (summary.json scenarios[].failed_items; the others are written); first: " +
        first_failure);
  run.lines.insert(run.lines.begin(), "vedem simulate: " + std::to_string(studies.size()) +
                                          " scenarios, " + std::to_string(q.total) + " items in " +
                                          format_significant(seconds_since(t_start), 4) + " s -> " +
                                          summary_path);
  return run;
}

}  // namespace vedem
