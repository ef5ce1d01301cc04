// run_simulation: `vedem simulate` as a library function (simulate.hpp).
#include "vedem/scenario/simulate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <ctime>
#include <filesystem>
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
#include "vedem/scenario/checkpoint.hpp"
#include "vedem/scenario/material_at.hpp"
#include "vedem/scenario/plot.hpp"
#include "vedem/scenario/version.hpp"
#include "vedem/scenario/work_queue.hpp"
#include "vedem/specimen/specimen_stats.hpp"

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

json counters_json(const IntegratorSummary& s) {
  return {{"integrator", s.integrator},     {"linear_solver", s.linear_solver}, {"steps", s.steps},
          {"rhs_evals", s.rhs_evals},       {"jac_evals", s.jac_evals},         {"factorizations", s.factorizations},
          {"newton_iters", s.newton_iters}, {"newton_conv_fails", s.newton_conv_fails},
          {"error_test_fails", s.error_test_fails}, {"last_order", s.last_order}, {"last_step_s", s.last_step_s},
          {"dt_s", s.dt_s},                 {"mass_scale", s.mass_scale},       {"wall_s", s.wall_s}};
}

// strain: the test's strain amplitude (creep: an estimate), which sets CVODE's tolerance scales
// through scales_for_plate_test on the system each run is given.
IntegratorFactory make_factory(const IntegratorSpec& spec, double strain) {
  if (spec.kind == IntegratorKind::cvode) {
    CvodeOptions o;
    o.rtol = spec.rtol;
    o.max_order = spec.max_order;
    o.linear_solver = spec.linear_solver == LinearSolverKind::klu ? LinearSolver::klu : LinearSolver::condensed;
    o.validate();
    return [o, strain](const DemSystem& s, PlateInput in) {
      return std::make_unique<CvodeIntegrator>(s, std::move(in), scales_for_plate_test(s, strain, o));
    };
  }
  ExplicitOptions o;
  o.safety = spec.safety;
  o.validate();
  return [o](const DemSystem& s, PlateInput in) { return std::make_unique<ExplicitIntegrator>(s, std::move(in), o); };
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

// One specimen seed's specimen and system, built on first use (by whichever thread needs it).
struct SeedSystem {
  BuiltSpecimen built;
  BondMaterials materials;
  std::unique_ptr<DemSystem> sys;
  double system_s = 0.0;
};

class SeedSystems {
 public:
  SeedSystems(const Scenario& sc, std::vector<unsigned> seeds)
      : sc_(sc), seeds_(std::move(seeds)), flags_(seeds_.size()), built_(seeds_.size()) {}
  const SeedSystem& get(std::size_t k) {
    std::call_once(flags_[k], [&] {
      Scenario s = sc_;
      if (!sc_.specimen.seeds.empty()) s.specimen.random.seed = seeds_[k];
      auto b = std::make_unique<SeedSystem>();
      b->built = build_specimen(s);
      b->materials = make_bond_materials(s, b->built.specimen);
      const auto t = std::chrono::steady_clock::now();
      b->sys = std::make_unique<DemSystem>(b->built.specimen, b->materials, make_system_options(s));
      b->system_s = seconds_since(t);
      if (b->sys->free_particles() == 0)
        throw Error(sc_.source + ": [specimen] every particle touches a plate (no free particle): the test needs a "
                    "specimen at least three particle layers high");
      built_[k] = std::move(b);
    });
    return *built_[k];
  }

 private:
  const Scenario& sc_;
  std::vector<unsigned> seeds_;
  std::vector<std::once_flag> flags_;
  std::vector<std::unique_ptr<SeedSystem>> built_;
};

struct WorkItem {
  std::size_t seed_k = 0;
  unsigned seed = 0;
  long freq_k = -1;  // dynamic: index into [test] freq_Hz
  double freq_Hz = 0.0;
  std::string id;
  json inputs;
};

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

}  // namespace

SimulationRun run_simulation(const Scenario& sc, const SimulateOptions& opt) {
  if (opt.out_dir.empty()) throw Error("--out must name an output directory");
  const auto t_start = std::chrono::steady_clock::now();
  const ProcessWorld& world = process_world();
  const bool root = world.rank == 0;
  auto progress = [&](const std::string& line) {
    if (opt.progress && root) opt.progress(line);
  };
  auto stopping = [&] { return opt.stop_requested && opt.stop_requested(); };
  if (!sc.material.law.normal.data)
    throw Error(sc.source + ": [material] file \"" + sc.material.law.normal.file + "\" was not loaded");

  // ---- the work items
  const bool ensemble = !sc.specimen.seeds.empty();
  const std::vector<unsigned> seeds = ensemble ? sc.specimen.seeds : std::vector<unsigned>{sc.specimen.random.seed};
  const bool dynamic = sc.test.kind == TestKind::dsr || sc.test.kind == TestKind::uniaxial;
  std::vector<WorkItem> items;
  for (std::size_t k = 0; k < seeds.size(); ++k) {
    const std::string prefix = ensemble ? "seed" + std::to_string(seeds[k]) + "_" : "";
    const long nf = dynamic ? static_cast<long>(sc.test.freq_Hz.size()) : 1;
    for (long i = 0; i < nf; ++i) {
      WorkItem w;
      w.seed_k = k;
      w.seed = seeds[k];
      w.inputs = {{"test", test_kind_name(sc.test.kind)}};
      if (ensemble) w.inputs["seed"] = seeds[k];
      if (dynamic) {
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
      items.push_back(w);
    }
  }

  // ---- build (input errors surface here, before anything is written); rank 0 needs the first
  // seed's system for the summary, the others build a seed's system when they get its first item.
  SeedSystems systems(sc, seeds);
  const SeedSystem* first = root ? &systems.get(0) : nullptr;
  const MaterialAtTemperature macro = material_at_temperature(*sc.material.law.normal.data, sc.test.temp_C, "[test] temp_C");
  const bool time_domain = sc.integrator.kind != IntegratorKind::frequency;
  const bool axial = sc.test.kind == TestKind::uniaxial ||
                     (!dynamic && sc.test.mode == PlateMode::axial);
  const std::string mod = axial ? "Estar_Pa" : "Gstar_Pa";
  IntegratorFactory factory;
  // The strain that sets the tolerance scales: the test's amplitude, or for creep the macroscopic
  // creep strain at the end of the run (the DEM's differs from it by the factor delta absorbs).
  const double strain_scale = sc.test.kind == TestKind::creep
                                  ? *sc.test.stress_Pa * macro.model.creep_compliance(*sc.test.duration_s)
                                  : sc.test.strain;
  if (time_domain) factory = make_factory(sc.integrator, strain_scale);
  DynamicTestOptions dyn;
  dyn.strain = sc.test.strain;
  dyn.ramp_cycles = sc.test.ramp_cycles;
  dyn.steady_cycles = sc.test.cycles;
  dyn.fit_cycles = std::max(1, std::min(2, sc.test.cycles - 1));
  dyn.samples_per_cycle = sc.test.samples_per_cycle;
  if (dynamic && time_domain) dyn.validate();
  const bool delta_scales = sc.material.pairs.empty() && sc.plates.contact == PlateBonding::rigid;
  const double delta = sc.material.law.delta;

  const std::filesystem::path dir(opt.out_dir);
  const std::filesystem::path items_dir = dir / "items", ck_dir = dir / "checkpoints";
  const std::string summary_path = (dir / "summary.json").string();
  const std::string csv_path = (dir / "results.csv").string();
  const std::string ens_path = (dir / "ensemble.csv").string();
  const json inputs = scenario_to_json(sc);

  // ---- resume: the same scenario, and the items it finished
  std::vector<std::optional<json>> finished(items.size());
  bool resuming = false;
  if (root && opt.resume && std::filesystem::exists(summary_path)) {
    json old;
    try {
      old = json::parse(io::read_text_file(summary_path));
    } catch (const json::exception& e) {
      throw Error("--resume: " + summary_path + " is not valid JSON (" + e.what() + ")");
    }
    if (!old.contains("inputs")) throw Error("--resume: " + summary_path + " has no \"inputs\"; not a vedem simulate run");
    json a = old["inputs"], b = inputs;
    a.erase("source");
    b.erase("source");
    const std::string d = first_difference(a, b, "");
    if (!d.empty())
      throw Error("--resume: the scenario differs from the one " + summary_path + " was written for: " + d + " was " +
                  at_path(a, d).dump() + ", now " + at_path(b, d).dump() +
                  "; run without --resume (a fresh run) or with another --out");
    resuming = true;
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::filesystem::path f = items_dir / (items[i].id + ".json");
      if (!std::filesystem::exists(f)) continue;
      json r;
      try {
        r = json::parse(io::read_text_file(f.string()));
      } catch (const json::exception& e) {
        throw Error("--resume: " + f.string() + " is not valid JSON (" + e.what() + ")");
      }
      if (r.value("status", "") == "ok" && r.value("inputs", json()) == items[i].inputs) finished[i] = r;
    }
  }

  // ---- outputs (rank 0)
  SimulationRun run;
  json j;
  std::vector<std::optional<json>>& results = finished;  // by item index
  if (root) {
    std::error_code ec;
    std::filesystem::create_directories(opt.out_dir, ec);
    if (ec) throw Error("--out = \"" + opt.out_dir + "\": cannot create the directory: " + ec.message());
    if (!resuming) {
      std::filesystem::remove_all(items_dir, ec);
      std::filesystem::remove_all(ck_dir, ec);
    }
    std::filesystem::create_directories(items_dir, ec);
    if (!ec) std::filesystem::create_directories(ck_dir, ec);
    if (ec) throw Error("--out = \"" + opt.out_dir + "\": cannot create items/ or checkpoints/: " + ec.message());
    run.files = {summary_path, csv_path};
    if (ensemble) run.files.push_back(ens_path);
    const DemSystem& sys = *first->sys;
    const Specimen& sp = first->built.specimen;
    const SpecimenStats st = specimen_stats(sp);
    j["vedem_version"] = kVersion;
    j["command"] = "simulate";
    j["status"] = "running";
    j["inputs"] = inputs;
    j["test"] = {{"kind", test_kind_name(sc.test.kind)},
                 {"mode", plate_mode_name(sys.options().mode)},
                 {"temp_C", macro.T_C ? json(*macro.T_C) : json(nullptr)},
                 {"integrator", integrator_kind_name(sc.integrator.kind)},
                 {"inertia", sc.integrator.inertia}};
    j["specimen"] = {{"kind", sp.kind},
                     {"particles", st.particles},
                     {"bonds", st.bonds},
                     {"bonds_per_particle", st.bonds_per_particle},
                     {"build_wall_s", first->built.wall_s}};
    if (ensemble) j["specimen"]["seed"] = seeds.front();
    const SystemLayout& L = sys.layout();
    j["system"] = {{"free_particles", L.free_particles},
                   {"active_contacts", L.active_contacts},
                   {"wall_contacts", L.wall_contacts},
                   {"state_size", L.state},
                   {"state_split", {{"positions", L.dof}, {"velocities", L.dof}, {"internal_variables", L.internal}}},
                   {"jacobian_nnz", sys.jacobian_assembled() ? nlohmann::json(sys.jacobian().nnz())
                                                             : nlohmann::json("not assembled (not needed by the solver)")},
                   {"assembly_wall_s", first->system_s},
                   {"modulus_factor", modulus_factor(sys)}};
    j["macro_model"] = {{"what", "the [material] law at the test temperature (time-temperature shifted)"},
                        {"model", gk_model_to_json(macro.model)},
                        {"aT", macro.aT},
                        {"bT", macro.bT}};
    j["work"] = {{"items", items.size()},
                 {"ranks", world.size},
                 {"threads", opt.threads},
                 {"mpi_built", mpi_built()},
                 {"resumed", resuming}};
    progress("vedem simulate: " + std::to_string(st.particles) + " particles, " + std::to_string(L.active_contacts) +
             " contacts, state " + std::to_string(L.state) + ", system built in " + format_significant(first->system_s, 4) + " s; " +
             test_kind_name(sc.test.kind) + " with " + integrator_kind_name(sc.integrator.kind) + "; " +
             std::to_string(items.size()) + " items on " + std::to_string(world.size) + " rank(s) x " +
             std::to_string(opt.threads) + " thread(s)");
  }

  // Rebuilds summary.json, results.csv (and ensemble.csv) from the items finished so far.
  auto flush = [&](const std::string& status) {
    j["status"] = status;
    j["results"] = json::array();
    json failed = json::array();
    IntegratorSummary total;
    std::ostringstream csv;
    const std::string seed_col = ensemble ? "seed," : "";
    if (dynamic)
      csv << seed_col << "freq_Hz," << mod << ",phase_deg,macro_" << mod
          << ",macro_phase_deg,ratio_to_macro,phase_minus_macro_deg,integrator,steps,wall_s,steady\n";
    else if (sc.test.kind == TestKind::creep)
      csv << seed_col << "t_s,J_1_Pa,macro_J_1_Pa,ratio_to_macro,strain,stress_Pa\n";
    else
      csv << seed_col << "t_s,G_Pa,macro_G_Pa,ratio_to_macro,strain,stress_Pa\n";
    std::size_t done = 0;
    for (std::size_t i = 0; i < items.size(); ++i) {
      if (!results[i]) continue;
      const json& r = *results[i];
      if (r["status"] != "ok") {
        failed.push_back({{"id", items[i].id}, {"inputs", r["inputs"]}, {"error", r["error"]}});
        continue;
      }
      ++done;
      if (time_domain && r.contains("counters")) {
        const json& c = r["counters"];
        IntegratorSummary s;
        s.integrator = c["integrator"];
        s.linear_solver = c["linear_solver"];
        s.steps = c["steps"];
        s.rhs_evals = c["rhs_evals"];
        s.jac_evals = c["jac_evals"];
        s.factorizations = c["factorizations"];
        s.newton_iters = c["newton_iters"];
        s.newton_conv_fails = c["newton_conv_fails"];
        s.error_test_fails = c["error_test_fails"];
        s.last_order = c["last_order"];
        s.last_step_s = c["last_step_s"];
        s.dt_s = c["dt_s"];
        s.mass_scale = c["mass_scale"];
        s.wall_s = c["wall_s"];
        add_integrator_counters(total, s);
      }
      const std::string sv = ensemble ? std::to_string(items[i].seed) + "," : "";
      for (const json& e : r["entries"]) {
        j["results"].push_back(e);
        if (dynamic) {
          csv << sv << io::csv_number(e["freq_Hz"]) << ',' << io::csv_number(e[mod]) << ','
              << io::csv_number(e["phase_deg"]) << ',' << io::csv_number(e["macro_" + mod]) << ','
              << io::csv_number(e["macro_phase_deg"]) << ',' << io::csv_number(e["ratio_to_macro"]) << ','
              << io::csv_number(e["phase_minus_macro_deg"]) << ',' << e["integrator"].get<std::string>() << ','
              << e["steps"].get<long>() << ',' << io::csv_number(e["wall_s"]) << ','
              << (e.value("steady", true) ? 1 : 0) << '\n';
        } else {
          const bool creep = sc.test.kind == TestKind::creep;
          csv << sv << io::csv_number(e["t_s"]) << ',' << io::csv_number(e[creep ? "J_1_Pa" : "G_Pa"]) << ','
              << io::csv_number(e[creep ? "macro_J_1_Pa" : "macro_G_Pa"]) << ','
              << io::csv_number(e["ratio_to_macro"]) << ',' << io::csv_number(e["strain"]) << ','
              << io::csv_number(e["stress_Pa"]) << '\n';
        }
      }
    }
    j["work"]["finished"] = done;
    j["failed_items"] = failed;
    j["integrator_totals"] = time_domain ? counters_json(total) : json({{"integrator", "frequency"}, {"steps", 0}});
    if (ensemble) {
      // Per frequency (or output time): the spread over the specimens that finished it.
      std::ostringstream ec;
      json ens = json::array();
      const std::size_t npos = dynamic ? sc.test.freq_Hz.size() : sc.test.output_times_s.size();
      const std::string vkey = dynamic ? mod : (sc.test.kind == TestKind::creep ? "J_1_Pa" : "G_Pa");
      if (dynamic)
        ec << "freq_Hz,specimens," << mod << "_mean," << mod << "_std," << mod << "_min," << mod << "_max,"
           << "phase_deg_mean,phase_deg_std,phase_deg_min,phase_deg_max"
           << (delta_scales ? ",delta_for_macro_mean,delta_for_macro_std,delta_for_macro_min,delta_for_macro_max" : "")
           << '\n';
      else
        ec << "t_s,specimens," << vkey << "_mean," << vkey << "_std," << vkey << "_min," << vkey << "_max\n";
      for (std::size_t q = 0; q < npos; ++q) {
        std::vector<double> val, phase, dl;
        std::vector<unsigned> used;
        for (std::size_t i = 0; i < items.size(); ++i) {
          if (!results[i] || (*results[i])["status"] != "ok") continue;
          const json& es = (*results[i])["entries"];
          const json* e = nullptr;
          if (dynamic && items[i].freq_k == static_cast<long>(q)) e = &es[0];
          if (!dynamic && q < es.size()) e = &es[q];
          if (!e) continue;
          val.push_back((*e)[vkey]);
          if (dynamic) phase.push_back((*e)["phase_deg"]);
          dl.push_back(delta / (*e)["ratio_to_macro"].get<double>());
          used.push_back(items[i].seed);
        }
        if (val.empty()) continue;
        const double x = dynamic ? sc.test.freq_Hz[q] : sc.test.output_times_s[q];
        json row{{dynamic ? "freq_Hz" : "t_s", x}, {"specimens", val.size()}, {"seeds", used}, {vkey, stats_json(val)}};
        if (dynamic) row["phase_deg"] = stats_json(phase);
        if (dynamic && delta_scales) row["delta_for_macro"] = stats_json(dl);
        auto put = [&](const json& s) {
          ec << ',' << io::csv_number(s["mean"]) << ',' << io::csv_number(s["std"]) << ',' << io::csv_number(s["min"])
             << ',' << io::csv_number(s["max"]);
        };
        ec << io::csv_number(x) << ',' << val.size();
        put(row[vkey]);
        if (dynamic) put(row["phase_deg"]);
        if (dynamic && delta_scales) put(row["delta_for_macro"]);
        ec << '\n';
        ens.push_back(row);
      }
      j["ensemble"] = {{"what", "spread over the specimens (seeds): mean, std (n - 1 denominator; 0 for one), min, max" +
                                    std::string(dynamic && delta_scales
                                                    ? "; delta_for_macro = delta x macro / DEM modulus (the delta "
                                                      "matching the macroscopic modulus: one law, rigid plates)"
                                                    : "")},
                       {"delta", delta},
                       {"points", ens}};
      io::write_file_atomic(ens_path, ec.str());
    }
    j["wall_s"] = seconds_since(t_start);
    j["files"] = run.files;
    io::write_file_atomic(csv_path, csv.str());
    io::write_file_atomic(summary_path, j.dump(2) + "\n");
  };
  if (root) flush("running");

  // ---- one item, on whichever rank and thread runs it; returns its result as JSON text
  auto work = [&](std::size_t idx) -> std::string {
    const WorkItem& w = items[idx];
    json r{{"id", w.id}, {"inputs", w.inputs}, {"rank", world.rank}};
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = thread_cpu_s();
    const std::string ck_path = (ck_dir / (w.id + ".ckpt")).string();
    try {
      const SeedSystem& S = systems.get(w.seed_k);
      const DemSystem& sys = *S.sys;
      const SpecimenStats st = specimen_stats(S.built.specimen);
      r["specimen"] = {{"seed", w.seed},
                       {"particles", st.particles},
                       {"bonds", st.bonds},
                       {"state_size", sys.layout().state}};
      std::optional<CheckpointFile> ck;
      CheckpointPolicy pol;
      pol.every_s = sc.run.checkpoint_every_s;
      if (std::filesystem::exists(ck_path)) {
        ck = read_checkpoint_file(ck_path);
        if (ck->item != w.id)
          throw Error("checkpoint " + ck_path + " belongs to item " + ck->item + ", not " + w.id);
        pol.resume = &ck->state;
        r["resumed_from_t_s"] = ck->state.t_s;
      }
      pol.save = [&](const TestCheckpoint& c) { write_checkpoint_file(ck_path, CheckpointFile{w.id, c}); };
      pol.stop_requested = opt.stop_requested;
      json entries = json::array();
      if (dynamic) {
        const double f = w.freq_Hz;
        const FrequencyPoint p = time_domain ? frequency_point_time(sys, f, dyn, factory, pol)
                                             : frequency_point_exact(sys, f, sc.integrator.inertia);
        const double om = omega_from_hz(f);
        const double mG = macro.model.modulus_abs_Pa(om), mphi = macro.model.phase_deg(om);
        json e{{"freq_Hz", f},
               {mod, p.modulus_Pa},
               {"phase_deg", p.phase_deg},
               {"macro_" + mod, mG},
               {"macro_phase_deg", mphi},
               {"ratio_to_macro", p.modulus_Pa / mG},
               {"phase_minus_macro_deg", p.phase_deg - mphi},
               {"integrator", p.integrator},
               {"steps", time_domain ? p.summary.steps : 0L},
               {"wall_s", p.wall_s}};
        if (ensemble) e["seed"] = w.seed;
        if (delta_scales) e["delta_for_macro"] = delta * mG / p.modulus_Pa;
        if (time_domain) {
          e["counters"] = counters_json(p.summary);
          e["cycles_used"] = p.cycles_used;
          e["cycle_amplitude_change"] = p.cycle_amplitude_change;
          e["cycle_phase_change_deg"] = p.cycle_phase_change_deg;
          e["steady"] = p.steady;
          r["counters"] = counters_json(p.summary);
        }
        entries.push_back(e);
      } else {
        const bool creep = sc.test.kind == TestKind::creep;
        IntegratorSummary s;
        std::vector<HistoryPoint> h;
        if (creep) {
          CreepOptions c;
          c.stress_Pa = *sc.test.stress_Pa;
          c.output_times_s = sc.test.output_times_s;
          h = creep_test(sys, c, factory, &s, pol);
        } else {
          RelaxationOptions rl;
          rl.strain = sc.test.strain;
          rl.output_times_s = sc.test.output_times_s;
          h = relaxation_test(sys, rl, factory, &s, pol);
        }
        const PronySeries prony = creep ? PronySeries{} : to_prony(macro.model);
        for (const auto& p : h) {
          const double m = creep ? macro.model.creep_compliance(p.t_s) : prony.relaxation_modulus_Pa(p.t_s);
          json e{{"t_s", p.t_s},
                 {creep ? "J_1_Pa" : "G_Pa", p.value},
                 {creep ? "macro_J_1_Pa" : "macro_G_Pa", m},
                 {"ratio_to_macro", p.value / m},
                 {"strain", p.strain},
                 {"stress_Pa", p.stress_Pa},
                 {"integrator", s.integrator},
                 {"steps", s.steps},
                 {"wall_s", s.wall_s}};
          if (ensemble) e["seed"] = w.seed;
          entries.push_back(e);
        }
        r["counters"] = counters_json(s);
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
  };

  std::vector<std::size_t> order;  // the costly low frequencies first
  for (std::size_t i = 0; i < items.size(); ++i)
    if (!results[i]) order.push_back(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return items[a].freq_Hz < items[b].freq_Hz; });
  if (root && !order.empty() && order.size() < items.size())
    progress("vedem simulate: resuming: " + std::to_string(items.size() - order.size()) + " of " +
             std::to_string(items.size()) + " items finished before");
  std::size_t finished_now = items.size() - order.size();
  const std::size_t finished_before = finished_now;
  const auto t_queue = std::chrono::steady_clock::now();
  // "about N s left": the wall time per item finished in this run times the items still to run
  // (a rough estimate: items run lowest frequency first, and those usually cost most).
  auto time_left = [&]() -> std::string {
    const std::size_t here = finished_now - finished_before, left = items.size() - finished_now;
    if (here == 0 || left == 0) return "";
    const double per_item = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_queue).count() / here;
    return ", about " + format_significant(per_item * static_cast<double>(left), 4) + " s left";
  };
  bool stopped = false;
  auto done = [&](std::size_t idx, const std::string& text) {
    json r = json::parse(text);
    const WorkItem& w = items[idx];
    const std::string status = r["status"];
    if (status == "stopped") {
      stopped = true;
      return;
    }
    io::write_file_atomic((items_dir / (w.id + ".json")).string(), r.dump(2) + "\n");
    results[idx] = r;
    ++finished_now;
    flush("running");
    const std::string n = std::to_string(finished_now) + "/" + std::to_string(items.size());
    const std::string who = (ensemble ? "seed " + std::to_string(w.seed) + ", " : std::string()) +
                            (world.size > 1 ? "rank " + std::to_string(r["rank"].get<int>()) + ", " : std::string());
    if (status != "ok") {
      progress("vedem simulate: item " + n + " " + w.id + " FAILED (" + who + w.inputs.dump() + "): " +
               r["error"].get<std::string>());
      return;
    }
    if (dynamic) {
      const json& e = r["entries"][0];
      progress("vedem simulate: point " + n + ": " + who + format_significant(w.freq_Hz, 4) + " Hz, |" + (axial ? "E" : "G") + "*| " +
               format_significant(e[mod], 4) + " Pa (macro " + format_significant(e["macro_" + mod], 4) + "), phase " + format_significant(e["phase_deg"], 4) +
               " deg (macro " + format_significant(e["macro_phase_deg"], 4) + "), " + e["integrator"].get<std::string>() + ", " +
               std::to_string(e["steps"].get<long>()) + " steps, " + format_significant(e["wall_s"], 4) + " s" +
               (e.value("steady", true) ? "" : " (NOT steady)") + time_left());
    } else {
      const json& es = r["entries"];
      progress("vedem simulate: " + std::string(test_kind_name(sc.test.kind)) + ", " + who +
               std::to_string(es.size()) + " output times to " + format_significant(es.empty() ? 0.0 : es.back()["t_s"].get<double>(), 4) +
               " s, " + std::to_string(r["counters"]["steps"].get<long>()) + " steps, " + format_significant(r["wall_s"], 4) + " s" +
               time_left());
    }
  };
  WorkQueueOptions wq;
  wq.threads = opt.threads;
  wq.stop_requested = opt.stop_requested;
  run_work_items(order, work, done, wq);
  if (!root) return run;  // the other ranks: rank 0 writes everything

  if (stopped || (stopping() && finished_now < items.size())) {
    const std::string what = "stopped on request: " + std::to_string(finished_now) + " of " +
                             std::to_string(items.size()) + " items finished, checkpoints in " + ck_dir.string();
    flush("stopped: " + what);
    throw Error("vedem simulate " + what + "; continue with --resume (same scenario and --out)");
  }
  const Specimen& sp = first->built.specimen;
  const DemSystem& sys = *first->sys;
  const SpecimenStats st = specimen_stats(sp);

  // ---- particles (VTK): the steady state at the last frequency, at peak plate motion
  if (sc.output.vtk && dynamic) {
    const double f = sc.test.freq_Hz.back(), s0 = plate_amplitude(sys, sc.test.strain);
    const SteadyStateSnapshot snap = steady_state_snapshot(sys, omega_from_hz(f), sc.integrator.inertia, s0);
    const std::vector<double>& y = snap.y;
    const cplx R = snap.plate_stiffness;
    const double reaction = sys.plate_reaction(y.data(), s0);
    const double check = std::abs(reaction - R.real() * s0) / (std::abs(R) * s0);
    const std::string vtk = (dir / "particles.vtk").string();
    io::write_file_atomic(vtk, particles_vtk(sp, sys.particle_displacement(y.data(), s0),
                                             sys.particle_stress(y.data(), s0),
                                             "vedem simulate: steady state at " + format_significant(f, 4) + " Hz, peak plate motion"));
    run.files.push_back(vtk);
    const std::string cvtk = (dir / "contacts.vtk").string();
    io::write_file_atomic(cvtk, contacts_vtk(sp, sys, y.data(), s0,
                                             "vedem simulate: contact forces at " + format_significant(f, 4) + " Hz, peak plate motion"));
    run.files.push_back(cvtk);
    j["vtk"] = {{"file", vtk},
                {"contacts_file", cvtk},
                {"freq_Hz", f},
                {"instant", "peak plate motion, s = s0 (steady state from the frequency-domain solution)"},
                {"plate_amplitude", s0},
                {"reaction_check_rel", check}};
  } else if (sc.output.vtk) {
    j["vtk"] = "not written: the particle view is for dsr and uniaxial tests";
  }

  // ---- plot
  if (sc.output.plots) {
    std::vector<PlotRequest> plots;
    // results.csv columns (an ensemble's first column is the seed; its points are drawn per seed).
    auto col = [&](int c) { return std::to_string(ensemble ? c + 1 : c); };
    if (dynamic) {
      const std::string M = axial ? "|E*|" : "|G*|";
      plots.push_back(
          {"results.png",
           "set multiplot layout 2,1 title " + gnuplot_quote(std::string("vedem simulate: ") + test_kind_name(sc.test.kind) +
                                                            ", " + integrator_kind_name(sc.integrator.kind) + ", " +
                                                            std::to_string(st.particles) + " particles") +
               "\nset logscale xy\nset format x '10^{%T}'\nset format y '10^{%T}'\nset xlabel 'frequency (Hz)'\nset ylabel '" + M +
               " (Pa)'\nplot 'results.csv' every ::1 using " + col(1) + ":" + col(2) + " with linespoints pt 7 lw 2 title 'DEM', "
               "'results.csv' every ::1 using " + col(1) + ":" + col(4) + " with linespoints pt 6 lw 1 dt 2 title 'macro law'\n"
               "unset logscale y\nset format y '%g'\nset ylabel 'phase angle (deg)'\n"
               "plot 'results.csv' every ::1 using " + col(1) + ":" + col(3) + " with linespoints pt 7 lw 2 title 'DEM', "
               "'results.csv' every ::1 using " + col(1) + ":" + col(5) + " with linespoints pt 6 lw 1 dt 2 title 'macro law'\nunset multiplot"});
    } else {
      const bool creep = sc.test.kind == TestKind::creep;
      plots.push_back({"results.png", std::string("set logscale xy\nset format x '10^{%T}'\nset xlabel 't (s)'\n") +
                                          "set ylabel '" + (creep ? "J(t) (1/Pa)" : "G(t) (Pa)") +
                                          "'\nplot 'results.csv' every ::1 using " + col(1) + ":" + col(2) + " with linespoints pt 7 lw 2 "
                                          "title 'DEM', 'results.csv' every ::1 using " + col(1) + ":" + col(3) + " with lines dt 2 lw 1 "
                                          "title 'macro law'"});
    }
    const PlotOutcome po = draw_plots(opt.out_dir, "results_plot.gp", plots);
    for (const auto& f : po.files) run.files.push_back(f);
    j["plots"] = po.note;
    run.lines.push_back("  " + po.note);
  }

  if (dynamic && !j["results"].empty() && !ensemble) {
    // The headline of the DEM identity: one DEM/macro modulus ratio, equal phases.
    double rmin = 0, rmax = 0, dmax = 0;
    for (std::size_t i = 0; i < j["results"].size(); ++i) {
      const double r = j["results"][i]["ratio_to_macro"].get<double>();
      const double dphi = std::abs(j["results"][i]["phase_minus_macro_deg"].get<double>());
      rmin = i == 0 ? r : std::min(rmin, r);
      rmax = i == 0 ? r : std::max(rmax, r);
      dmax = std::max(dmax, dphi);
    }
    j["identity"] = {{"ratio_to_macro_min", rmin}, {"ratio_to_macro_max", rmax}, {"max_abs_phase_minus_macro_deg", dmax}};
    run.lines.push_back("  DEM / macro " + std::string(axial ? "|E*|" : "|G*|") + " ratio " + format_significant(rmin, 4) +
                        (rmax != rmin ? " to " + format_significant(rmax, 4) : std::string()) + ", largest |phase - macro phase| " +
                        format_significant(dmax, 4) + " deg");
  }
  const std::size_t nfailed = j["failed_items"].size();
  flush(nfailed ? "complete: " + std::to_string(nfailed) + " of " + std::to_string(items.size()) + " items failed"
                : "complete");
  run.summary = j;
  if (nfailed) {
    const json& f0 = j["failed_items"][0];
    throw Error(std::to_string(nfailed) + " of " + std::to_string(items.size()) +
                " items failed (summary.json failed_items; the others are written); first: " +
                f0["id"].get<std::string>() + " " + f0["inputs"].dump() + ": " + f0["error"].get<std::string>());
  }
  run.lines.insert(run.lines.begin(), "vedem simulate: " + std::to_string(j["results"].size()) + " results in " +
                                          format_significant(seconds_since(t_start), 4) + " s -> " + opt.out_dir + "/summary.json");
  return run;
}

}  // namespace vedem
