// A simulate study's tables: results.csv and the ensemble statistics from the finished items, and
// the summary.json they are rewritten with (study.hpp).
#include <algorithm>
#include <cmath>

#include "commands/simulate/study.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/run/integrator_json.hpp"

namespace vedem::simulate_command {

namespace {

Spread spread_of(const std::vector<double>& v) {
  const double n = static_cast<double>(v.size());
  double mean = 0.0, lo = v.front(), hi = v.front();
  for (double x : v) {
    mean += x / n;
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  const double sd = v.size() > 1 ? std::sqrt(ss / (n - 1.0)) : 0.0;
  return {mean, sd, lo, hi};
}

DynamicEntry dynamic_entry(const json& e, const std::string& mod) {
  DynamicEntry d;
  d.freq_Hz = e["freq_Hz"];
  d.modulus_Pa = e[mod];
  d.phase_deg = e["phase_deg"];
  d.macro_modulus_Pa = e["macro_" + mod];
  d.macro_phase_deg = e["macro_phase_deg"];
  d.ratio_to_macro = e["ratio_to_macro"];
  d.phase_minus_macro_deg = e["phase_minus_macro_deg"];
  d.integrator = e["integrator"].get<std::string>();
  d.steps = e["steps"].get<long>();
  d.wall_s = e["wall_s"];
  d.steady = e.value("steady", true);
  return d;
}

HistoryEntry history_entry(const json& e, bool creep) {
  HistoryEntry h;
  h.t_s = e["t_s"];
  h.value = e[creep ? "J_1_Pa" : "G_Pa"];
  h.macro_value = e[creep ? "macro_J_1_Pa" : "macro_G_Pa"];
  h.ratio_to_macro = e["ratio_to_macro"];
  h.strain = e["strain"];
  h.stress_Pa = e["stress_Pa"];
  return h;
}

}  // namespace

ResultsTable Study::results_table() const {
  ResultsTable t;
  const bool creep = sc_.test.kind == TestKind::creep;
  t.kind = dynamic_ ? TableKind::dynamic : (creep ? TableKind::creep : TableKind::relaxation);
  t.modulus_key = mod_;
  t.seed_column = ensemble_;
  t.temp_column = multi_T_;
  for (std::size_t i = 0; i < items_.size(); ++i) {
    if (!results_[i] || (*results_[i])["status"] != "ok") continue;
    for (const json& e : (*results_[i])["entries"]) {
      ResultRow row;
      row.seed = items_[i].seed;
      if (multi_T_) row.temp_C = *items_[i].temp_C;
      if (dynamic_)
        row.point = dynamic_entry(e, mod_);
      else
        row.history = history_entry(e, creep);
      t.rows.push_back(row);
    }
  }
  return t;
}

// Per temperature and frequency (or output time): the spread over the specimens that finished it.
EnsembleTable Study::ensemble_table() const {
  EnsembleTable t;
  t.dynamic = dynamic_;
  t.temp_column = multi_T_;
  t.delta_scales = delta_scales_;
  t.delta = delta_;
  t.value_key = dynamic_ ? mod_ : (sc_.test.kind == TestKind::creep ? "J_1_Pa" : "G_Pa");
  const std::size_t npos = dynamic_ ? sc_.test.freq_Hz.size() : sc_.test.output_times_s.size();
  for (std::size_t tk = 0; tk < temps_.size(); ++tk)
    for (std::size_t q = 0; q < npos; ++q) {
      std::vector<double> val, phase, dl;
      EnsembleRow row;
      for (std::size_t i = 0; i < items_.size(); ++i) {
        if (items_[i].temp_k != tk || !results_[i] || (*results_[i])["status"] != "ok") continue;
        const json& es = (*results_[i])["entries"];
        const json* e = nullptr;
        if (dynamic_ && items_[i].freq_k == static_cast<long>(q)) e = &es[0];
        if (!dynamic_ && q < es.size()) e = &es[q];
        if (!e) continue;
        val.push_back((*e)[t.value_key]);
        if (dynamic_) phase.push_back((*e)["phase_deg"]);
        dl.push_back(delta_ / (*e)["ratio_to_macro"].get<double>());
        row.seeds.push_back(items_[i].seed);
      }
      if (val.empty()) continue;
      row.x = dynamic_ ? sc_.test.freq_Hz[q] : sc_.test.output_times_s[q];
      if (multi_T_) row.temp_C = *temps_[tk];
      row.value = spread_of(val);
      if (dynamic_) row.phase_deg = spread_of(phase);
      if (dynamic_ && delta_scales_) row.delta_for_macro = spread_of(dl);
      t.rows.push_back(row);
    }
  return t;
}

MscrTables Study::mscr_tables() const {
  MscrTables t;
  t.temp_column = multi_T_;
  for (std::size_t i = 0; i < items_.size(); ++i) {
    if (!results_[i] || (*results_[i])["status"] != "ok") continue;
    const json& r = *results_[i];
    const json& e = r["entries"][0];
    MscrItemTables it;
    if (multi_T_) it.temp_C = *items_[i].temp_C;
    for (const json& p : e["per_stress"])
      it.stresses.push_back({p["stress_Pa"], p["R_fraction"], p["Jnr_1_kPa"],
                             p["macro_ramped_R_fraction"], p["macro_ramped_Jnr_1_kPa"],
                             p["Jnr_ratio_to_macro_ramped"]});
    for (const json& c : e["cycles"])
      it.cycles.push_back({c["cycle"].get<int>(), c["stress_Pa"], c["conditioning"].get<bool>(),
                           c["e0"], c["ec"], c["er"], c["R_fraction"], c["Jnr_1_kPa"],
                           c["macro_ramped_e0"], c["macro_ramped_ec"], c["macro_ramped_er"]});
    const json& cv = r["mscr_curve"];
    for (std::size_t k = 0; k < cv["t_s"].size(); ++k)
      it.curve.push_back(
          {cv["t_s"][k], cv["strain"][k], cv["stress_Pa"][k], cv["macro_ramped_strain"][k]});
    t.items.push_back(std::move(it));
  }
  return t;
}

void Study::write_tables() {
  if (!mscr_) {
    io::write_file_atomic(csv_path_, results_csv(results_table()));
    return;
  }
  const MscrTables t = mscr_tables();
  io::write_file_atomic(csv_path_, mscr_results_csv(t));
  io::write_file_atomic(cycles_path_, mscr_cycles_csv(t));
  io::write_file_atomic(curve_path_, mscr_curve_csv(t));
}

void Study::flush(const std::string& status) {
  rebuild_summary(status);
  write_tables();
  write_json_file(summary_path_, j_);
  ++summary_writes_;
  t_flush_ = std::chrono::steady_clock::now();
}

void Study::rebuild_summary(const std::string& status) {
  j_["status"] = status;
  j_["results"] = json::array();
  json failed = json::array();
  IntegratorSummary total;
  std::size_t done = 0;
  for (std::size_t i = 0; i < items_.size(); ++i) {
    if (!results_[i]) continue;
    const json& r = *results_[i];
    if (r["status"] != "ok") {
      failed.push_back({{"id", items_[i].id}, {"inputs", r["inputs"]}, {"error", r["error"]}});
      continue;
    }
    ++done;
    if (time_domain_ && r.contains("counters"))
      add_integrator_counters(total, integrator_summary_from_json(r["counters"]));
    for (const json& e : r["entries"]) j_["results"].push_back(e);
  }
  j_["work"]["finished"] = done;
  j_["failed_items"] = failed;
  j_["integrator_totals"] = time_domain_ ? integrator_summary_to_json(total)
                                         : json({{"integrator", "frequency"}, {"steps", 0}});
  if (ensemble_) {
    const EnsembleTable ens = ensemble_table();
    j_["ensemble"] = ensemble_json(ens);
    io::write_file_atomic(ens_path_, ensemble_csv(ens));
  }
  j_["wall_s"] = seconds_since(t_start_);
  // every file the run wrote: what --overwrite removes (run/output_dir.hpp)
  json files = files_;
  for (std::size_t i = 0; i < items_.size(); ++i) {
    if (results_[i]) {
      files.push_back((items_dir_ / (items_[i].id + ".json")).string());
    } else if (time_domain_) {
      const std::filesystem::path ck = ck_dir_ / (items_[i].id + ".ckpt");
      std::error_code ec;
      if (std::filesystem::exists(ck, ec)) files.push_back(ck.string());
    }
  }
  j_["files"] = files;
}

}  // namespace vedem::simulate_command
