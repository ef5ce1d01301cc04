// Work distribution of `vedem simulate`: the same sweep serial, on 2 threads and on 2 MPI ranks
// (mpirun -n 2 --oversubscribe, allowed to run as root) gives the same results; an ensemble
// ([specimen] seeds) reports mean, standard deviation and range per frequency; a batch of
// scenarios on 2 ranks equals the serial batch; SIGTERM to rank 0 stops a 2-rank run cleanly (rank
// 0 halts the others) and --resume finishes it with the results of an uninterrupted run. The MPI
// cases ([mpi]) fail when vedem was built without MPI or mpirun is missing (program.hpp); a build
// without MPI leaves them out of CTest.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "program.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/run/work_queue.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

using vedem::testing::sh;
using vedem::testing::vedem_program;

json summary(const fs::path& out) {
  return json::parse(vedem::io::read_text_file((out / "summary.json").string()));
}

// Every result of b equals a's to 1e-12 relative: each item is deterministic and independent, and
// results travel as JSON text with round-trip doubles, so the process or thread that computed an
// item cannot change it (1e-12 leaves room only for non-associative library reductions).
void same_results(const json& a, const json& b, const std::string& mod) {
  REQUIRE(a["results"].size() == b["results"].size());
  for (std::size_t i = 0; i < a["results"].size(); ++i) {
    const json &x = a["results"][i], &y = b["results"][i];
    CHECK(x["freq_Hz"] == y["freq_Hz"]);
    CHECK(x.value("seed", 0) == y.value("seed", 0));
    CHECK(std::abs(y[mod].get<double>() / x[mod].get<double>() - 1.0) <= 1e-12);
    CHECK(std::abs(y["phase_deg"].get<double>() - x["phase_deg"].get<double>()) <=
          1e-12 * std::abs(x["phase_deg"].get<double>()));
  }
}

std::string mat() {
  return std::string(VEDEM_SOURCE_DIR) + "/examples/materials/seed002_M-0_30C_gk.toml";
}

// A /proc file whole ("" when it cannot be read: the process ended); /proc sizes read as 0.
std::string read_proc(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return in ? o.str() : std::string();
}

// The child process of `parent` that MPI started as rank 0, or -1.
pid_t rank0_child(pid_t parent) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string stat = read_proc(e.path() / "stat");
    // /proc/PID/stat: "pid (comm) state ppid ...", comm may hold spaces: read after the last ')'.
    const auto close_paren = stat.rfind(')');
    if (close_paren == std::string::npos) continue;
    char state = 0;
    long ppid = -1;
    if (std::sscanf(stat.c_str() + close_paren + 1, " %c %ld", &state, &ppid) != 2 ||
        ppid != parent)
      continue;
    const std::string env = read_proc(e.path() / "environ");
    const std::string key = std::string("OMPI_COMM_WORLD_RANK=0") + '\0';
    if (env.find(std::string(1, '\0') + key) != std::string::npos || env.rfind(key, 0) == 0)
      return static_cast<pid_t>(std::stol(name));
  }
  return -1;
}

// mpirun as root with 2 ranks on 2 cores or fewer.
const char* kMpiEnv =
    // Open MPI keeps some memory to the end: under the sanitizers leak reports would fail the run.
    "ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0 "
    "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
    "OMPI_MCA_rmaps_base_oversubscribe=1 ";
const char* kMpirun = "mpirun --oversubscribe --allow-run-as-root -n 2 ";

// The item files of a run directory: id -> text.
std::map<std::string, std::string> item_files(const fs::path& out) {
  std::map<std::string, std::string> m;
  if (!fs::exists(out / "items")) return m;
  for (const auto& e : fs::directory_iterator(out / "items"))
    if (e.path().extension() == ".json")
      m[e.path().stem().string()] = vedem::io::read_text_file(e.path().string());
  return m;
}

std::size_t count_ext(const fs::path& d, const std::string& ext) {
  std::size_t n = 0;
  if (fs::exists(d))
    for (const auto& e : fs::directory_iterator(d)) n += e.path().extension() == ext ? 1 : 0;
  return n;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("vedem_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// An ensemble of 3 random specimens x 5 frequencies (frequency domain, exact steady state), written
// into dir; its path.
std::string ensemble_scenario(const fs::path& dir) {
  const std::string sc = (dir / "ens.toml").string();
  vedem::io::write_file_atomic(
      sc,
      "[specimen]\nkind = \"random\"\nparticles = 120\ndiameter_m = 1.6e-3\nheight_m = "
      "0.8e-3\npacking_fraction = 0.5\n"
      "diameter_min_m = 1.6e-4\ndiameter_max_m = 2.4e-4\nseeds = [11, 12, 13]\n[material]\nfile = "
      "\"" +
          mat() +
          "\"\n[test]\nkind = \"dsr\"\nfreq_Hz = [0.01, 0.1, 1.0, 10.0, 100.0]\ntemp_C = 30.0\n"
          "[integrator]\nkind = \"frequency\"\n");
  return sc;
}

}  // namespace

TEST_CASE("vedem simulate: serial and 2 threads give the same sweep and ensemble", "[cli]") {
  const std::string vedem = vedem_program();
  const fs::path dir = fresh_dir("threads");
  const std::string sc = ensemble_scenario(dir);
  const std::string q = " --quiet >" + (dir / "log.txt").string() + " 2>&1";
  REQUIRE(sh(vedem + " simulate " + sc + " --out " + (dir / "serial").string() + q) == 0);
  REQUIRE(sh(vedem + " simulate " + sc + " --out " + (dir / "threads").string() + " --threads 2" +
             q) == 0);
  const json s = summary(dir / "serial"), t = summary(dir / "threads");
  same_results(s, t, "Gstar_Pa");
  CHECK(t["work"]["threads"] == 2);

  // The ensemble: one row per frequency over the 3 specimens, checked against the results.
  REQUIRE(s["results"].size() == 15);
  const json& pts = s["ensemble"]["points"];
  REQUIRE(pts.size() == 5);
  for (std::size_t q5 = 0; q5 < 5; ++q5) {
    double g[3], sum = 0.0;
    for (int k = 0; k < 3; ++k) {
      g[k] = s["results"][k * 5 + q5]["Gstar_Pa"];
      CHECK(s["results"][k * 5 + q5]["seed"] == 11 + k);
      sum += g[k];
    }
    const double mean = sum / 3.0;
    double ss = 0.0;
    for (double x : g) ss += (x - mean) * (x - mean);
    const json& G = pts[q5]["Gstar_Pa"];
    CHECK(pts[q5]["specimens"] == 3);
    // Sums of three numbers in another order: round-off only.
    CHECK(G["mean"].get<double>() == Approx(mean).epsilon(1e-14));
    CHECK(G["std"].get<double>() == Approx(std::sqrt(ss / 2.0)).epsilon(1e-10));
    CHECK(G["min"].get<double>() == std::min({g[0], g[1], g[2]}));
    CHECK(G["max"].get<double>() == std::max({g[0], g[1], g[2]}));
    CHECK(G["std"].get<double>() > 0.0);  // different specimens differ
    CHECK(pts[q5].contains("delta_for_macro"));
  }
  CHECK(fs::exists(dir / "serial" / "ensemble.csv"));
  fs::remove_all(dir);
}

TEST_CASE("vedem simulate: 2 MPI ranks give the serial sweep and ensemble", "[cli][mpi]") {
  const std::string vedem = vedem_program();
  vedem::testing::require_mpi();
  const fs::path dir = fresh_dir("mpi");
  const std::string sc = ensemble_scenario(dir);
  const std::string q = " --quiet >" + (dir / "log.txt").string() + " 2>&1";
  REQUIRE(sh(vedem + " simulate " + sc + " --out " + (dir / "serial").string() + q) == 0);
  REQUIRE(sh(std::string(kMpiEnv) + kMpirun + vedem + " simulate " + sc + " --out " +
             (dir / "mpi").string() + q) == 0);
  const json s = summary(dir / "serial"), m = summary(dir / "mpi");
  CHECK(m["work"]["ranks"] == 2);
  same_results(s, m, "Gstar_Pa");
  // Both ranks computed items (dynamic hand-out: rank 1 asks first, rank 0's thread takes the
  // next).
  int on_rank1 = 0;
  for (const auto& e : fs::directory_iterator(dir / "mpi" / "items"))
    on_rank1 += json::parse(vedem::io::read_text_file(e.path().string()))["rank"] == 1;
  CHECK(on_rank1 > 0);
  CHECK(on_rank1 < 15);
  // The ensemble figures from results equal to 1e-12: mean, min, max to 1e-12 relative; the
  // standard deviation, a difference of nearly equal numbers, to 1e-12 of the mean.
  const json &ps = s["ensemble"]["points"], &pm = m["ensemble"]["points"];
  REQUIRE(ps.size() == 5);
  REQUIRE(pm.size() == ps.size());
  for (std::size_t k = 0; k < ps.size(); ++k)
    for (const char* key : {"Gstar_Pa", "phase_deg", "delta_for_macro"}) {
      const json &a = ps[k][key], &b = pm[k][key];
      const double mean = a["mean"].get<double>();
      for (const char* st : {"mean", "min", "max"})
        CHECK(std::abs(b[st].get<double>() / a[st].get<double>() - 1.0) <= 1e-12);
      CHECK(std::abs(b["std"].get<double>() - a["std"].get<double>()) <= 1e-12 * std::abs(mean));
    }
  fs::remove_all(dir);
}

TEST_CASE("vedem simulate: a batch of scenarios on 2 MPI ranks equals the serial batch",
          "[cli][mpi][batch]") {
  const std::string vedem = vedem_program();
  vedem::testing::require_mpi();
  const fs::path dir =
      fs::temp_directory_path() / ("vedem_test_mpi_batch_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string spec =
      "[specimen]\nkind = \"cubic\"\ndiameter_m = 1.6e-3\nheight_m = 0.8e-3\nradius_m = 1e-4\n"
      "density_kg_m3 = 2000.0\n[material]\nfile = \"" +
      mat() + "\"\n";
  vedem::io::write_file_atomic((dir / "dsr.toml").string(),
                               spec +
                                   "[test]\nkind = \"dsr\"\nfreq_Hz = [0.1, 1.0, 10.0, "
                                   "100.0]\n[integrator]\nkind = \"frequency\"\n");
  vedem::io::write_file_atomic((dir / "axial.toml").string(),
                               spec +
                                   "[test]\nkind = \"uniaxial\"\nfreq_Hz = [0.3, 3.0, "
                                   "30.0]\n[integrator]\nkind = \"frequency\"\n");
  const std::string both = (dir / "dsr.toml").string() + " " + (dir / "axial.toml").string();
  const std::string q = " --quiet >" + (dir / "log.txt").string() + " 2>&1";
  REQUIRE(sh(vedem + " simulate " + both + " --out " + (dir / "serial").string() + q) == 0);
  REQUIRE(sh(std::string(kMpiEnv) + kMpirun + vedem + " simulate " + both + " --out " +
             (dir / "mpi").string() + q) == 0);
  const json a = summary(dir / "serial"), b = summary(dir / "mpi");
  CHECK(b["work"]["ranks"] == 2);
  CHECK(b["work"]["items"] == 7);
  CHECK(b["status"] == "complete");
  same_results(summary(dir / "serial" / "dsr"), summary(dir / "mpi" / "dsr"), "Gstar_Pa");
  same_results(summary(dir / "serial" / "axial"), summary(dir / "mpi" / "axial"), "Estar_Pa");
  int on_rank1 = 0;
  for (const char* name : {"dsr", "axial"})
    for (const auto& e : fs::directory_iterator(dir / "mpi" / name / "items"))
      on_rank1 += json::parse(vedem::io::read_text_file(e.path().string()))["rank"] == 1;
  CHECK(on_rank1 > 0);  // one queue: rank 1 took items
  CHECK(on_rank1 < 7);
  // Duplicate names: refused before anything is written, naming both files.
  fs::create_directories(dir / "other");
  fs::copy_file(dir / "dsr.toml", dir / "other" / "dsr.toml");
  CHECK(sh(vedem + " simulate " + (dir / "dsr.toml").string() + " " +
           (dir / "other" / "dsr.toml").string() + " --out " + (dir / "dup").string() + " >" +
           (dir / "dup_log.txt").string() + " 2>&1") == 1);
  const std::string err = vedem::io::read_text_file((dir / "dup_log.txt").string());
  CHECK(err.find((dir / "other" / "dsr.toml").string()) != std::string::npos);
  CHECK(err.find("same name \"dsr\"") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "dup"));
  fs::remove_all(dir);
}

TEST_CASE(
    "vedem simulate: SIGTERM to rank 0 stops 2 ranks cleanly and --resume equals the uninterrupted "
    "run",
    "[cli][mpi][endurance]") {
  const std::string vedem = vedem_program();
  vedem::testing::require_mpi();
  const fs::path dir =
      fs::temp_directory_path() / ("vedem_test_mpi_term_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // CVODE DSR points on the 148-particle cubic specimen, checkpointed every 2 ms of simulated time
  // (several checkpoints in the low-frequency points, which run first).
  const std::string sc = (dir / "term.toml").string();
  vedem::io::write_file_atomic(
      sc,
      "[specimen]\nkind = \"cubic\"\ndiameter_m = 1.6e-3\nheight_m = 0.8e-3\nradius_m = 1e-4\n"
      "density_kg_m3 = 2000.0\n[material]\nfile = \"" +
          mat() +
          "\"\n[test]\nkind = \"dsr\"\n"
          "freq_Hz = [300.0, 350.0, 400.0]\ntemp_C = 30.0\ncycles = 2\nramp_cycles = "
          "1\nsamples_per_cycle = 16\n"
          "[integrator]\nkind = \"cvode\"\nrtol = 1e-6\n[run]\ncheckpoint_every_s = 0.002\n");
  const std::string q = " --quiet >" + (dir / "log.txt").string() + " 2>&1";
  REQUIRE(sh(vedem + " simulate " + sc + " --out " + (dir / "ref").string() + q) ==
          0);  // uninterrupted, serial

  const fs::path out = dir / "stopped";
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid == 0) {  // mpirun itself (exec'd directly, so that the signal goes to it)
    const std::string log = (dir / "stopped_log.txt").string();
    // stdin from /dev/null: mpirun forwards its stdin to rank 0 and otherwise keeps reading the
    // test's (a terminal or ctest's pipe), which held it for about a minute after the ranks ended.
    if (!std::freopen("/dev/null", "r", stdin) || !std::freopen(log.c_str(), "w", stdout) ||
        !std::freopen(log.c_str(), "a", stderr))
      std::_Exit(120);
    // exec keeps the signal mask and ignored signals: give mpirun a clean one.
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    for (int sig : {SIGCHLD, SIGTERM, SIGINT, SIGPIPE}) ::signal(sig, SIG_DFL);
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    ::setenv("OMPI_MCA_rmaps_base_oversubscribe", "1", 1);
    // (No odls_base_sigkill_timeout: the signal goes to rank 0, not to mpirun, and a longer
    // timeout only kept mpirun waiting that long after the stopped ranks had exited.)
    const char* asan = std::getenv("ASAN_OPTIONS");
    const std::string a = std::string(asan ? asan : "") + (asan ? ":" : "") + "detect_leaks=0";
    ::setenv("ASAN_OPTIONS", a.c_str(), 1);
    ::execlp("mpirun", "mpirun", "--oversubscribe", "--allow-run-as-root", "-n", "2", vedem.c_str(),
             "simulate", sc.c_str(), "--out", out.string().c_str(), "--quiet",
             static_cast<char*>(nullptr));
    std::_Exit(121);
  }
  REQUIRE(pid > 0);
  // Robust against timing: the signal goes once an item has finished (and, for up to 20 s more,
  // once a running item has a checkpoint), so the stop finds finished and unfinished work.
  bool ended = false;
  int st = 0;
  auto poll_end = [&] {
    if (!ended && ::waitpid(pid, &st, WNOHANG) == pid) ended = true;
    return ended;
  };
  const auto t0 = std::chrono::steady_clock::now();
  auto waited = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  while (!poll_end() && count_ext(out / "items", ".json") == 0 && waited() < 60.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  const auto t1 = std::chrono::steady_clock::now();
  while (!poll_end() && count_ext(out / "checkpoints", ".ckpt") == 0 &&
         std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count() < 20.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  const bool signalled = !ended;
  // The signal goes to rank 0 (the child of mpirun whose OMPI_COMM_WORLD_RANK is 0), as a batch
  // scheduler signals the job's processes: Open MPI 4.1's mpirun, signalled itself, did not pass
  // SIGTERM on to the ranks here (they ran to the end and mpirun exited about a minute later).
  const pid_t rank0 = signalled ? rank0_child(pid) : -1;
  if (rank0 > 0) ::kill(rank0, SIGTERM);
  if (!ended) ::waitpid(pid, &st, 0);
  const std::string log = vedem::io::read_text_file((dir / "stopped_log.txt").string());
  INFO(log);
  REQUIRE(fs::exists(out / "summary.json"));
  const json s = summary(out);  // whole: written atomically
  const auto kept = item_files(out);
  const std::size_t checkpoints = count_ext(out / "checkpoints", ".ckpt");
  // The signal went while items were running (one had finished, a later one was running), to
  // rank 0 as found: a run that finished first, or a rank 0 not found, did not test the stop.
  REQUIRE(signalled);
  REQUIRE(rank0 > 0);
  REQUIRE(s["status"] != "complete");
  CHECK_THAT(s["status"].get<std::string>(), Catch::Matchers::Contains("stopped on request"));
  CHECK(log.find("continue with --resume") != std::string::npos);
  CHECK(!kept.empty());                                        // finished items kept
  CHECK(kept.size() < s["work"]["items"].get<std::size_t>());  // and some left to do
  REQUIRE(sh(std::string(kMpiEnv) + kMpirun + vedem + " simulate " + sc + " --out " + out.string() +
             " --resume" + q) == 0);
  const json r = summary(out), ref = summary(dir / "ref");
  CHECK(r["status"] == "complete");
  CHECK(r["work"]["resumed"] == true);
  // Items finished before the stop were not run again.
  const auto after = item_files(out);
  for (const auto& [id, text] : kept) CHECK(after.at(id) == text);
  // Items that had a checkpoint continued from it.
  int from_checkpoint = 0;
  for (const auto& [id, text] : after)
    from_checkpoint += json::parse(text).value("resumed_from_t_s", 0.0) > 0.0;
  if (checkpoints > 0) CHECK(from_checkpoint > 0);
  // Equal to the uninterrupted run to 1e-12: a stopped item restarts from its last scheduled
  // checkpoint, where the uninterrupted run restarted its integrator too (plate_tests.hpp).
  same_results(ref, r, "Gstar_Pa");
  fs::remove_all(dir);
}
