// Output directories (run/output_dir.hpp): a previous run is refused without --resume /
// --overwrite, --overwrite removes only what vedem wrote (never a foreign file) and no stale file
// of the old run, a failing command leaves nothing of its run (and the old run intact),
// summary.json is rewritten at most every summary_every_s, a bad checkpoint says what to do, and
// the same-stem error has one prefix. Library calls on the 148-particle cubic specimen in the
// frequency domain and on a synthetic Burgers data set (well under a second each), plus the program
// for messages.
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "program.hpp"
#include "scratch_files.hpp"
#include "vedem/commands/diagnose.hpp"
#include "vedem/commands/fit.hpp"
#include "vedem/commands/simulate.hpp"
#include "vedem/commands/specimen.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/rheology/gk_model.hpp"
#include "vedem/rheology/shift.hpp"
#include "vedem/scenario/scenario.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using json = nlohmann::json;
using namespace vedem;

namespace {

using testing::fresh_dir;
using testing::write;

std::string read(const fs::path& p) { return io::read_text_file(p.string()); }

json summary(const fs::path& out) { return json::parse(read(out / "summary.json")); }

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// Every file under dir (relative paths).
std::set<std::string> tree(const fs::path& dir) {
  std::set<std::string> s;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) s.insert(fs::relative(e.path(), dir).string());
  return s;
}

std::string material_text() {
  return "[model]\nkind = \"gk\"\nEm_Pa = 3.4e8\nCm_Pa_s = 3.0e6\n"
         "kelvin = [ { E_Pa = 2.3e8, C_Pa_s = 2.3e5 }, { E_Pa = 1.2e8, C_Pa_s = 1.2e6 } ]\n"
         "[shift]\nkind = \"wlf\"\nTref_C = 30.0\nC1 = 15.0\nC2 = 130.0\n[dem]\ndelta = 1.91\n";
}

// The 148-particle cubic specimen, DSR in the frequency domain at `freqs` (a TOML array);
// `output` is the [output] table's body.
std::string scenario_text(const fs::path& material, const std::string& freqs,
                          const std::string& output) {
  return "[specimen]\nkind = \"cubic\"\ndiameter_m = 1.6e-3\nheight_m = 0.8e-3\nradius_m = 1e-4\n"
         "density_kg_m3 = 2000.0\n[material]\nfile = \"" +
         material.string() + "\"\n[test]\nkind = \"dsr\"\nfreq_Hz = " + freqs +
         "\ntemp_C = 30.0\n[integrator]\nkind = \"frequency\"\n[output]\n" + output + "\n";
}

SimulateOptions options(const fs::path& out) {
  SimulateOptions o;
  o.out_dir = out.string();
  return o;
}

// Synthetic sweeps of a Burgers law at 3 temperatures under a WLF shift (Tref 30 C).
std::string burgers_csv() {
  const GKModel m = GKModel::burgers(7.47e7, 2.53e6, 1.87e6, 1.87e6);
  std::string csv = "material,T_C,freq_Hz,Gstar_Pa,phase_deg\n";
  for (double T : {20.0, 30.0, 40.0}) {
    const double log10_aT = -8.0 * (T - 30.0) / (100.0 + T - 30.0);
    for (int i = 0; i <= 12; ++i) {
      const double f = std::pow(10.0, -1.0 + 3.0 * i / 12.0);
      const double wr = 2.0 * 3.141592653589793 * f * std::pow(10.0, log10_aT);
      csv += "mix," + format_value(T) + "," + format_value(f) + "," +
             format_value(m.modulus_abs_Pa(wr)) + "," + format_value(m.phase_deg(wr)) + "\n";
    }
  }
  return csv;
}

FitRunOptions fit_options(const fs::path& data, const fs::path& out) {
  FitRunOptions o;
  o.data = data.string();
  o.fit.model = "burgers";
  o.fit.Tref_C = 30.0;
  o.out_dir = out.string();
  o.plots = false;
  return o;
}

}  // namespace

TEST_CASE("vedem simulate: a finished run is refused, --overwrite keeps foreign files",
          "[simulate][outdirs]") {
  const fs::path dir = fresh_dir("refuse");
  write(dir / "m.toml", material_text());
  write(dir / "s.toml", scenario_text(dir / "m.toml", "[1.0, 10.0, 100.0]", "vtk = true"));
  const fs::path out = dir / "out";
  const Scenario sc = read_scenario((dir / "s.toml").string());
  run_simulation(sc, options(out));
  const std::set<std::string> first = tree(out);
  REQUIRE(first.count("items/f000.json"));
  REQUIRE(first.count("particles.vtk"));
  // summary.json lists what the run wrote, its items included
  const json files = summary(out)["files"];
  CHECK(std::find(files.begin(), files.end(), json((out / "items/f002.json").string())) !=
        files.end());
  // a foreign file beside vedem's and one among the items
  write(out / "notes.txt", "mine\n");
  write(out / "items" / "mine.json", "{}\n");

  const std::string e = error_of([&] { run_simulation(sc, options(out)); });
  CHECK_THAT(e, Contains(out.string()) && Contains("previous vedem run") && Contains("--resume") &&
                    Contains("--overwrite"));
  CHECK(tree(out).size() == first.size() + 2);  // nothing removed

  SimulateOptions ow = options(out);
  ow.overwrite = true;
  run_simulation(sc, ow);
  CHECK(read(out / "notes.txt") == "mine\n");
  CHECK(read(out / "items" / "mine.json") == "{}\n");
  CHECK(summary(out)["status"] == "complete");
  CHECK(summary(out)["work"]["finished"] == 3);
  CHECK(tree(out).size() == first.size() + 2);
  // no leftovers of the move aside
  for (const auto& f : tree(out)) CHECK(f.find(".vedem-replaced") == std::string::npos);

  SimulateOptions both = ow;
  both.resume = true;
  CHECK_THAT(error_of([&] { run_simulation(sc, both); }),
             Contains("--overwrite") && Contains("--resume"));
  fs::remove_all(dir);
}

TEST_CASE("vedem simulate: --resume still works and leaves no stale VTK of the old run",
          "[simulate][outdirs]") {
  const fs::path dir = fresh_dir("resume_stale");
  write(dir / "m.toml", material_text());
  write(dir / "vtk.toml", scenario_text(dir / "m.toml", "[1.0, 10.0, 100.0]", "vtk = true"));
  write(dir / "novtk.toml", scenario_text(dir / "m.toml", "[1.0, 10.0, 100.0]", "vtk = false"));
  const fs::path out = dir / "out";
  run_simulation(read_scenario((dir / "vtk.toml").string()), options(out));
  REQUIRE(fs::exists(out / "particles.vtk"));
  REQUIRE(fs::exists(out / "contacts.vtk"));

  // --resume of the same run (one item lost) finishes it and writes its VTK again
  fs::remove(out / "items" / "f001.json");
  SimulateOptions re = options(out);
  re.resume = true;
  const SimulationRun r = run_simulation(read_scenario((dir / "vtk.toml").string()), re);
  CHECK(r.summary["work"]["resumed"] == true);
  CHECK(r.summary["work"]["finished"] == 3);
  CHECK(fs::exists(out / "particles.vtk"));

  // --overwrite with VTK off: the old VTK files go
  SimulateOptions ow = options(out);
  ow.overwrite = true;
  run_simulation(read_scenario((dir / "novtk.toml").string()), ow);
  CHECK_FALSE(fs::exists(out / "particles.vtk"));
  CHECK_FALSE(fs::exists(out / "contacts.vtk"));
  CHECK(summary(out)["work"]["finished"] == 3);
  fs::remove_all(dir);
}

TEST_CASE("vedem simulate: summary.json is rewritten far fewer times than items finish",
          "[simulate][outdirs]") {
  const fs::path dir = fresh_dir("summary_rate");
  write(dir / "m.toml", material_text());
  std::string freqs = "[";
  const int n = 2000;
  for (int i = 0; i < n; ++i)
    freqs += (i ? ", " : "") + format_value(std::pow(10.0, -2.0 + 5.0 * i / (n - 1)));
  freqs += "]";
  write(dir / "s.toml", scenario_text(dir / "m.toml", freqs, "vtk = false\nplots = false"));
  const fs::path out = dir / "out";
  const SimulationRun r = run_simulation(read_scenario((dir / "s.toml").string()), options(out));
  // one write at the start, one at the end, one per 2 s of wall time between: the 2000 items
  // (about 2 ms each) take a few seconds; the bound 100 allows 200 s.
  CHECK(r.summary_writes >= 2);
  CHECK(r.summary_writes <= 100);
  const json s = summary(out);
  CHECK(s["results"].size() == static_cast<std::size_t>(n));
  CHECK(s["work"]["finished"] == n);
  // before: one rewrite per item (n + 2)
  SimulateOptions every = options(dir / "out_every");
  every.summary_every_s = 0.0;
  write(dir / "s3.toml", scenario_text(dir / "m.toml", "[1.0, 10.0, 100.0]", "vtk = false"));
  CHECK(run_simulation(read_scenario((dir / "s3.toml").string()), every).summary_writes == 5);
  fs::remove_all(dir);
}

TEST_CASE("vedem simulate: a bad checkpoint says to delete it or to rerun with --overwrite",
          "[simulate][outdirs]") {
  const fs::path dir = fresh_dir("bad_ckpt");
  write(dir / "m.toml", material_text());
  write(dir / "s.toml", scenario_text(dir / "m.toml", "[1.0, 10.0, 100.0]", "vtk = false"));
  const fs::path out = dir / "out";
  const Scenario sc = read_scenario((dir / "s.toml").string());
  run_simulation(sc, options(out));
  fs::remove(out / "items" / "f001.json");
  const fs::path ck = out / "checkpoints" / "f001.ckpt";
  write(ck, "not a checkpoint\n");
  SimulateOptions re = options(out);
  re.resume = true;
  const std::string e = error_of([&] { run_simulation(sc, re); });
  CHECK_THAT(e, Contains("1 of 3 items failed") && Contains("delete " + ck.string()) &&
                    Contains("rerun with --overwrite"));
  // and --overwrite is a fresh run: the checkpoint of its item is not taken
  SimulateOptions ow = options(out);
  ow.overwrite = true;
  CHECK(run_simulation(sc, ow).summary["work"]["finished"] == 3);
  CHECK_FALSE(fs::exists(ck));
  fs::remove_all(dir);
}

TEST_CASE("vedem simulate: the same-stem error has one prefix", "[simulate][outdirs][cli]") {
  const fs::path dir = fresh_dir("stem");
  write(dir / "m.toml", material_text());
  write(dir / "a" / "s.toml", scenario_text(dir / "m.toml", "[1.0]", "vtk = false"));
  write(dir / "b" / "s.toml", scenario_text(dir / "m.toml", "[1.0]", "vtk = false"));
  const std::string err = (dir / "err.txt").string();
  CHECK(testing::sh(testing::vedem_program() + " simulate " + (dir / "a/s.toml").string() + " " +
                    (dir / "b/s.toml").string() + " --out " + (dir / "out").string() + " 2>" +
                    err) == 1);
  CHECK(read(err) == "vedem simulate: error: scenarios " + (dir / "a/s.toml").string() + " and " +
                         (dir / "b/s.toml").string() + " have the same name \"s\" (each " +
                         "scenario's outputs go to " + (dir / "out").string() +
                         "/<name>/): rename one\n");
  fs::remove_all(dir);
}

TEST_CASE("vedem fit: a previous run is refused; --overwrite replaces it; a failure leaves nothing",
          "[fit][outdirs]") {
  const fs::path dir = fresh_dir("fit");
  write(dir / "data.csv", burgers_csv());
  const fs::path out = dir / "out";
  run_fit(fit_options(dir / "data.csv", out));
  const std::set<std::string> first = tree(out);
  REQUIRE(first.count("material.toml"));
  write(out / "notes.txt", "mine\n");
  CHECK_THAT(error_of([&] { run_fit(fit_options(dir / "data.csv", out)); }),
             Contains("previous vedem run") && Contains("--overwrite") && Contains(out.string()));

  // a failure while writing (a directory where master_model.csv goes): the old run stays intact
  const std::string old_material = read(out / "material.toml");
  const std::string old_summary = read(out / "summary.json");
  fs::remove(out / "master_model.csv");
  fs::create_directories(out / "master_model.csv");
  FitRunOptions ow = fit_options(dir / "data.csv", out);
  ow.overwrite = true;
  ow.fit.Tref_C = 20.0;  // a different run
  CHECK_THAT(error_of([&] { run_fit(ow); }), Contains("master_model.csv"));
  CHECK(read(out / "material.toml") == old_material);
  CHECK(read(out / "summary.json") == old_summary);
  CHECK(read(out / "notes.txt") == "mine\n");
  std::set<std::string> expect = first;
  expect.erase("master_model.csv");
  expect.insert("notes.txt");
  CHECK(tree(out) == expect);

  // it succeeds: fully replaced, the foreign file kept
  fs::remove(out / "master_model.csv");
  run_fit(ow);
  CHECK(read(out / "notes.txt") == "mine\n");
  CHECK(read(out / "material.toml") != old_material);

  // a failing first run into a new directory leaves nothing of it
  const fs::path out2 = dir / "out2";
  fs::create_directories(out2 / "summary.json");  // where the last file goes
  CHECK_THAT(error_of([&] { run_fit(fit_options(dir / "data.csv", out2)); }),
             Contains("summary.json"));
  CHECK(tree(out2).empty());
  CHECK(fs::is_directory(out2 / "summary.json"));
  fs::remove_all(dir);
}

TEST_CASE("vedem diagnose: a failure mid-write leaves nothing of the run", "[diagnose][outdirs]") {
  const fs::path dir = fresh_dir("diagnose");
  write(dir / "data.csv", burgers_csv());
  const fs::path out = dir / "out";
  // diagnosis.json is written after points.csv, curves.csv, report.md, extended_material.toml
  fs::create_directories(out / "diagnosis.json");
  DiagnoseRunOptions o;
  o.data = (dir / "data.csv").string();
  o.diagnose.model = "burgers";
  o.diagnose.Tref_C = 30.0;
  o.out_dir = out.string();
  o.plots = false;
  CHECK_THAT(error_of([&] { run_diagnose(o); }), Contains("diagnosis.json"));
  CHECK(tree(out).empty());
  fs::remove_all(out / "diagnosis.json");
  run_diagnose(o);
  CHECK(fs::exists(out / "diagnosis.json"));
  CHECK_THAT(error_of([&] { run_diagnose(o); }), Contains("--overwrite"));
  // refused before any work: the data are not even read (a missing file is not the error named)
  DiagnoseRunOptions missing = o;
  missing.data = (dir / "no-such-data.csv").string();
  CHECK_THAT(error_of([&] { run_diagnose(missing); }),
             Contains("previous vedem run") && !Contains("no-such-data.csv"));
  FitRunOptions fo = fit_options(dir / "no-such-data.csv", out);
  CHECK_THAT(error_of([&] { run_fit(fo); }),
             Contains("previous vedem run") && !Contains("no-such-data.csv"));
  o.overwrite = true;
  run_diagnose(o);
  CHECK(summary(out)["command"] == "diagnose");
  fs::remove_all(dir);
}

TEST_CASE("vedem specimen: refused over a previous run, nothing left by a failure",
          "[specimen][outdirs]") {
  const fs::path dir = fresh_dir("specimen");
  write(dir / "m.toml", material_text());
  write(dir / "s.toml", scenario_text(dir / "m.toml", "[1.0]", "vtk = false"));
  const fs::path out = dir / "out";
  fs::create_directories(out / "summary.json");
  SpecimenOptions o{(dir / "s.toml").string(), out.string(), false, {}, {}};
  CHECK_THAT(error_of([&] { run_specimen(o); }), Contains("summary.json"));
  CHECK(tree(out).empty());
  fs::remove_all(out);
  run_specimen(o);
  CHECK_THAT(error_of([&] { run_specimen(o); }), Contains("--overwrite"));
  o.overwrite = true;
  run_specimen(o);
  CHECK(tree(out) == std::set<std::string>{"specimen.txt", "specimen.vtk", "summary.json"});
  fs::remove_all(dir);
}
