// run_simulation: `vedem simulate` as a library function (simulate.hpp).
#include "vedem/commands/simulate.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>

#include "vedem/core/format.hpp"
#include "vedem/core/error.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/experiment/steady_state.hpp"
#include "vedem/integrate/cvode_integrator.hpp"
#include "vedem/integrate/explicit_integrator.hpp"
#include "vedem/integrate/frequency_solver.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/io/csv.hpp"
#include "vedem/rheology/prony.hpp"
#include "vedem/scenario/build.hpp"
#include "vedem/run/checkpoint.hpp"
#include "vedem/scenario/material_at.hpp"
#include "vedem/run/plot.hpp"
#include "vedem/core/version.hpp"
#include "vedem/run/work_queue.hpp"
#include "vedem/specimen/specimen_stats.hpp"
#include "vedem/run/integrator_json.hpp"
#include "vedem/run/integrator_factory.hpp"

namespace vedem {

namespace {

using json = nlohmann::json;
using cplx = std::complex<double>;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// CPU time of the calling thread [s] (an item's cost without the other jobs on the machine;
// threads a library starts for itself are not counted).
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string particles_vtk(const Specimen& sp, const std::vector<Vec3>& u, const std::vector<std::array<double, 6>>& sig,
                          const std::string& title) {
  std::ostringstream o;
  o.precision(9);
  const std::size_t n = sp.particles.size();
  o << "# vtk DataFile Version 3.0\n" << title << "\nASCII\nDATASET POLYDATA\nPOINTS " << n << " double\n";
  for (const auto& p : sp.particles) o << p.x_m[0] << ' ' << p.x_m[1] << ' ' << p.x_m[2] << '\n';
  o << "VERTICES " << n << ' ' << 2 * n << '\n';
  for (std::size_t i = 0; i < n; ++i) o << "1 " << i << '\n';
  o << "POINT_DATA " << n << "\nSCALARS phase int 1\nLOOKUP_TABLE default\n";
  for (const auto& p : sp.particles) o << p.phase << '\n';
  o << "SCALARS radius_m double 1\nLOOKUP_TABLE default\n";
  for (const auto& p : sp.particles) o << p.radius_m << '\n';
  o << "VECTORS displacement_m double\n";
  for (const auto& d : u) o << d[0] << ' ' << d[1] << ' ' << d[2] << '\n';
  o << "TENSORS stress_Pa double\n";  // {xx, yy, zz, xy, xz, yz} as a symmetric 3x3
  for (const auto& s : sig)
    o << s[0] << ' ' << s[3] << ' ' << s[4] << '\n'
      << s[3] << ' ' << s[1] << ' ' << s[5] << '\n'
      << s[4] << ' ' << s[5] << ' ' << s[2] << "\n\n";
  return o.str();
}


// The contacts as VTK lines: each bond joins its two particle centres, each plate or wall contact
// joins its particle to the contact point. Cell data: the force f the contact resists with
// (DemSystem::contact_force, from the relative displacement of j with respect to i) in the global
// frame [N], and its normal component [N], positive when the bond is stretched.
std::string contacts_vtk(const Specimen& sp, const DemSystem& sys, const double* y, double s0, const std::string& title) {
  std::ostringstream o;
  o.precision(9);
  const auto& contacts = sys.contacts();
  const std::size_t np = sp.particles.size(), nc = contacts.size();
  std::size_t nwall = 0;
  for (const auto& c : contacts) nwall += c.j < 0 ? 1 : 0;
  o << "# vtk DataFile Version 3.0\n" << title << "\nASCII\nDATASET POLYDATA\nPOINTS " << np + nwall << " double\n";
  for (const auto& p : sp.particles) o << p.x_m[0] << ' ' << p.x_m[1] << ' ' << p.x_m[2] << '\n';
  for (const auto& c : contacts)
    if (c.j < 0) o << c.point[0] << ' ' << c.point[1] << ' ' << c.point[2] << '\n';
  o << "LINES " << nc << ' ' << 3 * nc << '\n';
  std::size_t w = np;
  for (const auto& c : contacts) o << "2 " << c.i << ' ' << (c.j < 0 ? w++ : static_cast<std::size_t>(c.j)) << '\n';
  o << "CELL_DATA " << nc << "\nSCALARS wall int 1\nLOOKUP_TABLE default\n";
  for (const auto& c : contacts) o << (c.j < 0 ? 1 : 0) << '\n';
  std::vector<std::array<double, 3>> f(nc);
  for (std::size_t k = 0; k < nc; ++k) f[k] = sys.contact_force(static_cast<int>(k), y, s0);
  o << "SCALARS normal_force_N double 1\nLOOKUP_TABLE default\n";
  for (const auto& fk : f) o << fk[0] << '\n';
  o << "VECTORS force_N double\n";  // local (n, t1, t2) components to the global frame
  for (std::size_t k = 0; k < nc; ++k) {
    const auto& fr = contacts[k].frame;
    for (int a = 0; a < 3; ++a) o << (a ? " " : "") << f[k][0] * fr[0][a] + f[k][1] * fr[1][a] + f[k][2] * fr[2][a];
    o << '\n';
  }
  return o.str();
}

// The specimens (one per seed) and DEM systems (one per seed and temperature: the bond laws are
// the law at the test temperature) of one scenario, each built on first use by whichever thread
// needs it.
struct CaseSystem {
  const BuiltSpecimen* built = nullptr;
  BondMaterials materials;
  std::unique_ptr<DemSystem> sys;
  double system_s = 0.0;
};

class CaseSystems {
 public:
  CaseSystems(const Scenario& sc, std::vector<unsigned> seeds, std::vector<std::optional<double>> temps)
      : sc_(sc),
        seeds_(std::move(seeds)),
        temps_(std::move(temps)),
        spec_flags_(seeds_.size()),
        specimens_(seeds_.size()),
        sys_flags_(seeds_.size() * temps_.size()),
        systems_(seeds_.size() * temps_.size()) {}
  const CaseSystem& get(std::size_t seed_k, std::size_t temp_k) {
    const std::size_t k = seed_k * temps_.size() + temp_k;
    std::call_once(sys_flags_[k], [&] {
      const Scenario s = case_scenario(seed_k, temp_k);
      auto b = std::make_unique<CaseSystem>();
      b->built = &specimen(seed_k);
      b->materials = make_bond_materials(s, b->built->specimen);
      const auto t = std::chrono::steady_clock::now();
      b->sys = std::make_unique<DemSystem>(b->built->specimen, b->materials, make_system_options(s));
      b->system_s = seconds_since(t);
      if (b->sys->free_particles() == 0)
        throw Error(sc_.source + ": [specimen] every particle touches a plate (no free particle): the test needs a "
                    "specimen at least three particle layers high");
      systems_[k] = std::move(b);
    });
    return *systems_[k];
  }

 private:
  Scenario case_scenario(std::size_t seed_k, std::size_t temp_k) const {
    Scenario s = sc_;
    if (!sc_.specimen.seeds.empty()) s.specimen.random.seed = seeds_[seed_k];
    if (!sc_.test.temperatures_C.empty()) s.test.temp_C = temps_[temp_k];
    return s;
  }
  const BuiltSpecimen& specimen(std::size_t seed_k) {
    std::call_once(spec_flags_[seed_k], [&] {
      specimens_[seed_k] = std::make_unique<BuiltSpecimen>(build_specimen(case_scenario(seed_k, 0)));
    });
    return *specimens_[seed_k];
  }

  const Scenario& sc_;
  std::vector<unsigned> seeds_;
  std::vector<std::optional<double>> temps_;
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

// A temperature in an item id: "T30C", "T22p5C", "Tm10C" (exact: distinct temperatures, distinct ids).
std::string temp_tag(double T) {
  std::string s = format_value(T);
  for (char& c : s) {
    if (c == '.') c = 'p';
    if (c == '-') c = 'm';
    if (c == '+') c = 'p';
  }
  return "T" + s + "C";
}

json temp_json(const std::optional<double>& T) { return T ? json(*T) : json(nullptr); }
std::string temp_text(const std::optional<double>& T) { return T ? format_significant(*T, 4) + " C" : "Tref"; }

// The first key path where a and b differ ("" when equal), for the --resume check.
std::string first_difference(const json& a, const json& b, const std::string& path) {
  if (a.is_number() && b.is_number()) return a == b ? "" : path;  // 5 read back as unsigned equals int 5
  if (a.type() != b.type()) return path;
  if (a.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (!b.contains(it.key())) return path + (path.empty() ? "" : ".") + it.key();
      const std::string d = first_difference(it.value(), b[it.key()], path + (path.empty() ? "" : ".") + it.key());
      if (!d.empty()) return d;
    }
    for (auto it = b.begin(); it != b.end(); ++it)
      if (!a.contains(it.key())) return path + (path.empty() ? "" : ".") + it.key();
    return "";
  }
  if (a.is_array()) {
    if (a.size() != b.size()) return path;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string d = first_difference(a[i], b[i], path + "[" + std::to_string(i) + "]");
      if (!d.empty()) return d;
    }
    return "";
  }
  return a == b ? "" : path;
}

json at_path(const json& j, const std::string& path) {
  // path as first_difference writes it: keys joined by '.', array indices in brackets.
  const json* cur = &j;
  std::size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '.') { ++i; continue; }
    if (path[i] == '[') {
      const std::size_t e = path.find(']', i);
      const std::size_t k = std::stoul(path.substr(i + 1, e - i - 1));
      if (!cur->is_array() || k >= cur->size()) return json("(absent)");
      cur = &(*cur)[k];
      i = e + 1;
      continue;
    }
    std::size_t e = path.find_first_of(".[", i);
    if (e == std::string::npos) e = path.size();
    const std::string key = path.substr(i, e - i);
    if (!cur->is_object() || !cur->contains(key)) return json("(absent)");
    cur = &(*cur)[key];
    i = e;
  }
  return *cur;
}

json stats_json(const std::vector<double>& v) {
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
  return {{"mean", mean}, {"std", sd}, {"min", lo}, {"max", hi}};
}

// Progress lines come from the dispatching thread and from compute threads (inside a point).
std::mutex& line_mutex() {
  static std::mutex m;
  return m;
}

// One scenario of a run: its work items (seeds x temperatures x frequencies, or one creep /
// relaxation run per seed and temperature) and, on rank 0, its outputs in its own directory.
class Study {
 public:
  // label: "" for a single scenario, its stem in a batch (prefixes its progress lines).
  Study(const Scenario& sc, std::string out_dir, std::string label, const SimulateOptions& opt);

  // Rank 0: the --resume check, the directories and the first summary.json. Throws vedem::Error.
  void prepare();
  // Any rank and thread: one item, its result as JSON text.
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

 private:
  void say(const std::string& line) const {
    if (!opt_.progress || !root_) return;
    std::lock_guard<std::mutex> g(line_mutex());
    opt_.progress(line);
  }
  std::string head() const { return label_.empty() ? "vedem simulate: " : "vedem simulate [" + label_ + "]: "; }
  void flush(const std::string& status);

  const Scenario& sc_;
  const SimulateOptions& opt_;
  std::string opt_dir_, label_;
  const ProcessWorld& world_;
  bool root_ = true;
  bool ensemble_ = false, multi_T_ = false, dynamic_ = false, time_domain_ = false, axial_ = false;
  bool delta_scales_ = false;
  double delta_ = 1.0;
  std::string mod_;
  std::vector<unsigned> seeds_;
  std::vector<std::optional<double>> temps_;
  std::vector<WorkItem> items_;
  std::unique_ptr<CaseSystems> systems_;
  const CaseSystem* first_ = nullptr;
  std::vector<MaterialAtTemperature> macros_;  // per temperature
  std::vector<IntegratorFactory> factories_;   // per temperature (creep: its tolerance scale)
  DynamicTestOptions dyn_;
  std::filesystem::path dir_, items_dir_, ck_dir_;
  std::string summary_path_, csv_path_, ens_path_;
  json inputs_;
  std::vector<std::optional<json>> results_;  // by item index
  bool resuming_ = false;
  json j_;
  std::vector<std::string> files_, lines_;
  std::chrono::steady_clock::time_point t_start_ = std::chrono::steady_clock::now();
};

Study::Study(const Scenario& sc, std::string out_dir, std::string label, const SimulateOptions& opt)
    : sc_(sc), opt_(opt), opt_dir_(std::move(out_dir)), label_(std::move(label)), world_(process_world()) {
  root_ = world_.rank == 0;
  if (!sc.material.law.normal.data)
    throw Error(sc.source + ": [material] file \"" + sc.material.law.normal.file + "\" was not loaded");
  ensemble_ = !sc.specimen.seeds.empty();
  seeds_ = ensemble_ ? sc.specimen.seeds : std::vector<unsigned>{sc.specimen.random.seed};
  multi_T_ = !sc.test.temperatures_C.empty();
  if (multi_T_)
    for (double T : sc.test.temperatures_C) temps_.emplace_back(T);
  else
    temps_.push_back(sc.test.temp_C);
  dynamic_ = sc.test.kind == TestKind::dsr || sc.test.kind == TestKind::uniaxial;

  // ---- the work items: seed, then temperature, then frequency (the order of the results)
  for (std::size_t k = 0; k < seeds_.size(); ++k)
    for (std::size_t tk = 0; tk < temps_.size(); ++tk) {
      const std::string prefix = (ensemble_ ? "seed" + std::to_string(seeds_[k]) + "_" : std::string()) +
                                 (multi_T_ ? temp_tag(*temps_[tk]) + "_" : std::string());
      const long nf = dynamic_ ? static_cast<long>(sc.test.freq_Hz.size()) : 1;
      for (long i = 0; i < nf; ++i) {
        WorkItem w;
        w.seed_k = k;
        w.temp_k = tk;
        w.seed = seeds_[k];
        w.temp_C = temps_[tk];
        w.inputs = {{"test", test_kind_name(sc.test.kind)}};
        if (ensemble_) w.inputs["seed"] = seeds_[k];
        if (multi_T_) w.inputs["temp_C"] = *temps_[tk];
        if (dynamic_) {
          char b[32];
          std::snprintf(b, sizeof b, "f%03ld", i);
          w.freq_k = i;
          w.freq_Hz = sc.test.freq_Hz[static_cast<std::size_t>(i)];
          w.id = prefix + b;
          w.inputs["freq_Hz"] = w.freq_Hz;
        } else {
          w.id = prefix + test_kind_name(sc.test.kind);
        }
        w.inputs["id"] = w.id;
        items_.push_back(w);
      }
    }

  // ---- build (input errors surface here, before anything is written); rank 0 needs the first
  // case's system for the summary, the others build a case's system when they get its first item.
  systems_ = std::make_unique<CaseSystems>(sc, seeds_, temps_);
  if (root_) first_ = &systems_->get(0, 0);
  for (const auto& T : temps_)
    macros_.push_back(material_at_temperature(*sc.material.law.normal.data, T,
                                              multi_T_ ? "[test] temperatures_C" : "[test] temp_C"));
  time_domain_ = sc.integrator.kind != IntegratorKind::frequency;
  axial_ = sc.test.kind == TestKind::uniaxial || (!dynamic_ && sc.test.mode == PlateMode::axial);
  mod_ = axial_ ? "Estar_Pa" : "Gstar_Pa";
  // The strain that sets the tolerance scales: the test's amplitude, or for creep the macroscopic
  // creep strain at the end of the run (the DEM's differs from it by the factor delta absorbs).
  if (time_domain_)
    for (const auto& macro : macros_) {
      const double strain_scale = sc.test.kind == TestKind::creep
                                      ? *sc.test.stress_Pa * macro.model.creep_compliance(*sc.test.duration_s)
                                      : sc.test.strain;
      factories_.push_back(integrator_factory(sc.integrator, strain_scale));
    }
  dyn_.strain = sc.test.strain;
  dyn_.ramp_cycles = sc.test.ramp_cycles;
  dyn_.steady_cycles = sc.test.cycles;
  dyn_.fit_cycles = std::max(1, std::min(2, sc.test.cycles - 1));
  dyn_.samples_per_cycle = sc.test.samples_per_cycle;
  if (dynamic_ && time_domain_) dyn_.validate();
  delta_scales_ = sc.material.pairs.empty() && sc.plates.contact == PlateBonding::rigid;
  delta_ = sc.material.law.delta;

  dir_ = std::filesystem::path(opt_dir_);
  items_dir_ = dir_ / "items";
  ck_dir_ = dir_ / "checkpoints";
  summary_path_ = (dir_ / "summary.json").string();
  csv_path_ = (dir_ / "results.csv").string();
  ens_path_ = (dir_ / "ensemble.csv").string();
  inputs_ = scenario_to_json(sc);
  results_.resize(items_.size());
}

std::size_t Study::finished_count() const {
  std::size_t n = 0;
  for (const auto& r : results_) n += r ? 1 : 0;
  return n;
}

void Study::prepare() {
  if (!root_) return;
  // ---- resume: the same scenario, and the items it finished
  if (opt_.resume && std::filesystem::exists(summary_path_)) {
    json old;
    try {
      old = json::parse(io::read_text_file(summary_path_));
    } catch (const json::exception& e) {
      throw Error("--resume: " + summary_path_ + " is not valid JSON (" + e.what() + ")");
    }
    if (!old.contains("inputs"))
      throw Error("--resume: " + summary_path_ + " has no \"inputs\"; not a vedem simulate run");
    json a = old["inputs"], b = inputs_;
    a.erase("source");
    b.erase("source");
    const std::string d = first_difference(a, b, "");
    if (!d.empty())
      throw Error("--resume: the scenario differs from the one " + summary_path_ + " was written for: " + d + " was " +
                  at_path(a, d).dump() + ", now " + at_path(b, d).dump() +
                  "; run without --resume (a fresh run) or with another --out");
    resuming_ = true;
    for (std::size_t i = 0; i < items_.size(); ++i) {
      const std::filesystem::path f = items_dir_ / (items_[i].id + ".json");
      if (!std::filesystem::exists(f)) continue;
      json r;
      try {
        r = json::parse(io::read_text_file(f.string()));
      } catch (const json::exception& e) {
        throw Error("--resume: " + f.string() + " is not valid JSON (" + e.what() + ")");
      }
      if (r.value("status", "") == "ok" && r.value("inputs", json()) == items_[i].inputs) results_[i] = r;
    }
  }

  // ---- outputs
  std::error_code ec;
  std::filesystem::create_directories(opt_dir_, ec);
  if (ec) throw Error("--out = \"" + opt_dir_ + "\": cannot create the directory: " + ec.message());
  if (!resuming_) {
    std::filesystem::remove_all(items_dir_, ec);
    std::filesystem::remove_all(ck_dir_, ec);
  }
  std::filesystem::create_directories(items_dir_, ec);
  if (!ec) std::filesystem::create_directories(ck_dir_, ec);
  if (ec) throw Error("--out = \"" + opt_dir_ + "\": cannot create items/ or checkpoints/: " + ec.message());
  files_ = {summary_path_, csv_path_};
  if (ensemble_) files_.push_back(ens_path_);
  const DemSystem& sys = *first_->sys;
  const Specimen& sp = first_->built->specimen;
  const SpecimenStats st = specimen_stats(sp);
  j_["vedem_version"] = kVersion;
  j_["command"] = "simulate";
  j_["status"] = "running";
  j_["inputs"] = inputs_;
  j_["test"] = {{"kind", test_kind_name(sc_.test.kind)},
                {"mode", plate_mode_name(sys.options().mode)},
                {"temp_C", multi_T_ ? json(nullptr) : temp_json(macros_[0].T_C)},
                {"integrator", integrator_kind_name(sc_.integrator.kind)},
                {"inertia", sc_.integrator.inertia}};
  if (multi_T_) j_["test"]["temperatures_C"] = sc_.test.temperatures_C;
  j_["specimen"] = {{"kind", sp.kind},
                    {"particles", st.particles},
                    {"bonds", st.bonds},
                    {"bonds_per_particle", st.bonds_per_particle},
                    {"build_wall_s", first_->built->wall_s}};
  if (ensemble_) j_["specimen"]["seed"] = seeds_.front();
  const SystemLayout& L = sys.layout();
  j_["system"] = {{"free_particles", L.free_particles},
                  {"active_contacts", L.active_contacts},
                  {"wall_contacts", L.wall_contacts},
                  {"state_size", L.state},
                  {"state_split", {{"positions", L.dof}, {"velocities", L.dof}, {"internal_variables", L.internal}}},
                  {"jacobian_nnz", sys.jacobian_assembled() ? nlohmann::json(sys.jacobian().nnz())
                                                            : nlohmann::json("not assembled (not needed by the solver)")},
                  {"assembly_wall_s", first_->system_s},
                  {"modulus_factor", modulus_factor(sys)}};
  if (multi_T_) {
    json per = json::array();
    for (const auto& m : macros_)
      per.push_back({{"temp_C", temp_json(m.T_C)}, {"model", gk_model_to_json(m.model)}, {"aT", m.aT}, {"bT", m.bT}});
    j_["macro_model"] = {{"what", "the [material] law at each test temperature (time-temperature shifted)"},
                         {"temperatures", per}};
  } else {
    j_["macro_model"] = {{"what", "the [material] law at the test temperature (time-temperature shifted)"},
                         {"model", gk_model_to_json(macros_[0].model)},
                         {"aT", macros_[0].aT},
                         {"bT", macros_[0].bT}};
  }
  j_["work"] = {{"items", items_.size()},
                {"ranks", world_.size},
                {"threads", opt_.threads},
                {"mpi_built", mpi_built()},
                {"resumed", resuming_}};
  say(head() + std::to_string(st.particles) + " particles, " + std::to_string(L.active_contacts) + " contacts, state " +
      std::to_string(L.state) + ", system built in " + format_significant(first_->system_s, 4) + " s; " +
      test_kind_name(sc_.test.kind) + " with " + integrator_kind_name(sc_.integrator.kind) +
      (multi_T_ ? " at " + std::to_string(temps_.size()) + " temperatures" : std::string()) + "; " +
      std::to_string(items_.size()) + " items on " + std::to_string(world_.size) + " rank(s) x " +
      std::to_string(opt_.threads) + " thread(s)");
  flush("running");
}

// Rebuilds summary.json, results.csv (and ensemble.csv) from the items finished so far.
void Study::flush(const std::string& status) {
  j_["status"] = status;
  j_["results"] = json::array();
  json failed = json::array();
  IntegratorSummary total;
  std::ostringstream csv;
  const std::string lead = std::string(ensemble_ ? "seed," : "") + (multi_T_ ? "temp_C," : "");
  if (dynamic_)
    csv << lead << "freq_Hz," << mod_ << ",phase_deg,macro_" << mod_
        << ",macro_phase_deg,ratio_to_macro,phase_minus_macro_deg,integrator,steps,wall_s,steady\n";
  else if (sc_.test.kind == TestKind::creep)
    csv << lead << "t_s,J_1_Pa,macro_J_1_Pa,ratio_to_macro,strain,stress_Pa\n";
  else
    csv << lead << "t_s,G_Pa,macro_G_Pa,ratio_to_macro,strain,stress_Pa\n";
  std::size_t done = 0;
  for (std::size_t i = 0; i < items_.size(); ++i) {
    if (!results_[i]) continue;
    const json& r = *results_[i];
    if (r["status"] != "ok") {
      failed.push_back({{"id", items_[i].id}, {"inputs", r["inputs"]}, {"error", r["error"]}});
      continue;
    }
    ++done;
    if (time_domain_ && r.contains("counters")) {
      const json& c = r["counters"];
      const IntegratorSummary s = integrator_summary_from_json(c);
      add_integrator_counters(total, s);
    }
    const std::string sv = (ensemble_ ? std::to_string(items_[i].seed) + "," : std::string()) +
                           (multi_T_ ? io::csv_number(*items_[i].temp_C) + "," : std::string());
    for (const json& e : r["entries"]) {
      j_["results"].push_back(e);
      if (dynamic_) {
        csv << sv << io::csv_number(e["freq_Hz"]) << ',' << io::csv_number(e[mod_]) << ','
            << io::csv_number(e["phase_deg"]) << ',' << io::csv_number(e["macro_" + mod_]) << ','
            << io::csv_number(e["macro_phase_deg"]) << ',' << io::csv_number(e["ratio_to_macro"]) << ','
            << io::csv_number(e["phase_minus_macro_deg"]) << ',' << e["integrator"].get<std::string>() << ','
            << e["steps"].get<long>() << ',' << io::csv_number(e["wall_s"]) << ',' << (e.value("steady", true) ? 1 : 0)
            << '\n';
      } else {
        const bool creep = sc_.test.kind == TestKind::creep;
        csv << sv << io::csv_number(e["t_s"]) << ',' << io::csv_number(e[creep ? "J_1_Pa" : "G_Pa"]) << ','
            << io::csv_number(e[creep ? "macro_J_1_Pa" : "macro_G_Pa"]) << ',' << io::csv_number(e["ratio_to_macro"])
            << ',' << io::csv_number(e["strain"]) << ',' << io::csv_number(e["stress_Pa"]) << '\n';
      }
    }
  }
  j_["work"]["finished"] = done;
  j_["failed_items"] = failed;
  j_["integrator_totals"] = time_domain_ ? integrator_summary_to_json(total) : json({{"integrator", "frequency"}, {"steps", 0}});
  if (ensemble_) {
    // Per temperature and frequency (or output time): the spread over the specimens that finished it.
    std::ostringstream ec;
    json ens = json::array();
    const std::size_t npos = dynamic_ ? sc_.test.freq_Hz.size() : sc_.test.output_times_s.size();
    const std::string vkey = dynamic_ ? mod_ : (sc_.test.kind == TestKind::creep ? "J_1_Pa" : "G_Pa");
    const std::string tcol = multi_T_ ? "temp_C," : "";
    if (dynamic_)
      ec << tcol << "freq_Hz,specimens," << mod_ << "_mean," << mod_ << "_std," << mod_ << "_min," << mod_ << "_max,"
         << "phase_deg_mean,phase_deg_std,phase_deg_min,phase_deg_max"
         << (delta_scales_ ? ",delta_for_macro_mean,delta_for_macro_std,delta_for_macro_min,delta_for_macro_max" : "")
         << '\n';
    else
      ec << tcol << "t_s,specimens," << vkey << "_mean," << vkey << "_std," << vkey << "_min," << vkey << "_max\n";
    for (std::size_t tk = 0; tk < temps_.size(); ++tk)
      for (std::size_t q = 0; q < npos; ++q) {
        std::vector<double> val, phase, dl;
        std::vector<unsigned> used;
        for (std::size_t i = 0; i < items_.size(); ++i) {
          if (items_[i].temp_k != tk || !results_[i] || (*results_[i])["status"] != "ok") continue;
          const json& es = (*results_[i])["entries"];
          const json* e = nullptr;
          if (dynamic_ && items_[i].freq_k == static_cast<long>(q)) e = &es[0];
          if (!dynamic_ && q < es.size()) e = &es[q];
          if (!e) continue;
          val.push_back((*e)[vkey]);
          if (dynamic_) phase.push_back((*e)["phase_deg"]);
          dl.push_back(delta_ / (*e)["ratio_to_macro"].get<double>());
          used.push_back(items_[i].seed);
        }
        if (val.empty()) continue;
        const double x = dynamic_ ? sc_.test.freq_Hz[q] : sc_.test.output_times_s[q];
        json row{{dynamic_ ? "freq_Hz" : "t_s", x}, {"specimens", val.size()}, {"seeds", used}, {vkey, stats_json(val)}};
        if (multi_T_) row["temp_C"] = *temps_[tk];
        if (dynamic_) row["phase_deg"] = stats_json(phase);
        if (dynamic_ && delta_scales_) row["delta_for_macro"] = stats_json(dl);
        auto put = [&](const json& s) {
          ec << ',' << io::csv_number(s["mean"]) << ',' << io::csv_number(s["std"]) << ',' << io::csv_number(s["min"])
             << ',' << io::csv_number(s["max"]);
        };
        if (multi_T_) ec << io::csv_number(*temps_[tk]) << ',';
        ec << io::csv_number(x) << ',' << val.size();
        put(row[vkey]);
        if (dynamic_) put(row["phase_deg"]);
        if (dynamic_ && delta_scales_) put(row["delta_for_macro"]);
        ec << '\n';
        ens.push_back(row);
      }
    j_["ensemble"] = {{"what", "spread over the specimens (seeds): mean, std (n - 1 denominator; 0 for one), min, max" +
                                   std::string(dynamic_ && delta_scales_
                                                   ? "; delta_for_macro = delta x macro / DEM modulus (the delta "
                                                     "matching the macroscopic modulus: one law, rigid plates)"
                                                   : "")},
                      {"delta", delta_},
                      {"points", ens}};
    io::write_file_atomic(ens_path_, ec.str());
  }
  j_["wall_s"] = seconds_since(t_start_);
  j_["files"] = files_;
  io::write_file_atomic(csv_path_, csv.str());
  io::write_file_atomic(summary_path_, j_.dump(2) + "\n");
}

std::string Study::work(std::size_t idx) {
  const WorkItem& w = items_[idx];
  json r{{"id", w.id}, {"inputs", w.inputs}, {"rank", world_.rank}};
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = thread_cpu_s();
  const std::string ck_path = (ck_dir_ / (w.id + ".ckpt")).string();
  try {
    const CaseSystem& S = systems_->get(w.seed_k, w.temp_k);
    const DemSystem& sys = *S.sys;
    const MaterialAtTemperature& macro = macros_[w.temp_k];
    const IntegratorFactory no_factory;
    const IntegratorFactory& factory = time_domain_ ? factories_[w.temp_k] : no_factory;
    const SpecimenStats st = specimen_stats(S.built->specimen);
    r["specimen"] = {{"seed", w.seed}, {"particles", st.particles}, {"bonds", st.bonds}, {"state_size", sys.layout().state}};
    std::optional<CheckpointFile> ck;
    CheckpointPolicy pol;
    pol.every_s = sc_.run.checkpoint_every_s;
    if (std::filesystem::exists(ck_path)) {
      ck = read_checkpoint_file(ck_path);
      if (ck->item != w.id) throw Error("checkpoint " + ck_path + " belongs to item " + ck->item + ", not " + w.id);
      pol.resume = &ck->state;
      r["resumed_from_t_s"] = ck->state.t_s;
    }
    pol.save = [&](const TestCheckpoint& c) { write_checkpoint_file(ck_path, CheckpointFile{w.id, c}); };
    // This process's own request (a signal), or rank 0's (MPI: the signal went to rank 0 only).
    pol.stop_requested = [this] { return (opt_.stop_requested && opt_.stop_requested()) || stop_requested_by_root(); };
    if (opt_.progress) {
      // The progress line inside a long point, from whichever rank and thread runs it.
      pol.progress_every_s = opt_.point_progress_every_s;
      const std::string what =
          head() + (world_.size > 1 ? "rank " + std::to_string(world_.rank) + ", " : std::string()) + w.id + " (" +
          (dynamic_ ? format_significant(w.freq_Hz, 4) + " Hz" : std::string(test_kind_name(sc_.test.kind))) +
          (multi_T_ ? ", " + temp_text(w.temp_C) : std::string()) +
          (ensemble_ ? ", seed " + std::to_string(w.seed) : std::string()) + "): ";
      pol.progress = [this, what](const TestProgress& p) {
        std::lock_guard<std::mutex> g(line_mutex());
        opt_.progress(what + "simulated " + format_significant(p.t_s, 4) + " of " + format_significant(p.end_s, 4) +
                      " s, " + std::to_string(p.steps) + " steps, " + format_significant(p.wall_s, 3) + " s, about " +
                      format_significant(p.left_s, 3) + " s left in this point");
      };
    }
    json entries = json::array();
    if (dynamic_) {
      const double f = w.freq_Hz;
      const FrequencyPoint p = time_domain_ ? frequency_point_time(sys, f, dyn_, factory, pol)
                                            : frequency_point_exact(sys, f, sc_.integrator.inertia);
      const double om = omega_from_hz(f);
      const double mG = macro.model.modulus_abs_Pa(om), mphi = macro.model.phase_deg(om);
      json e{{"freq_Hz", f},
             {"temp_C", temp_json(macro.T_C)},
             {mod_, p.modulus_Pa},
             {"phase_deg", p.phase_deg},
             {"macro_" + mod_, mG},
             {"macro_phase_deg", mphi},
             {"ratio_to_macro", p.modulus_Pa / mG},
             {"phase_minus_macro_deg", p.phase_deg - mphi},
             {"integrator", p.integrator},
             {"steps", time_domain_ ? p.summary.steps : 0L},
             {"wall_s", p.wall_s}};
      if (ensemble_) e["seed"] = w.seed;
      if (delta_scales_) e["delta_for_macro"] = delta_ * mG / p.modulus_Pa;
      if (time_domain_) {
        e["counters"] = integrator_summary_to_json(p.summary);
        e["cycles_used"] = p.cycles_used;
        e["cycle_amplitude_change"] = p.cycle_amplitude_change;
        e["cycle_phase_change_deg"] = p.cycle_phase_change_deg;
        e["steady"] = p.steady;
        r["counters"] = integrator_summary_to_json(p.summary);
      }
      entries.push_back(e);
    } else {
      const bool creep = sc_.test.kind == TestKind::creep;
      IntegratorSummary s;
      std::vector<HistoryPoint> h;
      if (creep) {
        CreepOptions c;
        c.stress_Pa = *sc_.test.stress_Pa;
        c.output_times_s = sc_.test.output_times_s;
        h = creep_test(sys, c, factory, &s, pol);
      } else {
        RelaxationOptions rl;
        rl.strain = sc_.test.strain;
        rl.output_times_s = sc_.test.output_times_s;
        h = relaxation_test(sys, rl, factory, &s, pol);
      }
      const PronySeries prony = creep ? PronySeries{} : to_prony(macro.model);
      for (const auto& p : h) {
        const double m = creep ? macro.model.creep_compliance(p.t_s) : prony.relaxation_modulus_Pa(p.t_s);
        json e{{"t_s", p.t_s},
               {"temp_C", temp_json(macro.T_C)},
               {creep ? "J_1_Pa" : "G_Pa", p.value},
               {creep ? "macro_J_1_Pa" : "macro_G_Pa", m},
               {"ratio_to_macro", p.value / m},
               {"strain", p.strain},
               {"stress_Pa", p.stress_Pa},
               {"integrator", s.integrator},
               {"steps", s.steps},
               {"wall_s", s.wall_s}};
        if (ensemble_) e["seed"] = w.seed;
        entries.push_back(e);
      }
      r["counters"] = integrator_summary_to_json(s);
    }
    r["status"] = "ok";
    r["entries"] = entries;
    std::error_code ec;
    std::filesystem::remove(ck_path, ec);
  } catch (const TestStopped& e) {
    r["status"] = "stopped";
    r["error"] = e.what();
  } catch (const std::exception& e) {
    r["status"] = "failed";
    r["error"] = e.what();
  }
  r["wall_s"] = seconds_since(t0);
  r["cpu_s"] = thread_cpu_s() - cpu0;
  return r.dump();
}

bool Study::accept(std::size_t idx, const json& r, const std::string& time_left) {
  const WorkItem& w = items_[idx];
  const std::string status = r["status"];
  if (status == "stopped") return false;
  io::write_file_atomic((items_dir_ / (w.id + ".json")).string(), r.dump(2) + "\n");
  results_[idx] = r;
  flush("running");
  const std::string n = std::to_string(finished_count()) + "/" + std::to_string(items_.size());
  const std::string who = (ensemble_ ? "seed " + std::to_string(w.seed) + ", " : std::string()) +
                          (world_.size > 1 ? "rank " + std::to_string(r["rank"].get<int>()) + ", " : std::string());
  const std::string at_T = multi_T_ ? " at " + temp_text(w.temp_C) : std::string();
  if (status != "ok") {
    say(head() + "item " + n + " " + w.id + " FAILED (" + who + w.inputs.dump() + "): " + r["error"].get<std::string>());
    return true;
  }
  if (dynamic_) {
    const json& e = r["entries"][0];
    say(head() + "point " + n + ": " + who + format_significant(w.freq_Hz, 4) + " Hz" + at_T + ", |" +
        (axial_ ? "E" : "G") + "*| " + format_significant(e[mod_], 4) + " Pa (macro " +
        format_significant(e["macro_" + mod_], 4) + "), phase " + format_significant(e["phase_deg"], 4) + " deg (macro " +
        format_significant(e["macro_phase_deg"], 4) + "), " + e["integrator"].get<std::string>() + ", " +
        std::to_string(e["steps"].get<long>()) + " steps, " + format_significant(e["wall_s"], 4) + " s" +
        (e.value("steady", true) ? "" : " (NOT steady)") + time_left);
  } else {
    const json& es = r["entries"];
    say(head() + std::string(test_kind_name(sc_.test.kind)) + at_T + ", " + who + std::to_string(es.size()) +
        " output times to " + format_significant(es.empty() ? 0.0 : es.back()["t_s"].get<double>(), 4) + " s, " +
        std::to_string(r["counters"]["steps"].get<long>()) + " steps, " + format_significant(r["wall_s"], 4) + " s" +
        time_left);
  }
  return true;
}

void Study::finish() {
  const Specimen& sp = first_->built->specimen;
  const DemSystem& sys = *first_->sys;
  const SpecimenStats st = specimen_stats(sp);

  // ---- particles (VTK): the steady state at the last frequency, at peak plate motion (first
  // seed and temperature)
  if (sc_.output.vtk && dynamic_) {
    const double f = sc_.test.freq_Hz.back(), s0 = plate_amplitude(sys, sc_.test.strain);
    const SteadyStateSnapshot snap = steady_state_snapshot(sys, omega_from_hz(f), sc_.integrator.inertia, s0);
    const std::vector<double>& y = snap.y;
    const cplx R = snap.plate_stiffness;
    const double reaction = sys.plate_reaction(y.data(), s0);
    const double check = std::abs(reaction - R.real() * s0) / (std::abs(R) * s0);
    const std::string at = format_significant(f, 4) + " Hz" + (multi_T_ ? ", " + temp_text(temps_[0]) : std::string());
    const std::string vtk = (dir_ / "particles.vtk").string();
    io::write_file_atomic(vtk, particles_vtk(sp, sys.particle_displacement(y.data(), s0), sys.particle_stress(y.data(), s0),
                                             "vedem simulate: steady state at " + at + ", peak plate motion"));
    files_.push_back(vtk);
    const std::string cvtk = (dir_ / "contacts.vtk").string();
    io::write_file_atomic(cvtk, contacts_vtk(sp, sys, y.data(), s0,
                                             "vedem simulate: contact forces at " + at + ", peak plate motion"));
    files_.push_back(cvtk);
    j_["vtk"] = {{"file", vtk},
                 {"contacts_file", cvtk},
                 {"freq_Hz", f},
                 {"instant", "peak plate motion, s = s0 (steady state from the frequency-domain solution)"},
                 {"plate_amplitude", s0},
                 {"reaction_check_rel", check}};
    if (multi_T_) j_["vtk"]["temp_C"] = *temps_[0];
  } else if (sc_.output.vtk) {
    j_["vtk"] = "not written: the particle view is for dsr and uniaxial tests";
  }

  // ---- plot
  if (sc_.output.plots) {
    std::vector<PlotRequest> plots;
    // results.csv columns (an ensemble's first column is the seed, then the temperature with
    // several; the points are drawn per temperature).
    const int lead = (ensemble_ ? 1 : 0) + (multi_T_ ? 1 : 0);
    auto col = [&](int c) { return std::to_string(c + lead); };
    auto series = [&](int x, int y, const std::string& style, const std::string& title) {
      std::string out;
      for (std::size_t tk = 0; tk < temps_.size(); ++tk) {
        if (!out.empty()) out += ", ";
        if (!multi_T_) {
          out += "'results.csv' every ::1 using " + col(x) + ":" + col(y) + " " + style + " title '" + title + "'";
        } else {
          const std::string T = io::csv_number(*temps_[tk]);
          out += "'results.csv' every ::1 using " + col(x) + ":(column(" + std::to_string(lead) + ") == " + T +
                 " ? column(" + col(y) + ") : 1/0) " + style + " lc " + std::to_string(tk + 1) + " title '" + title +
                 " " + format_significant(*temps_[tk], 4) + " C'";
        }
      }
      return out;
    };
    if (dynamic_) {
      const std::string M = axial_ ? "|E*|" : "|G*|";
      plots.push_back({"results.png",
                       "set multiplot layout 2,1 title " +
                           gnuplot_quote(std::string("vedem simulate: ") + test_kind_name(sc_.test.kind) + ", " +
                                         integrator_kind_name(sc_.integrator.kind) + ", " +
                                         std::to_string(st.particles) + " particles") +
                           "\nset logscale xy\nset format x '10^{%T}'\nset format y '10^{%T}'\nset xlabel 'frequency "
                           "(Hz)'\nset ylabel '" +
                           M + " (Pa)'\nplot " + series(1, 2, "with linespoints pt 7 lw 2", "DEM") + ", " +
                           series(1, 4, "with linespoints pt 6 lw 1 dt 2", "macro law") +
                           "\nunset logscale y\nset format y '%g'\nset ylabel 'phase angle (deg)'\nplot " +
                           series(1, 3, "with linespoints pt 7 lw 2", "DEM") + ", " +
                           series(1, 5, "with linespoints pt 6 lw 1 dt 2", "macro law") + "\nunset multiplot"});
    } else {
      const bool creep = sc_.test.kind == TestKind::creep;
      plots.push_back({"results.png", std::string("set logscale xy\nset format x '10^{%T}'\nset xlabel 't (s)'\n") +
                                          "set ylabel '" + (creep ? "J(t) (1/Pa)" : "G(t) (Pa)") + "'\nplot " +
                                          series(1, 2, "with linespoints pt 7 lw 2", "DEM") + ", " +
                                          series(1, 3, "with lines dt 2 lw 1", "macro law")});
    }
    const PlotOutcome po = draw_plots(opt_dir_, "results_plot.gp", plots);
    for (const auto& f : po.files) files_.push_back(f);
    j_["plots"] = po.note;
    lines_.push_back("  " + po.note);
  }

  if (dynamic_ && !j_["results"].empty() && !ensemble_) {
    // The headline of the DEM identity: one DEM/macro modulus ratio, equal phases.
    double rmin = 0, rmax = 0, dmax = 0;
    for (std::size_t i = 0; i < j_["results"].size(); ++i) {
      const double r = j_["results"][i]["ratio_to_macro"].get<double>();
      const double dphi = std::abs(j_["results"][i]["phase_minus_macro_deg"].get<double>());
      rmin = i == 0 ? r : std::min(rmin, r);
      rmax = i == 0 ? r : std::max(rmax, r);
      dmax = std::max(dmax, dphi);
    }
    j_["identity"] = {{"ratio_to_macro_min", rmin}, {"ratio_to_macro_max", rmax}, {"max_abs_phase_minus_macro_deg", dmax}};
    lines_.push_back("  DEM / macro " + std::string(axial_ ? "|E*|" : "|G*|") + " ratio " + format_significant(rmin, 4) +
                     (rmax != rmin ? " to " + format_significant(rmax, 4) : std::string()) +
                     ", largest |phase - macro phase| " + format_significant(dmax, 4) + " deg");
  }
  const std::size_t nfailed = j_["failed_items"].size();
  flush(nfailed ? "complete: " + std::to_string(nfailed) + " of " + std::to_string(items_.size()) + " items failed"
                : "complete");
}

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
  auto freq = [&](std::size_t k) { return studies[flat[k].first]->items()[flat[k].second].freq_Hz; };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return freq(a) < freq(b); });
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
    if (r["status"] == "stopped") {  // an item stopped (its rank got the signal): stop the whole run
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
std::string batch_stem(const Scenario& sc) { return std::filesystem::path(sc.source).stem().string(); }

}  // namespace

SimulationRun run_simulation(const Scenario& sc, const SimulateOptions& opt) {
  if (opt.out_dir.empty()) throw Error("--out must name an output directory");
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
    const std::string what = "stopped on request: " + std::to_string(fin) + " of " + std::to_string(n) +
                             " items finished, checkpoints in " + (std::filesystem::path(opt.out_dir) / "checkpoints").string();
    study.stop(what);
    throw SimulationStopped("vedem simulate " + what + "; continue with --resume (same scenario and --out)");
  }
  study.finish();
  run.summary = study.summary();
  run.files = study.files();
  run.lines = study.lines();
  const json& failed = run.summary["failed_items"];
  if (!failed.empty()) {
    const json& f0 = failed[0];
    throw Error(std::to_string(failed.size()) + " of " + std::to_string(n) +
                " items failed (summary.json failed_items; the others are written); first: " +
                f0["id"].get<std::string>() + " " + f0["inputs"].dump() + ": " + f0["error"].get<std::string>());
  }
  run.lines.insert(run.lines.begin(), "vedem simulate: " + std::to_string(run.summary["results"].size()) +
                                          " results in " + format_significant(seconds_since(t_start), 4) + " s -> " +
                                          opt.out_dir + "/summary.json");
  return run;
}

SimulationRun run_simulation_batch(const std::vector<Scenario>& scenarios, const SimulateOptions& opt) {
  if (opt.out_dir.empty()) throw Error("--out must name an output directory");
  if (scenarios.empty()) throw Error("vedem simulate: no scenario given");
  const auto t_start = std::chrono::steady_clock::now();
  const ProcessWorld& world = process_world();
  const bool root = world.rank == 0;
  // Each scenario's outputs go to DIR/<stem>: two scenarios with one stem would share a directory.
  for (std::size_t a = 0; a < scenarios.size(); ++a)
    for (std::size_t b = 0; b < a; ++b)
      if (batch_stem(scenarios[a]) == batch_stem(scenarios[b]))
        throw Error("vedem simulate: scenarios " + scenarios[b].source + " and " + scenarios[a].source +
                    " have the same name \"" + batch_stem(scenarios[a]) + "\" (each scenario's outputs go to " +
                    opt.out_dir + "/<name>/): rename one");
  const std::filesystem::path dir(opt.out_dir);
  // Every scenario is built before anything is written: bad input leaves nothing.
  std::vector<std::unique_ptr<Study>> studies;
  for (const auto& sc : scenarios)
    studies.push_back(std::make_unique<Study>(sc, (dir / batch_stem(sc)).string(), batch_stem(sc), opt));
  for (auto& s : studies) s->prepare();
  const std::string summary_path = (dir / "summary.json").string();
  json j{{"vedem_version", kVersion}, {"command", "simulate"}, {"batch", true}, {"status", "running"}};
  // Rewrites DIR/summary.json: the scenarios, their items and failures.
  auto write_summary = [&](const std::string& status) {
    j["status"] = status;
    json list = json::array();
    std::size_t items = 0, finished = 0, failed = 0;
    bool resumed = false;
    for (const auto& s : studies) {
      const json& sj = s->summary();
      const std::size_t ni = s->items().size(), nf = sj["failed_items"].size();
      const std::size_t nd = sj["work"]["finished"].get<std::size_t>();
      json ids = json::array();
      for (const auto& w : s->items()) ids.push_back(w.inputs);
      list.push_back({{"scenario", s->source()},
                      {"name", std::filesystem::path(s->out_dir()).filename().string()},
                      {"out_dir", s->out_dir()},
                      {"summary", (std::filesystem::path(s->out_dir()) / "summary.json").string()},
                      {"status", sj["status"]},
                      {"test", sj["test"]},
                      {"items", ni},
                      {"finished", nd},
                      {"item_inputs", ids},
                      {"failed_items", sj["failed_items"]}});
      items += ni;
      finished += nd;
      failed += nf;
      resumed = resumed || s->resumed();
    }
    j["scenarios"] = list;
    j["work"] = {{"scenarios", studies.size()}, {"items", items}, {"finished", finished}, {"failed", failed},
                 {"ranks", world.size},         {"threads", opt.threads}, {"mpi_built", mpi_built()},
                 {"resumed", resumed}};
    j["wall_s"] = seconds_since(t_start);
    io::write_file_atomic(summary_path, j.dump(2) + "\n");
  };
  if (root) {
    write_summary("running");
    if (opt.progress)
      opt.progress("vedem simulate: batch of " + std::to_string(studies.size()) + " scenarios -> " + opt.out_dir);
  }
  const QueueOutcome q = run_queue(studies, opt, [&] { write_summary("running"); });
  SimulationRun run;
  if (!root) return run;
  if (q.stopped) {
    const std::string what = "stopped on request: " + std::to_string(q.finished_now) + " of " +
                             std::to_string(q.total) + " items finished, checkpoints in each scenario's checkpoints/";
    for (auto& s : studies) s->stop(what);
    write_summary("stopped: " + what);
    throw SimulationStopped("vedem simulate " + what + "; continue with --resume (same scenarios and --out)");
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
      first_failure = s->source() + " " + failed[0]["id"].get<std::string>() + " " + failed[0]["inputs"].dump() + ": " +
                      failed[0]["error"].get<std::string>();
    nfailed += failed.size();
  }
  write_summary(nfailed ? "complete: " + std::to_string(nfailed) + " of " + std::to_string(q.total) + " items failed"
                        : "complete");
  run.files.insert(run.files.begin(), summary_path);
  run.summary = j;
  if (nfailed)
    throw Error(std::to_string(nfailed) + " of " + std::to_string(q.total) +
                " items failed (summary.json scenarios[].failed_items; the others are written); first: " + first_failure);
  run.lines.insert(run.lines.begin(), "vedem simulate: " + std::to_string(studies.size()) + " scenarios, " +
                                          std::to_string(q.total) + " items in " +
                                          format_significant(seconds_since(t_start), 4) + " s -> " + summary_path);
  return run;
}

}  // namespace vedem
