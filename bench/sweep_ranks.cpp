// bench_sweep_ranks: wall time of one DSR sweep run by `vedem simulate` on 1 process and with
// `mpirun -n R` (speedup T1 / TR, efficiency speedup / R), whether the results agree (1e-12
// relative), and the time projected for 64 ranks from the measured per-item costs.
// The sweep: the seed 002 random specimen (3642 particles by default, --particles to shrink it),
// M-0 GK law at 30 C, --points log-spaced frequencies from 0.01 to 1000 Hz (31 by default), the
// [integrator] kind of --integrator (frequency: one exact steady-state solve per point; cvode:
// time domain, --cycles steady cycles). Run from the repository root (the material file is
// examples/materials/seed002_M-0_30C_gk.toml). Results: --json FILE (default
// bench/results/sweep_ranks.json), with the machine load (/proc/loadavg) before and after.
// --repeats N alternates the two runs N times and reports the shortest of each.
//
// Projection to P ranks: every rank builds the specimen and system once (the measured build
// time B), then rank 0 hands the items out in the run's order (lowest frequency first) to the
// first free rank: a list schedule of the measured item costs c_i on P workers,
//   T_P = B + max over ranks of the sum of its items' costs,
// plus the measured 1-rank overhead (T1 - B - sum c_i: reading, writing, starting). With fewer
// items than ranks T_P is B + the costliest item: more ranks do not help a 31-point sweep past 31.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "vedem/io/atomic_file.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string loadavg() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

// CPU time (user + system) of the finished child processes so far [s].
double children_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  return u.ru_utime.tv_sec + 1e-6 * u.ru_utime.tv_usec + u.ru_stime.tv_sec +
         1e-6 * u.ru_stime.tv_usec;
}

double last_cpu_s = 0.0;  // CPU time of the last run_timed command (all its processes)

double run_timed(const std::string& cmd) {
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = children_cpu_s();
  const int rc = std::system(cmd.c_str());
  last_cpu_s = children_cpu_s() - c0;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!WIFEXITED(rc) || WEXITSTATUS(rc) != 0) {
    std::cerr << "bench_sweep_ranks: command failed: " << cmd << "\n";
    std::exit(1);
  }
  return s;
}

json read_json(const fs::path& p) { return json::parse(vedem::io::read_text_file(p.string())); }

// List schedule: items in order, each to the rank that is free first; returns the makespan.
double list_schedule(const std::vector<double>& costs, int ranks) {
  std::vector<double> busy(static_cast<std::size_t>(ranks), 0.0);
  for (double c : costs) *std::min_element(busy.begin(), busy.end()) += c;
  return *std::max_element(busy.begin(), busy.end());
}

}  // namespace

int main(int argc, char** argv) {
  int particles = 3642, points = 31, ranks = 2, cycles = 3, repeats = 1;
  std::string integrator = "frequency", out_json = "bench/results/sweep_ranks.json";
  std::string material = "examples/materials/seed002_M-0_30C_gk.toml";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "bench_sweep_ranks: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--particles")
      particles = std::stoi(next());
    else if (a == "--points")
      points = std::stoi(next());
    else if (a == "--ranks")
      ranks = std::stoi(next());
    else if (a == "--integrator")
      integrator = next();
    else if (a == "--cycles")
      cycles = std::stoi(next());
    else if (a == "--repeats")
      repeats = std::max(1, std::stoi(next()));
    else if (a == "--json")
      out_json = next();
    else if (a == "--material")
      material = next();
    else {
      std::cerr << "usage: bench_sweep_ranks [--particles N] [--points N] [--ranks R] "
                   "[--integrator frequency|cvode]"
                   " [--cycles N] [--repeats N] [--json FILE] [--material FILE]\n";
      return 2;
    }
  }
  const fs::path vedem = fs::read_symlink("/proc/self/exe").parent_path() / "vedem";
  if (!fs::exists(vedem) || !fs::exists(material)) {
    std::cerr << "bench_sweep_ranks: needs " << vedem << " and " << material
              << " (run from the repository root)\n";
    return 2;
  }
  const fs::path dir =
      fs::temp_directory_path() / ("vedem_bench_sweep_ranks_" + std::to_string(::getpid()));
  fs::create_directories(dir);

  // The seed 002 specimen: 8 mm x 2 mm, 3642 particles of 0.35-0.40 mm; a smaller one keeps the
  // particle size and shrinks the diameter (same height) in proportion to the particle count.
  const double diameter_m = 8e-3 * std::sqrt(static_cast<double>(particles) / 3642.0);
  std::ostringstream f;
  f.precision(6);
  f << "[";
  for (int k = 0; k < points; ++k)
    f << (k ? ", " : "") << std::pow(10.0, -2.0 + 5.0 * k / std::max(1, points - 1));
  f << "]";
  std::ostringstream sc;
  sc.precision(9);
  sc << "[specimen]\nkind = \"random\"\ndiameter_m = " << diameter_m
     << "\nheight_m = 2e-3\nparticles = " << particles
     << "\ndiameter_min_m = 0.35e-3\ndiameter_max_m = 0.40e-3\nseed = 1\ndensity_kg_m3 = 2000.0\n"
     << "[material]\nfile = \"" << fs::absolute(material).string()
     << "\"\ndelta = 1.91\nalpha = 1.0\n"
     << "[test]\nkind = \"dsr\"\nfreq_Hz = " << f.str() << "\nstrain = 5e-5\ntemp_C = 30.0\n"
     << (integrator == "cvode" ? "cycles = " + std::to_string(cycles) + "\nramp_cycles = 2\n"
                               : std::string())
     << "[integrator]\nkind = \"" << integrator << "\"\n"
     << (integrator == "cvode" ? "linear_solver = \"condensed\"\n" : "");
  const fs::path scenario = dir / "sweep.toml";
  vedem::io::write_file_atomic(scenario.string(), sc.str());

  json r;
  r["what"] = "wall time of a " + std::to_string(points) + "-point DSR sweep (" + integrator +
              "), " + std::to_string(particles) +
              "-particle random specimen, 1 process vs mpirun -n " + std::to_string(ranks);
  r["scenario"] = sc.str();
  // --repeats N: 1 process and R ranks alternate N times (the machine's other load changes over
  // minutes); the figures use the shortest time of each (the least disturbed run), all are kept.
  const std::string quiet = " --quiet > " + (dir / "log.txt").string() + " 2>&1";
  json t1s = json::array(), trs = json::array(), m1s = json::array(), loads = json::array();
  json cpu1s = json::array(), cpurs = json::array();
  double t1 = 0.0, tr = 0.0, m1 = 0.0;
  for (int rep = 0; rep < repeats; ++rep) {
    fs::remove_all(dir / "r1");
    fs::remove_all(dir / "rR");
    const std::string l0 = loadavg();
    std::cerr << "bench_sweep_ranks: 1 process ... (load " << l0 << ")\n";
    const double a = run_timed(vedem.string() + " simulate " + scenario.string() + " --out " +
                               (dir / "r1").string() + quiet);
    cpu1s.push_back(last_cpu_s);
    const std::string l1 = loadavg();
    std::cerr << "bench_sweep_ranks: " << a << " s; " << ranks << " ranks ... (load " << l1
              << ")\n";
    const double b = run_timed(
        "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe "
        "--allow-run-as-root -n " +
        std::to_string(ranks) + " " + vedem.string() + " simulate " + scenario.string() +
        " --out " + (dir / "rR").string() + quiet);
    cpurs.push_back(last_cpu_s);
    std::cerr << "bench_sweep_ranks: " << b << " s; mpirun -n 1 ... (load " << loadavg() << ")\n";
    fs::remove_all(dir / "m1");
    const double m = run_timed(
        "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe "
        "--allow-run-as-root -n 1 " +
        vedem.string() + " simulate " + scenario.string() + " --out " + (dir / "m1").string() +
        quiet);
    std::cerr << "bench_sweep_ranks: " << m << " s (load " << loadavg() << ")\n";
    t1s.push_back(a);
    trs.push_back(b);
    m1s.push_back(m);
    m1 = rep == 0 ? m : std::min(m1, m);
    loads.push_back({l0, l1, loadavg()});
    t1 = rep == 0 ? a : std::min(t1, a);
    tr = rep == 0 ? b : std::min(tr, b);
  }
  r["load_before"] = loads[0][0];
  r["load_between"] = loads[0][1];
  r["load_after"] = loads.back()[2];
  r["repeats"] = repeats;
  r["wall_s_1_process_all"] = t1s;
  r["wall_s_ranks_all"] = trs;
  // mpirun -n 1: one rank, so the serial run (no MPI), but started by mpirun, which binds it to
  // one core: the fair 1-rank reference (a plain process lets OpenBLAS start threads that spin
  // on the loaded cores).
  r["cpu_s_1_process_all"] = cpu1s;
  r["cpu_s_ranks_all"] = cpurs;
  // CPU efficiency: the CPU time of the 1-process run over that of the R-rank run (1: distributing
  // cost nothing; it does not depend on the other jobs' load as wall time does).
  r["cpu_efficiency"] = cpu1s[0].get<double>() / cpurs[0].get<double>();
  r["wall_s_mpirun_1"] = m1;
  r["wall_s_mpirun_1_all"] = m1s;
  r["speedup_vs_mpirun_1"] = m1 / tr;
  r["efficiency_vs_mpirun_1"] = m1 / tr / ranks;
  r["load_per_repeat"] = loads;
  const json s1 = read_json(dir / "r1" / "summary.json"),
             sr = read_json(dir / "rR" / "summary.json");
  double worst = 0.0;
  for (std::size_t i = 0; i < s1["results"].size(); ++i) {
    const double a = s1["results"][i]["Gstar_Pa"], b = sr["results"][i]["Gstar_Pa"];
    const double pa = s1["results"][i]["phase_deg"], pb = sr["results"][i]["phase_deg"];
    worst = std::max({worst, std::abs(b / a - 1.0), std::abs(pb / pa - 1.0)});
  }
  // Per-item costs in hand-out order (lowest frequency first), from the 1-process run.
  std::vector<std::pair<double, double>> fc, cpu_items;
  for (const auto& e : fs::directory_iterator(dir / "r1" / "items")) {
    const json it = read_json(e.path());
    fc.emplace_back(it["inputs"]["freq_Hz"].get<double>(), it["wall_s"].get<double>());
    cpu_items.emplace_back(it["inputs"]["freq_Hz"].get<double>(), it.value("cpu_s", 0.0));
  }
  std::sort(cpu_items.begin(), cpu_items.end());
  std::sort(fc.begin(), fc.end());
  std::vector<double> costs;
  double sum = 0.0;
  json per_item = json::array();
  for (const auto& [fr, c] : fc) {
    costs.push_back(c);
    sum += c;
    per_item.push_back({{"freq_Hz", fr}, {"wall_s", c}});
  }
  for (std::size_t k = 0; k < cpu_items.size() && k < per_item.size(); ++k)
    per_item[k]["cpu_s"] = cpu_items[k].second;
  const double build =
      s1["specimen"]["build_wall_s"].get<double>() + s1["system"]["assembly_wall_s"].get<double>();
  const double overhead = std::max(0.0, t1 - build - sum);
  json proj = json::array();
  for (int p : {1, 2, 4, 8, 16, 32, 64}) {
    const double tp = build + list_schedule(costs, p) + overhead;
    proj.push_back({{"ranks", p},
                    {"projected_wall_s", tp},
                    {"speedup", t1 / tp},
                    {"efficiency", t1 / tp / p}});
  }
  // On dedicated cores an item takes about its CPU time: the same projection from the CPU costs
  // (build counted as wall time, as measured).
  std::vector<double> cpu_costs;
  for (const auto& fcpu : cpu_items) cpu_costs.push_back(fcpu.second);
  json proj_cpu = json::array();
  double cpu_sum = 0.0;
  for (double c : cpu_costs) cpu_sum += c;
  for (int p : {1, 2, 4, 8, 16, 32, 64})
    proj_cpu.push_back({{"ranks", p}, {"projected_wall_s", build + list_schedule(cpu_costs, p)}});
  r["items_cpu_sum_s"] = cpu_sum;
  r["projection_dedicated_cores"] = {
      {"how", "as projection, with each item's CPU time as its cost (a core to itself)"},
      {"points", proj_cpu}};
  r["particles"] = particles;
  r["points"] = points;
  r["integrator"] = integrator;
  r["state_size"] = s1["system"]["state_size"];
  r["wall_s_1_process"] = t1;
  r["wall_s_ranks"] = tr;
  r["ranks"] = ranks;
  r["speedup"] = t1 / tr;
  r["efficiency"] = t1 / tr / ranks;
  r["max_rel_difference"] = worst;
  r["build_and_assembly_s"] = build;
  r["items_sum_s"] = sum;
  r["overhead_1_process_s"] = overhead;
  r["per_item"] = per_item;
  r["projection"] = {{"how",
                      "T_P = build + list schedule of the measured item costs on P ranks (lowest "
                      "frequency first) + the 1-process overhead"},
                     {"points", proj}};
  r["note"] =
      "measured on a 2-core machine shared with other jobs (see load_*): not reference timings";
  fs::create_directories(
      fs::path(out_json).parent_path().empty() ? "." : fs::path(out_json).parent_path());
  vedem::io::write_file_atomic(out_json, r.dump(2) + "\n");
  std::printf(
      "sweep %d points x %d particles (%s): 1 process %.2f s, %d ranks %.2f s, speedup %.2f, "
      "efficiency %.2f, "
      "max rel diff %.2g; projected 64 ranks %.2f s; mpirun -n 1 %.2f s (speedup %.2f); load %s -> "
      "%s\n",
      points, particles, integrator.c_str(), t1, ranks, tr, t1 / tr, t1 / tr / ranks, worst,
      proj.back()["projected_wall_s"].get<double>(), m1, m1 / tr,
      r["load_before"].get<std::string>().c_str(), r["load_after"].get<std::string>().c_str());
  fs::remove_all(dir);
  return 0;
}
