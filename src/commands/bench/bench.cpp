#include "vedem/commands/bench.hpp"

#include <cholmod.h>
#include <klu.h>
#include <sys/utsname.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <thread>
#include <ctime>

#include "vedem/core/error.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/experiment/reference_cases.hpp"
#include "vedem/integrate/condensed_solver.hpp"
#include "vedem/integrate/cvode_integrator.hpp"
#include "vedem/integrate/explicit_integrator.hpp"
#include "vedem/integrate/frequency_solver.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/core/version.hpp"
#include "vedem/run/work_queue.hpp"
#include "vedem/specimen/laguerre_packing.hpp"
#include "vedem/run/integrator_factory.hpp"

namespace vedem {

using json = nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double load1() {
  double l[3] = {-1.0, -1.0, -1.0};
  return getloadavg(l, 3) > 0 ? l[0] : -1.0;
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

const std::vector<std::string> kSections{"frequency", "solvers", "cvode", "explicit", "creep", "sweep", "cvode_sweep", "scaling"};
const std::set<std::string> kQuickSections{"frequency", "solvers", "cvode", "explicit", "creep", "scaling"};

std::string first_line_with(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(key, 0) == 0) {
      const auto p = line.find(':');
      std::string v = p == std::string::npos ? line : line.substr(p + 1);
      v.erase(0, v.find_first_not_of(" \t"));
      return v;
    }
  return "";
}

// Shared libraries mapped into this process whose file name names a BLAS or LAPACK.
std::vector<std::string> linked_blas() {
  std::set<std::string> libs;
  std::ifstream in("/proc/self/maps");
  for (std::string line; std::getline(in, line);) {
    const auto p = line.find('/');
    if (p == std::string::npos) continue;
    const std::string path = line.substr(p);
    const std::string name = std::filesystem::path(path).filename().string();
    if (name.find("blas") != std::string::npos || name.find("lapack") != std::string::npos) libs.insert(path);
  }
  return {libs.begin(), libs.end()};
}

json machine_json() {
  json m;
  m["cpu"] = first_line_with("/proc/cpuinfo", "model name");
  m["hardware_threads"] = std::thread::hardware_concurrency();
  m["memory_total"] = first_line_with("/proc/meminfo", "MemTotal");
  utsname u{};
  if (uname(&u) == 0) m["os"] = std::string(u.sysname) + " " + u.release + " " + u.machine;
  m["blas_libraries"] = linked_blas();
  const char* nt = std::getenv("OPENBLAS_NUM_THREADS");
  m["OPENBLAS_NUM_THREADS"] = nt ? nt : "unset";
  const char* omp = std::getenv("OMP_THREAD_LIMIT");  // the vedem program sets 1 (apps/vedem/main.cpp)
  m["OMP_THREAD_LIMIT"] = omp ? omp : "unset";
  m["compiler"] = std::string("GCC ") + __VERSION__;
  return m;
}

// Seed 002's random Laguerre specimen; other particle counts keep the cell size (the cylinder's
// diameter and height scale with N^(1/3)).
Specimen seed002_specimen(int particles) {
  RandomPackingOptions po;
  if (particles != po.particles) {
    const double s = std::cbrt(static_cast<double>(particles) / po.particles);
    po.diameter_m *= s;
    po.height_m *= s;
    po.particles = particles;
  }
  return make_laguerre_packing(po);
}

BondMaterials seed002_bonds() { return uniform_bonds(m0_30C(), 1.91, 1.0); }

const double kStrain = 5e-5;

IntegratorFactory bench_cvode_factory(LinearSolver ls, int max_order, double strain) {
  CvodeOptions base;
  base.rtol = 1e-6;
  base.linear_solver = ls;
  base.max_order = max_order;
  return cvode_factory(base, strain);
}

json summary_json(const IntegratorSummary& s) {
  return json{{"steps", s.steps},           {"rhs_evals", s.rhs_evals},
              {"factorizations", s.factorizations}, {"newton_iters", s.newton_iters},
              {"newton_conv_fails", s.newton_conv_fails}, {"error_test_fails", s.error_test_fails},
              {"last_order", s.last_order}, {"linear_solver", s.linear_solver}};
}

// Least-squares slope of log y over log x.
double fitted_exponent(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() < 2) return std::nan("");
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double a = std::log(x[i]), b = std::log(y[i]);
    sx += a;
    sy += b;
    sxx += a * a;
    sxy += a * b;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

// The condensed Newton matrix S = M / gamma + gamma sum_c B_c^T kappa_c B_c (condensed_solver.hpp)
// of a system with a prescribed plate, full symmetric pattern.
Eigen::SparseMatrix<double, Eigen::ColMajor, std::int64_t> condensed_matrix(const DemSystem& sys, double gamma) {
  std::vector<std::array<double, 2>> kappa(sys.laws().size());
  for (std::size_t l = 0; l < sys.laws().size(); ++l)
    for (int d = 0; d < 2; ++d) {
      const GKChain& ch = d == 0 ? sys.laws()[l].normal : sys.laws()[l].tangential;
      const int n = ch.internal_count();
      Eigen::VectorXd a(n);
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> A(n, n);
      ch.rate_jacobian(a.data(), A.data());
      const Eigen::MatrixXd D = Eigen::MatrixXd::Identity(n, n) - gamma * A;
      const Eigen::VectorXd w = D.partialPivLu().solve(a);
      kappa[l][d] = ch.k_m() * (1.0 - gamma * w.sum());
    }
  std::vector<Eigen::Triplet<double, std::int64_t>> t;
  for (const auto& c : sys.contacts()) {
    const double k[3] = {kappa[c.law][0], kappa[c.law][1], kappa[c.law][1]};
    for (int ea = 0; ea < c.entries; ++ea)
      for (int eb = 0; eb < c.entries; ++eb)
        for (int r = 0; r < 6; ++r)
          for (int q = 0; q < 6; ++q) {
            double v = 0.0;
            for (int d = 0; d < 3; ++d) v += c.entry[ea].blk[d][r] * k[d] * c.entry[eb].blk[d][q];
            t.emplace_back(sys.node_offset(c.entry[ea].node) + r, sys.node_offset(c.entry[eb].node) + q, gamma * v);
          }
  }
  for (int node = 0; node < sys.free_particles(); ++node) {
    const auto M = sys.mass_block(node);
    for (int r = 0; r < 6; ++r)
      for (int q = 0; q < 6; ++q)
        if (M[r * 6 + q] != 0.0) t.emplace_back(sys.node_offset(node) + r, sys.node_offset(node) + q, M[r * 6 + q] / gamma);
  }
  Eigen::SparseMatrix<double, Eigen::ColMajor, std::int64_t> S(sys.dof(), sys.dof());
  S.setFromTriplets(t.begin(), t.end());
  S.makeCompressed();
  return S;
}

// KLU (64-bit) on a CSC matrix: analyse, factor, one solve; ordering 0 = AMD, 1 = COLAMD.
json klu_run(std::int64_t n, const std::int64_t* Ap, const std::int64_t* Ai, const double* Ax, int ordering) {
  klu_l_common c;
  klu_l_defaults(&c);
  c.ordering = ordering;
  json j;
  j["ordering"] = ordering == 0 ? "AMD" : "COLAMD";
  auto t0 = Clock::now();
  klu_l_symbolic* sym = klu_l_analyze(n, const_cast<std::int64_t*>(Ap), const_cast<std::int64_t*>(Ai), &c);
  if (!sym) throw Error("bench: KLU analysis failed (status " + std::to_string(c.status) + ")");
  j["analyse_s"] = since(t0);
  t0 = Clock::now();
  klu_l_numeric* num = klu_l_factor(const_cast<std::int64_t*>(Ap), const_cast<std::int64_t*>(Ai),
                                    const_cast<double*>(Ax), sym, &c);
  if (!num) {
    klu_l_free_symbolic(&sym, &c);
    throw Error("bench: KLU factorization failed (status " + std::to_string(c.status) + ")");
  }
  j["factor_s"] = since(t0);
  j["factor_nonzeros"] = static_cast<double>(num->lnz + num->unz);
  t0 = Clock::now();
  klu_l_refactor(const_cast<std::int64_t*>(Ap), const_cast<std::int64_t*>(Ai), const_cast<double*>(Ax), sym, num, &c);
  j["refactor_s"] = since(t0);
  std::vector<double> b(n, 1.0);
  t0 = Clock::now();
  klu_l_solve(sym, num, n, 1, b.data(), &c);
  j["solve_s"] = since(t0);
  klu_l_free_numeric(&num, &c);
  klu_l_free_symbolic(&sym, &c);
  j["load_1min"] = load1();
  return j;
}

// CHOLMOD supernodal Cholesky of the lower triangle of S with one ordering (-1: CHOLMOD's default
// strategy, AMD then METIS if AMD fills much).
json cholmod_run(const Eigen::SparseMatrix<double, Eigen::ColMajor, std::int64_t>& Sfull, int ordering) {
  const Eigen::SparseMatrix<double, Eigen::ColMajor, std::int64_t> S = Sfull.triangularView<Eigen::Lower>();
  cholmod_common cm;
  cholmod_l_start(&cm);
  cm.print = 0;
  if (ordering >= 0) {
    cm.nmethods = 1;
    cm.method[0].ordering = ordering;
  }
  cm.supernodal = CHOLMOD_SUPERNODAL;
  cholmod_sparse A{};
  A.nrow = A.ncol = S.rows();
  A.nzmax = S.nonZeros();
  A.p = const_cast<std::int64_t*>(S.outerIndexPtr());
  A.i = const_cast<std::int64_t*>(S.innerIndexPtr());
  A.x = const_cast<double*>(S.valuePtr());
  A.stype = -1;
  A.itype = CHOLMOD_LONG;
  A.xtype = CHOLMOD_REAL;
  A.dtype = CHOLMOD_DOUBLE;
  A.sorted = 1;
  A.packed = 1;
  json j;
  j["ordering"] = ordering == CHOLMOD_AMD ? "AMD" : ordering == CHOLMOD_METIS ? "METIS (nested dissection)" : "default";
  auto t0 = Clock::now();
  cholmod_factor* L = cholmod_l_analyze(&A, &cm);
  if (!L) throw Error("bench: CHOLMOD analysis failed (status " + std::to_string(cm.status) + ")");
  j["analyse_s"] = since(t0);
  t0 = Clock::now();
  cholmod_l_factorize(&A, L, &cm);
  j["factor_s"] = since(t0);
  if (cm.status != CHOLMOD_OK) throw Error("bench: CHOLMOD factorization failed (status " + std::to_string(cm.status) + ")");
  j["factor_nonzeros"] = cm.lnz;
  j["factor_flops"] = cm.fl;
  j["ordering_used"] = cm.method[cm.selected].ordering == CHOLMOD_AMD     ? "AMD"
                       : cm.method[cm.selected].ordering == CHOLMOD_METIS ? "METIS"
                                                                          : std::to_string(cm.method[cm.selected].ordering);
  cholmod_dense* b = cholmod_l_ones(S.rows(), 1, CHOLMOD_REAL, &cm);
  t0 = Clock::now();
  cholmod_dense* x = cholmod_l_solve(CHOLMOD_A, L, b, &cm);
  j["solve_s"] = since(t0);
  cholmod_l_free_dense(&x, &cm);
  cholmod_l_free_dense(&b, &cm);
  cholmod_l_free_factor(&L, &cm);
  cholmod_l_finish(&cm);
  j["load_1min"] = load1();
  return j;
}

struct Context {
  Context(const BenchOptions& o, json& r) : opt(o), report(r) {}
  const BenchOptions& opt;
  json& report;
  int particles = 3642;
  std::unique_ptr<Specimen> specimen;
  std::unique_ptr<DemSystem> sys;
  std::vector<double> freqs;
  json exact;            // per frequency: modulus, phase (frequency domain with inertia)
  double cholmod_factor_s = -1.0, klu_full_factor_s = -1.0;
  double explicit_step_s = -1.0, explicit_dt = -1.0;
  std::vector<double> cvode_wall;  // per freqs entry, -1 if not run
  void say(const std::string& s) const {
    if (opt.progress && root) opt.progress(s);
  }
  bool root = true;  // rank 0 (or no MPI): the one that reports and writes
  void save() const {
    if (!root) return;
    io::write_file_atomic((std::filesystem::path(opt.out_dir) / "bench.json").string(), report.dump(2) + "\n");
  }
};

std::string load_tag() { return " (load " + fmt("%.2f", load1()) + ")"; }

void exact_answers(Context& c) {
  if (!c.exact.is_null()) return;
  FrequencySolver fs(*c.sys, true);
  const double mf = modulus_factor(*c.sys);
  c.exact = json::array();
  for (double f : c.freqs) {
    const auto r = fs.solve(omega_from_hz(f));
    c.exact.push_back({{"freq_Hz", f}, {"Gstar_Pa", std::abs(r.plate_stiffness) * mf},
                       {"phase_deg", std::arg(r.plate_stiffness) * 180.0 / kPi}});
  }
}

json section_frequency(Context& c) {
  json s;
  s["what"] = "frequency-domain solve, inertia on: GMRES preconditioned by CHOLMOD (default) vs complex LU";
  auto t0 = Clock::now();
  FrequencySolver fs(*c.sys, true);
  s["construction_s"] = since(t0);
  s["matrix_nonzeros"] = fs.matrix_nonzeros();
  const double mf = modulus_factor(*c.sys);
  json rows = json::array();
  c.exact = json::array();
  for (double f : c.freqs) {
    const auto r = fs.solve(omega_from_hz(f));
    const double G = std::abs(r.plate_stiffness) * mf, ph = std::arg(r.plate_stiffness) * 180.0 / kPi;
    c.exact.push_back({{"freq_Hz", f}, {"Gstar_Pa", G}, {"phase_deg", ph}});
    rows.push_back({{"freq_Hz", f}, {"method", r.method}, {"Gstar_Pa", G}, {"phase_deg", ph},
                    {"iterations", r.iterations}, {"relative_residual", r.relative_residual},
                    {"assemble_s", r.assemble_s}, {"factor_s", r.factor_s}, {"solve_s", r.solve_s},
                    {"wall_s", r.wall_s}, {"factor_nonzeros", r.factor_nonzeros}, {"load_1min", load1()}});
    c.say("  frequency " + fmt("%g", f) + " Hz: " + fmt("%.3f", r.wall_s) + " s (factor " + fmt("%.3f", r.factor_s) +
          ", GMRES " + std::to_string(r.iterations) + " it, residual " + fmt("%.1e", r.relative_residual) + ")" +
          load_tag());
  }
  s["krylov"] = rows;
  FrequencySolverOptions lo;
  lo.method = FrequencyMethod::lu;
  FrequencySolver lu(*c.sys, true, lo);
  const auto r = lu.solve(omega_from_hz(1.0));
  const auto rk = fs.solve(omega_from_hz(1.0));
  s["lu_1Hz"] = {{"wall_s", r.wall_s},
                 {"factor_s", r.factor_s},
                 {"solve_s", r.solve_s},
                 {"factor_nonzeros", r.factor_nonzeros},
                 {"relative_residual", r.relative_residual},
                 {"refinement_steps", r.refinement_steps},
                 {"relative_difference_to_krylov", std::abs(r.plate_stiffness - rk.plate_stiffness) / std::abs(rk.plate_stiffness)},
                 {"load_1min", load1()}};
  c.say("  frequency 1 Hz by complex LU: " + fmt("%.2f", r.wall_s) + " s (factor " + fmt("%.2f", r.factor_s) + ")" +
        load_tag());
  return s;
}

json section_solvers(Context& c) {
  json s;
  const double gamma = 1e-3;
  s["gamma_s"] = gamma;
  s["blas_libraries"] = linked_blas();
  // Full Newton matrix I - gamma J.
  const CscMatrix& J = c.sys->jacobian();
  std::vector<double> Nx(J.values.size());
  for (std::int64_t col = 0; col < J.cols; ++col)
    for (auto k = J.col_ptr[col]; k < J.col_ptr[col + 1]; ++k)
      Nx[k] = (J.row_ind[k] == col ? 1.0 : 0.0) - gamma * J.values[k];
  s["full"] = {{"size", J.rows}, {"nonzeros", J.nnz()}};
  reset_peak_rss();
  json kf = klu_run(J.rows, J.col_ptr.data(), J.row_ind.data(), Nx.data(), 0);
  kf["peak_rss_bytes"] = peak_rss_bytes();
  c.klu_full_factor_s = kf["factor_s"];
  s["full"]["klu"] = json::array({kf});
  s["full"]["klu_colamd"] =
      "not run: COLAMD filled 6x more than AMD on this graph (../shared/DESIGN.md section 2), beyond this "
      "machine's memory at the seed 002 size";
  c.say("  solvers: KLU (AMD) on the full Newton matrix (" + std::to_string(J.rows) + " states): factor " +
        fmt("%.2f", kf["factor_s"].get<double>()) + " s, fill " + fmt("%.3g", kf["factor_nonzeros"].get<double>()) + load_tag());
  Nx.clear();
  Nx.shrink_to_fit();
  // Condensed S.
  const auto S = condensed_matrix(*c.sys, gamma);
  s["condensed"] = {{"size", S.rows()}, {"nonzeros", S.nonZeros()}};
  json runs = json::array();
  for (int ord : {0, 1}) {
    json r = klu_run(S.rows(), S.outerIndexPtr(), S.innerIndexPtr(), S.valuePtr(), ord);
    r["solver"] = "KLU";
    c.say("  solvers: KLU (" + r["ordering"].get<std::string>() + ") on S: factor " + fmt("%.2f", r["factor_s"].get<double>()) +
          " s, fill " + fmt("%.3g", r["factor_nonzeros"].get<double>()) + load_tag());
    runs.push_back(r);
  }
  for (int ord : {CHOLMOD_AMD, CHOLMOD_METIS, -1}) {
    json r = cholmod_run(S, ord);
    r["solver"] = "CHOLMOD supernodal";
    if (ord == -1) c.cholmod_factor_s = r["factor_s"];
    c.say("  solvers: CHOLMOD (" + r["ordering"].get<std::string>() + ") on S: factor " +
          fmt("%.3f", r["factor_s"].get<double>()) + " s, fill " + fmt("%.3g", r["factor_nonzeros"].get<double>()) +
          load_tag());
    runs.push_back(r);
  }
  s["condensed"]["runs"] = runs;
  s["note"] =
      "factor nonzeros: L + U for KLU, L for CHOLMOD (lower triangle of S stored); S holds both triangles for KLU; "
      "the CVODE condensed solver uses CHOLMOD's default strategy";
  return s;
}

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void add_errors(json& j, const json& exact) {
  j["phase_error_deg"] = j["phase_deg"].get<double>() - exact["phase_deg"].get<double>();
  j["modulus_error_rel"] = j["Gstar_Pa"].get<double>() / exact["Gstar_Pa"].get<double>() - 1.0;
}

json cvode_point(const DemSystem& sys, double f, LinearSolver ls, const json* exact) {
  reset_peak_rss();
  const double cpu0 = thread_cpu_s();
  const FrequencyPoint p = frequency_point_time(sys, f, DynamicTestOptions{}, bench_cvode_factory(ls, 5, kStrain));
  json j{{"freq_Hz", f},
         {"linear_solver", ls == LinearSolver::klu ? "klu (full Jacobian, AMD)" : "condensed (CHOLMOD)"},
         {"rtol", 1e-6},
         {"wall_s", p.wall_s},
         {"thread_cpu_s", thread_cpu_s() - cpu0},
         {"rank", process_world().rank},
         {"Gstar_Pa", p.modulus_Pa},
         {"phase_deg", p.phase_deg},
         {"steady", p.steady},
         {"peak_rss_bytes", peak_rss_bytes()},
         {"counters", summary_json(p.summary)},
         {"load_1min", load1()}};
  if (exact) add_errors(j, *exact);
  return j;
}

// One CVODE point (condensed solver) as a work item: its JSON text, or {"error": ...} (a work
// item must not throw on another rank); cvode_item_result reads it back and rethrows there.
std::string cvode_work_item(const DemSystem& sys, double f) {
  try {
    return cvode_point(sys, f, LinearSolver::condensed, nullptr).dump();
  } catch (const std::exception& e) {
    return json{{"freq_Hz", f}, {"error", e.what()}}.dump();
  }
}

json cvode_item_result(const std::string& text, double f) {
  json j = json::parse(text);
  if (j.contains("error"))
    throw Error("bench: CVODE point at " + fmt("%g", f) + " Hz failed: " + j["error"].get<std::string>());
  return j;
}

// The 31 frequencies of a master-curve sweep: 0.01 .. 100 Hz, log-spaced (7.5 per decade).
std::vector<double> sweep_frequencies() {
  std::vector<double> f;
  for (int i = 0; i < 31; ++i) f.push_back(std::pow(10.0, -2.0 + 4.0 * i / 30.0));
  return f;
}

json section_cvode(Context& c) {
  if (c.root) exact_answers(c);
  json s;
  s["what"] = "time-domain DSR point (2 ramp + 3 steady cycles, 64 samples per cycle, last 2 read), CVODE BDF rtol 1e-6";
  json rows = json::array();
  for (std::size_t k = 0; k < c.freqs.size(); ++k) rows.push_back(nullptr);
  c.cvode_wall.assign(c.freqs.size(), -1.0);
  // The points are work items (lowest frequency, the costliest, first): over the MPI ranks when
  // started by mpirun, one after another otherwise. Errors are added on rank 0, which has the
  // frequency-domain answers.
  std::vector<std::size_t> order(c.freqs.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  auto work = [&c](std::size_t k) { return cvode_work_item(*c.sys, c.freqs[k]); };
  auto done = [&](std::size_t k, const std::string& text) {
    json j = cvode_item_result(text, c.freqs[k]);
    add_errors(j, c.exact[k]);
    c.cvode_wall[k] = j["wall_s"];
    c.say("  cvode " + fmt("%g", c.freqs[k]) + " Hz (condensed): " + fmt("%.1f", j["wall_s"].get<double>()) + " s (CPU " +
          fmt("%.1f", j["thread_cpu_s"].get<double>()) + " s, rank " + std::to_string(j["rank"].get<int>()) + "), " +
          std::to_string(j["counters"]["steps"].get<long>()) + " steps, " +
          std::to_string(j["counters"]["factorizations"].get<long>()) + " factorizations, phase error " +
          fmt("%.2e", j["phase_error_deg"].get<double>()) + " deg, peak " +
          fmt("%.2f", j["peak_rss_bytes"].get<double>() / 1e9) + " GB" + load_tag());
    rows[k] = j;
    c.report["sections"]["cvode"]["condensed"] = rows;
    c.save();
  };
  run_work_items(order, work, done, WorkQueueOptions{});
  if (!c.root) return s;
  s["condensed"] = rows;
  double lo = 1e300, hi = 0.0;
  for (double w : c.cvode_wall) lo = std::min(lo, w), hi = std::max(hi, w);
  s["cost_ratio_max_over_min"] = hi / lo;
  s["max_wall_s"] = hi;
  // KLU on the full Jacobian, measured on a 500-particle specimen at 1 Hz.
  {
    std::unique_ptr<Specimen> small;
    std::unique_ptr<DemSystem> sys500;
    const DemSystem* sp = c.sys.get();
    if (c.particles > 500) {  // a smaller bench specimen (tests) is used itself
      small = std::make_unique<Specimen>(seed002_specimen(500));
      sys500 = std::make_unique<DemSystem>(*small, seed002_bonds(), SystemOptions{});
      sp = sys500.get();
    }
    FrequencySolver fs(*sp, true);
    const auto r = fs.solve(omega_from_hz(1.0));
    const json ex{{"Gstar_Pa", std::abs(r.plate_stiffness) * modulus_factor(*sp)},
                  {"phase_deg", std::arg(r.plate_stiffness) * 180.0 / kPi}};
    json kl = cvode_point(*sp, 1.0, LinearSolver::klu, &ex);
    json cd = cvode_point(*sp, 1.0, LinearSolver::condensed, &ex);
    kl["particles"] = cd["particles"] = sp->free_particles();
    s["klu_full_500_particles_1Hz"] = {{"klu", kl}, {"condensed", cd}, {"free_particles", sp->free_particles()},
                                       {"states", sp->state_size()}};
    c.say("  cvode 1 Hz, 500 particles: KLU full " + fmt("%.1f", kl["wall_s"].get<double>()) + " s vs condensed " +
          fmt("%.1f", cd["wall_s"].get<double>()) + " s" + load_tag());
  }
  if (c.klu_full_factor_s > 0 && c.cholmod_factor_s > 0 && c.particles != 500) {
    json proj = json::array();
    for (const json& j : rows) {
      const double nf = j["counters"]["factorizations"].get<double>();
      proj.push_back({{"freq_Hz", j["freq_Hz"]},
                      {"projected_wall_s", j["wall_s"].get<double>() + nf * (c.klu_full_factor_s - c.cholmod_factor_s)}});
    }
    s["klu_full_projected"] = {
        {"how",
         "projected, not run: condensed wall + factorizations x (KLU full factor time - CHOLMOD factor time), both "
         "measured in the solvers section (KLU's refactor is ~25% cheaper than its first factor: an upper bound)"},
        {"points", proj}};
  }
  return s;
}

json section_explicit(Context& c) {
  json s;
  ExplicitOptions eo;
  eo.safety = 0.9;
  const double s0 = plate_amplitude(*c.sys, kStrain);
  const PlateInput in = [s0](double t) { return s0 * smooth_ramp(t, 2.0) * std::sin(2.0 * kPi * t); };
  auto t0 = Clock::now();
  ExplicitIntegrator ei(*c.sys, in, eo);
  s["setup_s"] = since(t0);
  const int nsteps = c.opt.quick ? 200 : 400;
  std::vector<double> y(c.sys->state_size(), 0.0);
  ei.reset(0.0, y);
  t0 = Clock::now();
  ei.advance(nsteps * ei.dt(), y);
  const double per_step = since(t0) / nsteps;
  c.explicit_step_s = per_step;
  c.explicit_dt = ei.dt();
  s["dt_s"] = ei.dt();
  s["critical_dt_s"] = ei.critical_dt();
  s["safety"] = eo.safety;
  s["measured_steps"] = nsteps;
  s["cost_per_step_s"] = per_step;
  s["load_1min"] = load1();
  s["how"] =
      "projected: measured cost per step x steps for 5 periods at dt; the explicit phase error at its stability limit "
      "is far below 0.05 deg (9e-8 deg measured on the small cubic specimen, bench/results/accuracy_study_1Hz.json), "
      "so its time at 0.05 deg is this stability-limited time";
  exact_answers(c);
  json rows = json::array();
  for (std::size_t k = 0; k < c.freqs.size(); ++k) {
    const double f = c.freqs[k];
    const double steps = 5.0 / f / ei.dt();
    json r{{"freq_Hz", f}, {"steps", steps}, {"projected_wall_s", steps * per_step}};
    if (k < c.cvode_wall.size() && c.cvode_wall[k] > 0) {
      const json& cv = c.report["sections"]["cvode"]["condensed"][k];
      const bool meets = std::abs(cv["phase_error_deg"].get<double>()) <= 0.05;
      r["implicit_wall_s"] = c.cvode_wall[k];
      r["implicit_phase_error_deg"] = cv["phase_error_deg"];
      r["implicit_meets_accuracy"] = meets;
      r["speedup_at_equal_accuracy"] = steps * per_step / c.cvode_wall[k];
    }
    c.say("  explicit " + fmt("%g", f) + " Hz: " + fmt("%.3g", steps) + " steps x " + fmt("%.3g", per_step) +
          " s = " + fmt("%.3g", steps * per_step) + " s projected" +
          (r.contains("speedup_at_equal_accuracy")
               ? ", speedup at equal accuracy " + fmt("%.3g", r["speedup_at_equal_accuracy"].get<double>())
               : std::string()));
    rows.push_back(r);
  }
  s["points"] = rows;
  s["accuracy_target_deg"] = 0.05;
  return s;
}

json section_creep(Context& c) {
  json s;
  SystemOptions o;
  o.drive = PlateDrive::loaded;
  const DemSystem sys(*c.specimen, seed002_bonds(), o);
  CreepOptions co;
  co.stress_Pa = 1e3;
  co.ramp_s = 1e-3;
  for (double t = 1e-2; t <= 1e4 * 1.0001; t *= 10.0) co.output_times_s.push_back(t);
  // Tolerance scale: the macroscopic creep strain at the end (as vedem simulate does).
  const double strain = co.stress_Pa * m0_30C().creep_compliance(1e4);
  reset_peak_rss();
  IntegratorSummary sum;
  auto t0 = Clock::now();
  const auto pts = creep_test(sys, co, bench_cvode_factory(LinearSolver::condensed, 2, strain), &sum);
  const double wall = since(t0);
  ExplicitIntegrator ei(sys, [](double) { return 0.0; }, ExplicitOptions{0.9, 0.0});
  const double steps = 1e4 / ei.dt();
  s["duration_s"] = 1e4;
  s["stress_Pa"] = co.stress_Pa;
  s["implicit"] = {{"wall_s", wall}, {"counters", summary_json(sum)}, {"peak_rss_bytes", peak_rss_bytes()},
                   {"load_1min", load1()}, {"J_end_1_per_Pa", pts.back().value}};
  s["explicit"] = {{"dt_s", ei.dt()}, {"steps", steps},
                   {"projected_wall_s", c.explicit_step_s > 0 ? steps * c.explicit_step_s : -1.0},
                   {"how", "projected: 1e4 s / dt x the cost per step measured in the explicit section"}};
  c.say("  creep 1e4 s: CVODE " + std::to_string(sum.steps) + " steps, " + fmt("%.1f", wall) + " s; explicit would need " +
        fmt("%.3g", steps) + " steps (" + fmt("%.3g", steps * c.explicit_step_s / 86400.0 / 365.0) + " years)" + load_tag());
  return s;
}

json section_scaling(Context& c) {
  json s;
  std::vector<int> counts = c.opt.scaling_particles;
  if (counts.empty()) counts = c.opt.quick ? std::vector<int>{500, 3642} : std::vector<int>{500, 3642, 15000, 60000};
  const int cvode_limit =
      c.opt.scaling_cvode_max_particles >= 0 ? c.opt.scaling_cvode_max_particles : (c.opt.quick ? 500 : 15000);
  json rows = json::array();
  std::vector<double> n_fd, t_fd, n_cv, t_cv, n_ch, t_ch;
  for (int N : counts) {
    json r;
    r["particles_requested"] = N;
    reset_peak_rss();
    auto t0 = Clock::now();
    const Specimen sp = seed002_specimen(N);
    r["specimen_s"] = since(t0);
    t0 = Clock::now();
    const DemSystem sys(sp, seed002_bonds(), SystemOptions{});
    r["system_s"] = since(t0);
    r["particles"] = sp.particles.size();
    r["free_particles"] = sys.free_particles();
    r["states"] = sys.state_size();
    // Not assembled: the frequency domain and the condensed solver never need the full Jacobian.
    r["jacobian_nonzeros"] = sys.jacobian_assembled() ? json(sys.jacobian().nnz()) : json("not assembled");
    r["system_peak_rss_bytes"] = peak_rss_bytes();
    {
      FrequencySolver fs(sys, true);
      const auto f1 = fs.solve(omega_from_hz(1.0));  // includes the CHOLMOD analysis
      const auto f2 = fs.solve(omega_from_hz(1.0));
      r["frequency"] = {{"first_wall_s", f1.wall_s}, {"wall_s", f2.wall_s}, {"factor_s", f2.factor_s},
                        {"solve_s", f2.solve_s}, {"iterations", f2.iterations},
                        {"relative_residual", f2.relative_residual}, {"factor_nonzeros", f2.factor_nonzeros},
                        {"matrix_nonzeros", fs.matrix_nonzeros()},
                        {"fill_ratio", f2.factor_nonzeros / (0.5 * (fs.matrix_nonzeros() + sys.dof()))},
                        {"peak_rss_bytes", peak_rss_bytes()}, {"load_1min", load1()}};
      n_fd.push_back(sp.particles.size());
      t_fd.push_back(f2.wall_s);
    }
    {
      CondensedSolver cs(sys);
      t0 = Clock::now();
      cs.factor(1e-3);
      const double first = since(t0);
      t0 = Clock::now();
      cs.factor(2e-3);
      r["condensed_factor"] = {{"first_s", first}, {"refactor_s", since(t0)}, {"factor_nonzeros", cs.factor_nonzeros()},
                               {"matrix_nonzeros_lower", cs.condensed_nonzeros()},
                               {"fill_ratio", cs.factor_nonzeros() / cs.condensed_nonzeros()},
                               {"load_1min", load1()}};
      n_ch.push_back(sp.particles.size());
      t_ch.push_back(r["condensed_factor"]["refactor_s"]);
    }
    std::string cv_note;
    if (N <= cvode_limit) {
      json cv;
      if (N == c.particles && !c.cvode_wall.empty()) {
        for (std::size_t k = 0; k < c.freqs.size(); ++k)
          if (c.freqs[k] == 1.0) cv = c.report["sections"]["cvode"]["condensed"][k];
      }
      if (cv.is_null()) cv = cvode_point(sys, 1.0, LinearSolver::condensed, nullptr);
      r["cvode_1Hz"] = cv;
      n_cv.push_back(sp.particles.size());
      t_cv.push_back(cv["wall_s"]);
      cv_note = ", CVODE 1 Hz " + fmt("%.1f", cv["wall_s"].get<double>()) + " s";
    } else {
      r["cvode_1Hz"] = "not run (a time-domain point at this size exceeds the benchmark's budget): frequency domain and "
                       "condensed factorization only";
    }
    r["peak_rss_bytes"] = peak_rss_bytes();
    c.say("  scaling " + std::to_string(sp.particles.size()) + " particles (" + std::to_string(sys.state_size()) +
          " states): frequency " + fmt("%.2f", r["frequency"]["wall_s"].get<double>()) + " s, condensed refactor " +
          fmt("%.2f", r["condensed_factor"]["refactor_s"].get<double>()) + " s (fill " +
          fmt("%.1f", r["condensed_factor"]["fill_ratio"].get<double>()) + "x)" + cv_note + ", peak " +
          fmt("%.2f", r["peak_rss_bytes"].get<double>() / 1e9) + " GB" + load_tag());
    rows.push_back(r);
    s["points"] = rows;
    c.report["sections"]["scaling"] = s;
    c.save();
  }
  s["points"] = rows;
  s["exponent_frequency_domain"] = fitted_exponent(n_fd, t_fd);
  s["exponent_condensed_factor"] = fitted_exponent(n_ch, t_ch);
  s["exponent_cvode_1Hz"] = fitted_exponent(n_cv, t_cv);
  s["note"] =
      "exponents: least-squares slope of log time over log particle count. The fill ratio (factor nonzeros over "
      "matrix nonzeros) grows with N as 3D nested-dissection fill does (separators ~ N^(2/3)): past the sizes where "
      "factor time dominates the point, the next solver option is a Krylov solver preconditioned by an incomplete "
      "or coarse factorization (for the frequency domain: GMRES with a reused or incomplete Cholesky of P).";
  return s;
}

json section_sweep(Context& c) {
  json s;
  const std::vector<double> f = sweep_frequencies();
  for (bool reuse : {false, true}) {
    FrequencySolverOptions fo;
    fo.reuse_factor = reuse;
    auto t0 = Clock::now();
    FrequencySolver fs(*c.sys, true, fo);
    double worst = 0.0;
    int iterations = 0;
    for (double x : f) {
      const auto r = fs.solve(omega_from_hz(x));
      worst = std::max(worst, r.relative_residual);
      iterations += r.iterations;
    }
    const double w = since(t0);
    s[reuse ? "frequency_domain_reuse_factor" : "frequency_domain"] = {
        {"wall_s", w}, {"factorizations", fs.factorizations()}, {"gmres_iterations", iterations},
        {"worst_relative_residual", worst}, {"load_1min", load1()}};
    c.say("  sweep: 31 points in the frequency domain" + std::string(reuse ? " (factor reused)" : "") + ": " +
          fmt("%.1f", w) + " s, " + std::to_string(fs.factorizations()) + " factorizations" + load_tag());
  }
  s["points"] = 31;
  s["range_Hz"] = {0.01, 100.0};
  if (!c.cvode_wall.empty()) {
    double mean = 0.0;
    for (double w : c.cvode_wall) mean += w / c.cvode_wall.size();
    s["cvode_projected_wall_s"] = 31 * mean;
    s["cvode_how"] = "projected: 31 x the mean CVODE point time of the cvode section (points run one after another); "
                     "the cvode_sweep section measures it";
  }
  return s;
}

// The 31-point master-curve sweep in the time domain, measured: every point a CVODE run as in the
// cvode section, the points work items over the MPI ranks (one after another without MPI). The
// sweep's wall time runs from the first item handed out to the last result back on rank 0 (the
// specimen and system, built once per process before the sections, are outside it and reported).
// The errors against the frequency-domain answers are computed afterwards, outside the timing.
json section_cvode_sweep(Context& c) {
  json s;
  const std::vector<double> f = sweep_frequencies();
  s["what"] = "31 CVODE DSR points 0.01 .. 100 Hz (as the cvode section: condensed solver, rtol 1e-6, 2 ramp + 3 "
              "steady cycles), spread over the MPI ranks, lowest frequency first";
  json rows = json::array();
  for (std::size_t k = 0; k < f.size(); ++k) rows.push_back(nullptr);
  std::vector<std::size_t> order(f.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  const auto t0 = Clock::now();
  auto work = [&](std::size_t k) { return cvode_work_item(*c.sys, f[k]); };
  auto done = [&](std::size_t k, const std::string& text) {
    rows[k] = cvode_item_result(text, f[k]);
    c.say("  cvode_sweep " + fmt("%.4g", f[k]) + " Hz: " + fmt("%.1f", rows[k]["wall_s"].get<double>()) + " s (rank " +
          std::to_string(rows[k]["rank"].get<int>()) + "), " + std::to_string(rows[k]["counters"]["steps"].get<long>()) +
          " steps, sweep at " + fmt("%.0f", since(t0)) + " s" + load_tag());
    c.report["sections"]["cvode_sweep"]["points"] = rows;
    c.save();
  };
  run_work_items(order, work, done, WorkQueueOptions{});
  if (!c.root) return s;
  const double wall = since(t0);
  FrequencySolverOptions fo;
  fo.reuse_factor = true;
  FrequencySolver fs(*c.sys, true, fo);
  const double mf = modulus_factor(*c.sys);
  double worst_phase = 0.0, worst_modulus = 0.0, cpu = 0.0, slowest = 0.0;
  long steps = 0;
  for (std::size_t k = 0; k < f.size(); ++k) {
    const auto r = fs.solve(omega_from_hz(f[k]));
    add_errors(rows[k], json{{"Gstar_Pa", std::abs(r.plate_stiffness) * mf},
                             {"phase_deg", std::arg(r.plate_stiffness) * 180.0 / kPi}});
    worst_phase = std::max(worst_phase, std::abs(rows[k]["phase_error_deg"].get<double>()));
    worst_modulus = std::max(worst_modulus, std::abs(rows[k]["modulus_error_rel"].get<double>()));
    cpu += rows[k]["thread_cpu_s"].get<double>();
    slowest = std::max(slowest, rows[k]["wall_s"].get<double>());
    steps += rows[k]["counters"]["steps"].get<long>();
  }
  s["points"] = rows;
  s["ranks"] = process_world().size;
  s["sweep_wall_s"] = wall;
  s["target_wall_s"] = 300.0;
  s["target_met"] = wall < 300.0;
  s["sum_point_cpu_s"] = cpu;
  s["slowest_point_wall_s"] = slowest;
  s["total_steps"] = steps;
  s["max_abs_phase_error_deg"] = worst_phase;
  s["max_abs_modulus_error_rel"] = worst_modulus;
  s["specimen_build_s_per_process"] = c.report["specimen"]["build_s"];
  c.say("  cvode_sweep: 31 points on " + std::to_string(process_world().size) + " rank(s) in " + fmt("%.1f", wall) +
        " s (target 300 s), point CPU " + fmt("%.1f", cpu) + " s in all, worst phase error " +
        fmt("%.2e", worst_phase) + " deg" + load_tag());
  return s;
}

}  // namespace

void BenchOptions::validate() const {
  if (out_dir.empty()) throw Error("bench: --out must name a directory");
  for (const auto& name : sections)
    if (std::find(kSections.begin(), kSections.end(), name) == kSections.end())
      throw Error("bench: section \"" + name +
                  "\" is not one of frequency, solvers, cvode, explicit, creep, sweep, cvode_sweep, scaling");
  if (specimen_particles != 0 && specimen_particles < 50)
    throw Error("bench: specimen particle count " + std::to_string(specimen_particles) + " must be at least 50 (or 0: the default)");
  for (int n : scaling_particles)
    if (n < 50) throw Error("bench: scaling particle count " + std::to_string(n) + " must be at least 50");
}

double peak_rss_bytes() {
  const std::string v = first_line_with("/proc/self/status", "VmHWM");
  return v.empty() ? -1.0 : std::atof(v.c_str()) * 1024.0;  // "123 kB"
}

void reset_peak_rss() {
  std::ofstream o("/proc/self/clear_refs");
  if (o) o << "5";
}

BenchRun run_bench(const BenchOptions& options) {
  options.validate();
  const bool root = process_world().rank == 0;
  if (root) std::filesystem::create_directories(options.out_dir);
  const auto t0 = Clock::now();
  BenchRun run;
  json& rep = run.report;
  rep["version"] = kVersion;
  rep["machine"] = machine_json();
  rep["load_1min_start"] = load1();
  rep["quick"] = options.quick;
  rep["status"] = "running";
  Context c(options, rep);
  c.root = root;
  c.particles = options.specimen_particles > 0 ? options.specimen_particles : (options.quick ? 500 : 3642);
  c.freqs = options.quick ? std::vector<double>{1.0, 100.0} : std::vector<double>{0.01, 0.1, 1.0, 10.0, 100.0};
  auto ts = Clock::now();
  c.specimen = std::make_unique<Specimen>(seed002_specimen(c.particles));
  c.sys = std::make_unique<DemSystem>(*c.specimen, seed002_bonds(), SystemOptions{});
  rep["specimen"] = {{"what", "seed 002 random Laguerre specimen (seed 1), cell diameters 0.35-0.40 mm"},
                     {"particles", c.specimen->particles.size()},
                     {"diameter_m", c.specimen->diameter_m},
                     {"height_m", c.specimen->height_m},
                     {"free_particles", c.sys->free_particles()},
                     {"contacts", c.sys->contacts().size()},
                     {"states", c.sys->state_size()},
                     {"jacobian_nonzeros", "not assembled (yet): set at the end if a section assembled it"},
                     {"law", "seed 002 M-0 at 30 C, 9-element GK, delta 1.91, alpha 1, rigid plates"},
                     {"strain", kStrain},
                     {"build_s", since(ts)}};
  c.say("vedem bench" + std::string(options.quick ? " --quick" : "") + ": " +
        std::to_string(c.specimen->particles.size()) + " particles, " + std::to_string(c.sys->state_size()) +
        " states" + load_tag());
  c.save();
  for (const std::string& name : kSections) {
    const bool wanted = options.sections.empty()
                            ? (!options.quick || kQuickSections.count(name))
                            : std::find(options.sections.begin(), options.sections.end(), name) != options.sections.end();
    if (!wanted) continue;
    // Under MPI the other ranks take part in the sections with work items (cvode, cvode_sweep) only.
    if (!root && name != "cvode" && name != "cvode_sweep") continue;
    c.say(name + ":");
    const auto t1 = Clock::now();
    const double l0 = load1();
    json s;
    if (name == "frequency") s = section_frequency(c);
    else if (name == "solvers") s = section_solvers(c);
    else if (name == "cvode") s = section_cvode(c);
    else if (name == "explicit") s = section_explicit(c);
    else if (name == "creep") s = section_creep(c);
    else if (name == "scaling") s = section_scaling(c);
    else if (name == "sweep") s = section_sweep(c);
    else if (name == "cvode_sweep") s = section_cvode_sweep(c);
    s["section_wall_s"] = since(t1);
    s["load_1min_start"] = l0;
    s["load_1min_end"] = load1();
    rep["sections"][name] = s;
    c.save();
  }
  if (c.sys->jacobian_assembled()) rep["specimen"]["jacobian_nonzeros"] = c.sys->jacobian().nnz();
  else rep["specimen"]["jacobian_nonzeros"] = "not assembled (no section ran on the full Jacobian)";
  run.wall_s = since(t0);
  rep["wall_s"] = run.wall_s;
  rep["load_1min_end"] = load1();
  rep["ranks"] = process_world().size;
  rep["status"] = "complete";
  c.save();
  return run;
}

}  // namespace vedem
