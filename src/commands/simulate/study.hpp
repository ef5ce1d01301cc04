// One scenario of a `vedem simulate` run (commands/simulate.hpp): its specimens and DEM systems,
// its work items (seeds x temperatures x frequencies, or one creep / relaxation / mscr run per
// seed and temperature), the running of one item and, on rank 0, its outputs in its own directory.
// Internal to the simulate command.
#pragma once

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "commands/simulate/write.hpp"
#include "vedem/commands/simulate.hpp"
#include "vedem/experiment/mass_scale_choice.hpp"
#include "vedem/experiment/mscr_test.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/run/work_queue.hpp"
#include "vedem/scenario/build.hpp"
#include "vedem/scenario/material_at.hpp"

namespace vedem::simulate_command {

using json = nlohmann::json;

// The DEM system of one seed and temperature (the bond laws are the law at the test temperature).
struct CaseSystem {
  const BuiltSpecimen* built = nullptr;
  BondMaterials materials;
  std::unique_ptr<DemSystem> sys;
  double system_s = 0.0;  // wall time of its construction
};

// The specimens (one per seed) and DEM systems (one per seed and temperature) of one scenario,
// each built on first use by whichever thread needs it (cases.cpp).
class CaseSystems {
 public:
  // `monitor`: the random packings' progress and stop (run/packing_progress.hpp; may be empty).
  CaseSystems(const Scenario& sc, std::vector<unsigned> seeds,
              std::vector<std::optional<double>> temps, PackingMonitor monitor = PackingMonitor());
  const CaseSystem& get(std::size_t seed_k, std::size_t temp_k);

 private:
  Scenario case_scenario(std::size_t seed_k, std::size_t temp_k) const;
  const BuiltSpecimen& specimen(std::size_t seed_k);

  const Scenario& sc_;
  std::vector<unsigned> seeds_;
  std::vector<std::optional<double>> temps_;
  PackingMonitor monitor_;
  std::vector<std::once_flag> spec_flags_;
  std::vector<std::unique_ptr<BuiltSpecimen>> specimens_;
  std::vector<std::once_flag> sys_flags_;
  std::vector<std::unique_ptr<CaseSystem>> systems_;
};

struct WorkItem {
  std::size_t seed_k = 0, temp_k = 0;
  unsigned seed = 0;
  std::optional<double> temp_C;
  long freq_k = -1;  // dynamic: index into [test] freq_Hz
  double freq_Hz = 0.0;
  std::string id;
  json inputs;
};

// A temperature in an item id: "T30C", "T22p5C", "Tm10C" (distinct temperatures, distinct ids).
std::string temp_tag(double T);
json temp_json(const std::optional<double>& T);         // the number, or null
std::string temp_text(const std::optional<double>& T);  // "30 C", or "Tref"
// Progress lines come from the dispatching thread and from compute threads (inside a point).
std::mutex& line_mutex();

class Study {
 public:
  // label: "" for a single scenario, its stem in a batch (prefixes its progress lines).
  Study(const Scenario& sc, std::string out_dir, std::string label, const SimulateOptions& opt);

  // Rank 0: the --resume check, the directories and the first summary.json. Throws vedem::Error.
  void prepare();
  // Any rank and thread: one item, its result as JSON text (item.cpp).
  std::string work(std::size_t idx);
  // Rank 0: a finished item arrived; false when it was stopped (not finished).
  bool accept(std::size_t idx, const json& result, const std::string& time_left);
  // Rank 0, after the queue: VTK, plots, the identity headline, the final summary.json.
  void finish();
  // Rank 0: the run was stopped.
  void stop(const std::string& what) { flush("stopped: " + what); }

  const std::vector<WorkItem>& items() const { return items_; }
  bool finished(std::size_t idx) const { return results_[idx].has_value(); }
  std::size_t finished_count() const;
  const json& summary() const { return j_; }
  const std::string& out_dir() const { return opt_dir_; }
  const std::string& source() const { return sc_.source; }
  const std::vector<std::string>& files() const { return files_; }
  const std::vector<std::string>& lines() const { return lines_; }
  bool resumed() const { return resuming_; }
  std::size_t summary_writes() const { return summary_writes_; }

 private:
  void make_items();
  void say(const std::string& line) const;
  std::string head() const;
  // summary.json's head: test, specimen, system, macro law, work (prepare).
  void summary_head();
  // The --resume check and the items finished before (resume.cpp).
  void read_resumed_items();
  // Rebuilds summary.json, results.csv (and ensemble.csv) from the items finished so far
  // (tables.cpp).
  void flush(const std::string& status);
  // summary.json's content (j_) from the items finished so far, not written.
  void rebuild_summary(const std::string& status);
  // flush("running") when SimulateOptions::summary_every_s of wall time have passed since the last.
  void flush_running_due();
  // prepare(): the refusal / --overwrite of a previous run, the stale files of a resumed one and a
  // fresh run's old checkpoints.
  void claim_out_dir();
  ResultsTable results_table() const;    // tables.cpp
  EnsembleTable ensemble_table() const;  // tables.cpp
  // finish(): the VTK views of the steady state at the last frequency (first seed and
  // temperature), the plot, the identity headline.
  void write_vtk();
  void write_plot();
  void identity_headline();
  void mscr_headline();
  // work(): the entries of a dynamic point and of a creep / relaxation run (item.cpp).
  json dynamic_entries(const WorkItem& w, const CaseSystem& S, CheckpointPolicy& pol, json& r);
  // The [integrator] accuracy target as the mass-scale choice takes it (mass_scale = "auto").
  MassScaleOptions mass_scale_options(bool history) const;
  // rtol = "auto" on a cvode run: every entry reports the rtol it used.
  bool rtol_auto() const {
    return sc_.integrator.kind == IntegratorKind::cvode && sc_.integrator.rtol_auto;
  }
  json history_entries(const WorkItem& w, const CaseSystem& S, CheckpointPolicy& pol, json& r);
  // mass_scale = "auto" for a history read from t1_s on (creep, relaxation, mscr): the choice and
  // a system with it in `scaled` (item.cpp).
  std::optional<MassScaleChoice> history_mass_scale(const CaseSystem& S, double t1_s,
                                                    std::unique_ptr<DemSystem>& scaled) const;
  // An mscr run: one entry (R and Jnr per stress, the cycles, the macroscopic law's ramped and
  // ideal predictions); the strain-time curve goes into r["mscr_curve"] (item.cpp).
  json mscr_entries(const WorkItem& w, const CaseSystem& S, CheckpointPolicy& pol, json& r);
  // mscr: results.csv (per stress), mscr_cycles.csv, mscr_curve.csv from the finished items, and
  // the curve's plot (tables.cpp, study.cpp).
  MscrTables mscr_tables() const;
  void write_tables();
  void write_mscr_plot();
  void point_progress(const WorkItem& w, CheckpointPolicy& pol) const;

  const Scenario& sc_;
  const SimulateOptions& opt_;
  std::string opt_dir_, label_;
  const ProcessWorld& world_;
  bool root_ = true;
  bool ensemble_ = false, multi_T_ = false, dynamic_ = false, time_domain_ = false, axial_ = false;
  bool mscr_ = false;
  bool delta_scales_ = false;
  double delta_ = 1.0;
  std::string mod_;
  std::vector<unsigned> seeds_;
  std::vector<std::optional<double>> temps_;
  std::vector<WorkItem> items_;
  std::unique_ptr<CaseSystems> systems_;
  const CaseSystem* first_ = nullptr;
  std::vector<MaterialAtTemperature> macros_;  // per temperature
  std::vector<std::string> warnings_;          // distinct warnings of macros_, in order
  std::vector<IntegratorFactory> factories_;   // per temperature (creep: its tolerance scale)
  DynamicTestOptions dyn_;
  std::filesystem::path dir_, items_dir_, ck_dir_;
  std::string summary_path_, csv_path_, ens_path_;
  std::string cycles_path_, curve_path_;  // mscr
  json inputs_;
  std::vector<std::optional<json>> results_;  // by item index
  bool resuming_ = false;
  json j_;
  std::vector<std::string> files_, lines_;
  std::chrono::steady_clock::time_point t_start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point t_flush_ = t_start_;
  std::size_t summary_writes_ = 0;
};

}  // namespace vedem::simulate_command
