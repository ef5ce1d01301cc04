// Endurance of `vedem simulate`: the [run] and [specimen] seeds keys, checkpoint files, and the
// program itself killed (SIGKILL) or stopped (SIGTERM) mid-run and resumed with --resume, against
// an uninterrupted run; a changed scenario refused on --resume; a failing item recorded while the
// others finish. The program tests fail when vedem is missing (program.hpp).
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
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "program.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/run/checkpoint.hpp"
#include "vedem/scenario/scenario.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using json = nlohmann::json;

namespace {

using vedem::testing::vedem_program;

fs::path fresh_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("vedem_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Starts vedem with args (no shell), stdout and stderr to files in `dir`; returns the pid.
pid_t start(const std::string& program, const std::vector<std::string>& args, const fs::path& dir) {
  std::fflush(stdout);  // else the child writes the parent's buffered output again
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string out = (dir / "stdout.txt").string(), err = (dir / "stderr.txt").string();
    if (!std::freopen(out.c_str(), "w", stdout) || !std::freopen(err.c_str(), "w", stderr))
      std::_Exit(120);
    std::vector<char*> argv{const_cast<char*>(program.c_str())};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    std::_Exit(121);
  }
  return pid;
}

int wait_status(pid_t pid) {
  int st = 0;
  ::waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : (WIFSIGNALED(st) ? 128 + WTERMSIG(st) : -1);
}

int run(const std::string& program, const std::vector<std::string>& args, const fs::path& dir) {
  return wait_status(start(program, args, dir));
}

// A small cubic specimen (148 particles, 4 layers) of the seed 002 M-0 GK law at 30 C.
std::string scenario_text(const std::string& test, const std::string& run_table) {
  const std::string mat =
      std::string(VEDEM_SOURCE_DIR) + "/examples/materials/seed002_M-0_30C_gk.toml";
  return "[specimen]\nkind = \"cubic\"\ndiameter_m = 1.6e-3\nheight_m = 0.8e-3\nradius_m = 1e-4\n"
         "density_kg_m3 = 2000.0\n[material]\nfile = \"" +
         mat + "\"\n" + test +
         "\n[integrator]\nkind = \"cvode\"\n"
         "rtol = 1e-6\n" +
         run_table;
}

void write(const fs::path& p, const std::string& text) {
  vedem::io::write_file_atomic(p.string(), text);
}

json summary(const fs::path& out) {
  return json::parse(vedem::io::read_text_file((out / "summary.json").string()));
}

// Waits until `file` exists (or the process ended, or 60 s passed).
bool wait_for(const fs::path& file, pid_t pid) {
  for (int k = 0; k < 6000; ++k) {
    if (fs::exists(file)) return true;
    int st = 0;
    if (::waitpid(pid, &st, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

bool any_checkpoint(const fs::path& dir) {
  if (!fs::exists(dir)) return false;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".ckpt") return true;
  return false;
}

bool wait_for_checkpoint(const fs::path& dir, pid_t pid) {
  for (int k = 0; k < 6000; ++k) {
    if (any_checkpoint(dir)) return true;
    int st = 0;
    if (::waitpid(pid, &st, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

}  // namespace

TEST_CASE("scenario: [run] checkpoint_every_s and [specimen] seeds are read and checked",
          "[scenario][endurance]") {
  const std::string base =
      "[specimen]\nkind = \"random\"\nparticles = 50\n%S\n[material]\nfile = \"m.toml\"\n"
      "[test]\nkind = \"dsr\"\nfreq_Hz = [1.0]\n%R";
  auto make = [&](const std::string& spec, const std::string& run) {
    std::string t = base;
    t.replace(t.find("%S"), 2, spec);
    t.replace(t.find("%R"), 2, run);
    return t;
  };
  vedem::ScenarioReadOptions no_load;
  no_load.load_materials = false;
  const auto s = vedem::parse_scenario(
      make("seeds = [3, 1, 2]", "[run]\ncheckpoint_every_s = 0.5\n"), "s.toml", ".", no_load);
  CHECK(s.specimen.seeds == std::vector<unsigned>{3, 1, 2});
  CHECK(s.specimen.random.seed == 3u);
  CHECK(s.run.checkpoint_every_s == 0.5);
  CHECK(vedem::scenario_to_json(s)["run"]["checkpoint_every_s"] == 0.5);
  CHECK(vedem::scenario_to_json(s)["specimen"]["seeds"] == json::array({3, 1, 2}));
  const auto d = vedem::parse_scenario(make("", ""), "s.toml", ".", no_load);
  CHECK(d.specimen.seeds.empty());
  CHECK(d.run.checkpoint_every_s == 0.0);

  auto fails = [&](const std::string& spec, const std::string& run, const std::string& what) {
    CHECK_THROWS_WITH(vedem::parse_scenario(make(spec, run), "s.toml", ".", no_load),
                      Contains(what));
  };
  fails("seeds = [1, 1]", "", "seeds[1] = 1 repeats an earlier seed");
  fails("seeds = []", "", "must be a non-empty array of integers");
  fails("seeds = [1.5]", "", "seeds[0] = 1.5 must be an integer");
  fails("seeds = [-1]", "", "seeds[0] = -1 must be an integer in [0, ");
  fails("seed = 2\nseeds = [1]", "", "gives both seed and seeds");
  fails("seeds = [1]\nfile = \"x.txt\"", "", "is not used with file");
  fails("", "[run]\ncheckpoint_every_s = -1.0\n",
        "s.toml:11: [run] checkpoint_every_s = -1 must be 0 (no checkpoints)");
  fails("", "[run]\ncheckpoint_every = 1.0\n",
        "[run] unknown key 'checkpoint_every' (allowed: checkpoint_every_s)");
  // seeds belong to random specimens
  CHECK_THROWS_WITH(vedem::parse_scenario(
                        "[specimen]\nkind = \"cubic\"\nseeds = [1]\n[material]\nfile = \"m.toml\"\n"
                        "[test]\nkind = \"dsr\"\nfreq_Hz = [1.0]\n",
                        "c.toml", ".", no_load),
                    Contains("seeds = [ 1 ] is not used with kind = \"cubic\""));
}

TEST_CASE("checkpoint files: exact round trip, truncated or foreign files are named errors",
          "[scenario][endurance]") {
  const fs::path dir = fresh_dir("ckpt");
  vedem::CheckpointFile c;
  c.item = "seed3_f002";
  c.state.test = "dynamic";
  c.state.t_s = 0.1 + 0.2;  // not a short decimal: the round trip must be exact
  c.state.next = 77;
  c.state.scheduled = false;
  c.state.y = {1.0 / 3.0, -2.5e-300, 4.9e-324, 1e308, 0.0, -0.0};
  c.state.ts = {0.1, 1.0 / 7.0};
  c.state.reaction = {3.0, std::sqrt(2.0)};
  c.state.drive = {-1.0, 2.0};
  c.state.history = {{1.0 / 3.0, 2.0 / 3.0, 1e-5, 100.0}};
  c.state.counters.integrator = "cvode";
  c.state.counters.steps = 12345;
  c.state.counters.wall_s = 1.0 / 9.0;
  const std::string p = (dir / "a.ckpt").string();
  vedem::write_checkpoint_file(p, c);
  const vedem::CheckpointFile r = vedem::read_checkpoint_file(p);
  CHECK(r.item == c.item);
  CHECK(r.state.test == "dynamic");
  CHECK(r.state.t_s == c.state.t_s);
  CHECK(r.state.next == 77);
  CHECK_FALSE(r.state.scheduled);
  REQUIRE(r.state.y.size() == c.state.y.size());
  for (std::size_t i = 0; i < c.state.y.size(); ++i)
    CHECK(std::signbit(r.state.y[i]) == std::signbit(c.state.y[i]));
  CHECK(r.state.y == c.state.y);
  CHECK(r.state.ts == c.state.ts);
  CHECK(r.state.reaction == c.state.reaction);
  CHECK(r.state.drive == c.state.drive);
  REQUIRE(r.state.history.size() == 1);
  CHECK(r.state.history[0].value == 2.0 / 3.0);
  CHECK(r.state.counters.steps == 12345);
  CHECK(r.state.counters.wall_s == 1.0 / 9.0);

  std::ifstream bytes(p, std::ios::binary);  // binary: not a UTF-8 text file
  const std::string text((std::istreambuf_iterator<char>(bytes)), std::istreambuf_iterator<char>());
  write(dir / "cut.ckpt", text.substr(0, text.size() - 3));
  CHECK_THROWS_WITH(vedem::read_checkpoint_file((dir / "cut.ckpt").string()),
                    Contains("cut.ckpt: holds"));
  write(dir / "other.ckpt", "hello\n");
  CHECK_THROWS_WITH(vedem::read_checkpoint_file((dir / "other.ckpt").string()),
                    Contains("not a vedem checkpoint"));
  fs::remove_all(dir);
}

TEST_CASE(
    "vedem simulate: a creep run killed with SIGKILL and resumed equals the uninterrupted run",
    "[cli][endurance]") {
  const std::string vedem = vedem_program();
  const fs::path dir = fresh_dir("kill");
  // Creep to 1 s, 8 output times, a checkpoint every 0.15 s of simulated time (6 restarts).
  const std::string creep =
      "[test]\nkind = \"creep\"\nstress_Pa = 100.0\nduration_s = 1.0\ntemp_C = 30.0\n"
      "output_times_s = [0.01, 0.02, 0.05, 0.1, 0.2, 0.4, 0.7, 1.0]\n";
  write(dir / "creep.toml", scenario_text(creep, "[run]\ncheckpoint_every_s = 0.15\n"));
  write(dir / "plain.toml", scenario_text(creep, ""));
  const std::string sc = (dir / "creep.toml").string();

  REQUIRE(run(vedem, {"simulate", sc, "--out", (dir / "ref").string(), "--quiet"}, dir) == 0);
  REQUIRE(
      run(vedem,
          {"simulate", (dir / "plain.toml").string(), "--out", (dir / "plain").string(), "--quiet"},
          dir) == 0);

  const fs::path out = dir / "killed";
  const pid_t pid = start(vedem, {"simulate", sc, "--out", out.string(), "--quiet"}, dir);
  const bool mid = wait_for_checkpoint(out / "checkpoints", pid);
  if (mid) {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    ::kill(pid, SIGKILL);
    CHECK(wait_status(pid) == 128 + SIGKILL);
  }
  REQUIRE(mid);  // the run had written a checkpoint before it was killed
  // What a killed run leaves is whole: summary.json parses, status still "running".
  CHECK(summary(out)["status"] == "running");
  REQUIRE(run(vedem, {"simulate", sc, "--out", out.string(), "--resume"}, dir) == 0);
  const std::string err = vedem::io::read_text_file((dir / "stderr.txt").string());
  const json a = summary(dir / "ref"), b = summary(out), c = summary(dir / "plain");
  CHECK(b["status"] == "complete");
  CHECK(b["work"]["resumed"] == true);
  const json items =
      json::parse(vedem::io::read_text_file((out / "items" / "creep.json").string()));
  CHECK(items["resumed_from_t_s"].get<double>() > 0.0);
  INFO(err);
  REQUIRE(a["results"].size() == 8);
  REQUIRE(b["results"].size() == 8);
  REQUIRE(c["results"].size() == 8);
  for (std::size_t i = 0; i < 8; ++i) {
    const double ja = a["results"][i]["J_1_Pa"], jb = b["results"][i]["J_1_Pa"],
                 jc = c["results"][i]["J_1_Pa"];
    // Resumed vs uninterrupted: both restart the integrator from the same stored state at the same
    // checkpoint times (plate_tests.hpp CheckpointPolicy), so they do the same arithmetic: equal to
    // round-off (1e-12 leaves room only for non-associative library reductions).
    CHECK(std::abs(jb / ja - 1.0) <= 1e-12);
    // With checkpoints vs without: 6 cold restarts of the same BDF run. Each run's error is held
    // to rtol = 1e-6 relative per step on a dissipative (viscoelastic) system, so the two differ by
    // their global errors, a small multiple of rtol: 1e-4 = 100 rtol.
    CHECK(std::abs(ja / jc - 1.0) <= 1e-4);
  }
  fs::remove_all(dir);
}

TEST_CASE(
    "vedem simulate: SIGTERM checkpoints and stops, --resume finishes, a changed scenario is "
    "refused",
    "[cli][endurance]") {
  const std::string vedem = vedem_program();
  const fs::path dir = fresh_dir("term");
  const std::string dsr =
      "[test]\nkind = \"dsr\"\nfreq_Hz = [300.0, 1000.0]\ntemp_C = 30.0\ncycles = 2\nramp_cycles = "
      "1\n"
      "samples_per_cycle = 32\n";
  write(dir / "dsr.toml", scenario_text(dsr, ""));
  const std::string sc = (dir / "dsr.toml").string();
  REQUIRE(run(vedem, {"simulate", sc, "--out", (dir / "ref").string(), "--quiet"}, dir) == 0);

  const fs::path out = dir / "stopped";
  const pid_t pid = start(vedem, {"simulate", sc, "--out", out.string(), "--quiet"}, dir);
  const bool started = wait_for(out / "summary.json", pid);
  if (started) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ::kill(pid, SIGTERM);
  }
  const int status = wait_status(pid);
  REQUIRE(started);
  const json s = summary(out);
  const std::string err = vedem::io::read_text_file((dir / "stderr.txt").string());
  INFO(err);
  // The run takes about a second (two CVODE points, 1.2 s here under load) and the signal goes
  // 50 ms after it started, so it was stopped: a run that finished first did not test the stop.
  REQUIRE(s["status"] != "complete");
  CHECK(status == 1);
  CHECK_THAT(err, Contains("stopped on request") && Contains("continue with --resume"));
  CHECK_THAT(s["status"].get<std::string>(), Contains("stopped"));
  CHECK(any_checkpoint(out / "checkpoints"));  // the point that was running
  // A changed scenario: refused, naming the key.
  write(dir / "changed.toml", scenario_text(std::string(dsr).replace(dsr.find("32"), 2, "48"), ""));
  CHECK(run(vedem, {"simulate", (dir / "changed.toml").string(), "--out", out.string(), "--resume"},
            dir) == 1);
  CHECK_THAT(vedem::io::read_text_file((dir / "stderr.txt").string()),
             Contains("test.samples_per_cycle was 32, now 48"));
  REQUIRE(run(vedem, {"simulate", sc, "--out", out.string(), "--resume", "--quiet"}, dir) == 0);
  const json a = summary(dir / "ref"), b = summary(out);
  CHECK(b["status"] == "complete");
  REQUIRE(b["results"].size() == 2);
  for (std::size_t i = 0; i < 2; ++i) {
    const double ga = a["results"][i]["Gstar_Pa"], gb = b["results"][i]["Gstar_Pa"];
    const double pa = a["results"][i]["phase_deg"], pb = b["results"][i]["phase_deg"];
    // A point resumed from an unscheduled checkpoint restarts the BDF run once: the two differ by
    // their global errors, a small multiple of rtol = 1e-6 (100 rtol), and the phase by as much in
    // radians.
    CHECK(std::abs(gb / ga - 1.0) <= 1e-4);
    CHECK(std::abs(pb - pa) <= 1e-4 * 180.0 / 3.141592653589793);
  }
  fs::remove_all(dir);
}

TEST_CASE("vedem simulate: a failing item is recorded with its inputs and the others finish",
          "[cli][endurance]") {
  const std::string vedem = vedem_program();
  const fs::path dir = fresh_dir("fail");
  const std::string dsr =
      "[test]\nkind = \"dsr\"\nfreq_Hz = [100.0, 1000.0]\ntemp_C = 30.0\ncycles = 2\n"
      "ramp_cycles = 1\nsamples_per_cycle = 16\n";
  write(dir / "dsr.toml", scenario_text(dsr, ""));
  const std::string sc = (dir / "dsr.toml").string();
  const fs::path out = dir / "out";
  REQUIRE(run(vedem, {"simulate", sc, "--out", out.string(), "--quiet"}, dir) == 0);
  // Damage: item f000 must run again (its result removed) and finds a foreign checkpoint.
  fs::remove(out / "items" / "f000.json");
  write(out / "checkpoints" / "f000.ckpt", "not a checkpoint\n");
  CHECK(run(vedem, {"simulate", sc, "--out", out.string(), "--resume"}, dir) == 1);
  const std::string err = vedem::io::read_text_file((dir / "stderr.txt").string());
  CHECK_THAT(err, Contains("1 of 2 items failed") && Contains("f000") &&
                      Contains("not a vedem checkpoint"));
  const json s = summary(out);
  CHECK(s["status"] == "complete: 1 of 2 items failed");
  REQUIRE(s["failed_items"].size() == 1);
  CHECK(s["failed_items"][0]["id"] == "f000");
  CHECK(s["failed_items"][0]["inputs"]["freq_Hz"] == 100.0);
  CHECK_THAT(s["failed_items"][0]["error"].get<std::string>(), Contains("not a vedem checkpoint"));
  REQUIRE(s["results"].size() == 1);
  CHECK(s["results"][0]["freq_Hz"] == 1000.0);
  fs::remove_all(dir);
}
