// The commands behind the program: `vedem specimen` (run_specimen, measure_system), `vedem fit`
// (run_fit) and `vedem simulate` (run_simulation), each on a tiny case (files written, key values),
// and bad input (a one-line error naming file/key/value/rule, no output left behind).
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "vedem/commands/fit.hpp"
#include "vedem/commands/simulate.hpp"
#include "vedem/commands/specimen.hpp"
#include "vedem/commands/verify.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/io/csv.hpp"
#include "vedem/io/material_file.hpp"
#include "vedem/run/system_report.hpp"
#include "vedem/scenario/build.hpp"
#include "vedem/scenario/scenario.hpp"

using namespace vedem;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

// A fresh directory under the system's temporary directory, removed at the end of the test.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name) {
    path =
        fs::temp_directory_path() / ("vedem_test_cmd_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

const char* kBurgers =
    "[model]\nkind = \"burgers\"\nEm_Pa = 7.47e7\nCm_Pa_s = 2.53e6\n"
    "kelvin = [ { E_Pa = 1.87e6, C_Pa_s = 1.87e6 } ]\n[shift]\nkind = \"none\"\nTref_C = 30.0\n";

// A tiny cubic DSR scenario (0.8 mm x 0.6 mm, radius 0.1 mm: 3 layers, the middle one free) with
// the Burgers law above.
std::string tiny_scenario(const TempDir& d,
                          const std::string& integrator = "kind = \"frequency\"\ninertia = false",
                          const std::string& extra = "") {
  write(d.file("burgers.toml"), kBurgers);
  const std::string path = d.file("tiny.toml");
  write(path,
        "[specimen]\nkind = \"cubic\"\ndiameter_m = 0.8e-3\nheight_m = 0.6e-3\nradius_m = 1e-4\n"
        "[material]\nfile = \"burgers.toml\"\ndelta = 2.0\nalpha = 1.0\n"
        "[test]\nkind = \"dsr\"\nfreq_Hz = [1.0, 10.0, 100.0]\nstrain = 5e-5\ntemp_C = 30.0\n"
        "[integrator]\n" +
            integrator + "\n" + extra);
  return path;
}

// `text` with its first `from` replaced by `to` (which must be there).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto p = text.find(from);
  REQUIRE(p != std::string::npos);
  return text.replace(p, from.size(), to);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("measure_system: counts, state split and timings of a tiny cubic system",
          "[commands][specimen]") {
  TempDir d("measure");
  const Scenario s = read_scenario(tiny_scenario(d));
  const BuiltSpecimen b = build_specimen(s);
  const SystemReport r =
      measure_system(b.specimen, make_bond_materials(s, b.specimen), make_system_options(s), 2, 3);
  CHECK(r.particles == static_cast<int>(b.specimen.particles.size()));
  CHECK(r.bonds == static_cast<int>(b.specimen.bonds.size()));
  CHECK(r.positions == 6 * r.layout.free_particles);
  CHECK(r.velocities == r.positions);
  // Burgers: 1 Kelvin element + free dashpot per chain, 3 chains per active contact.
  CHECK(r.internal == 3 * 2 * r.layout.active_contacts);
  CHECK(r.state == r.positions + r.velocities + r.internal);
  CHECK(r.kelvin_per_chain == 1);
  CHECK(r.jacobian_nnz >= r.state);  // the diagonal is always present
  // The timings' summaries are those of their samples (2 assemblies, the Jacobian re-assembled as
  // often); the derived counts are those of the counts above.
  REQUIRE(r.assembly_s.size() == 2);
  CHECK(r.assembly_best_s == std::min(r.assembly_s[0], r.assembly_s[1]));
  CHECK(r.assembly_mean_s == 0.5 * (r.assembly_s[0] + r.assembly_s[1]));
  CHECK(r.jacobian_assembly_s.size() == 2);
  CHECK(r.jacobian_density == Approx(static_cast<double>(r.jacobian_nnz) /
                                     (static_cast<double>(r.state) * static_cast<double>(r.state)))
                                  .epsilon(1e-15));
  CHECK(r.contacts_per_particle ==
        Approx(static_cast<double>(r.bonds) / r.particles).epsilon(1e-15));
  CHECK(r.plate_contacts_bottom > 0);  // a specimen between plates touches both
  CHECK(r.plate_contacts_top > 0);
  CHECK(r.sphere_porosity > 0.3);
  CHECK(r.sphere_porosity < 0.8);
  CHECK(r.layout.fixed_particles + r.layout.plate_particles + r.layout.free_particles ==
        r.particles);
}

TEST_CASE("run_specimen writes specimen, VTK and a summary with the system figures",
          "[commands][specimen]") {
  TempDir d("specimen");
  const std::string out = d.file("out");
  const SpecimenRun run = run_specimen(tiny_scenario(d), out);
  for (const char* f : {"specimen.txt", "specimen.vtk", "summary.json"})
    CHECK(fs::exists(fs::path(out) / f));
  const auto j = nlohmann::json::parse(io::read_text_file(out + "/summary.json"));
  CHECK(j["command"] == "specimen");
  const auto& sys = j["system"];
  CHECK(sys["state_size"].get<long>() == sys["state_split"]["positions"].get<long>() +
                                             sys["state_split"]["velocities"].get<long>() +
                                             sys["state_split"]["internal_variables"].get<long>());
  CHECK(sys["jacobian_nnz"].get<long>() > 0);
  CHECK(sys["assembly_s"]["each"].size() == 3);
  CHECK(sys["rhs_s"]["best"].get<double>() > 0.0);
  CHECK(j["specimen"]["porosity"].get<double>() > 0.0);
  CHECK(!run.lines.empty());
}

TEST_CASE("run_specimen: bad input names file, key, value and rule and leaves nothing",
          "[commands][specimen][errors]") {
  TempDir d("specimen_bad");
  const std::string path = tiny_scenario(d);
  std::string text = io::read_text_file(path);
  text = replaced(text, "radius_m = 1e-4", "radius_m = -1e-4");
  write(path, text);
  const std::string out = d.file("out");
  const std::string e = error_of([&] { run_specimen(path, out); });
  CHECK_THAT(e, Contains("tiny.toml:") && Contains("radius_m") && Contains("-0.0001") &&
                    Contains("must be"));
  CHECK(e.find('\n') == std::string::npos);
  CHECK(!fs::exists(out));
}

namespace {

// Synthetic sweeps of a Burgers law at 3 temperatures under a known WLF shift (Tref 30 C).
std::string synthetic_csv() {
  const GKModel m = GKModel::burgers(7.47e7, 2.53e6, 1.87e6, 1.87e6);
  std::string csv = "material,T_C,freq_Hz,Gstar_Pa,phase_deg\n";
  for (double T : {20.0, 30.0, 40.0}) {
    const double log10_aT = -8.0 * (T - 30.0) / (100.0 + T - 30.0);
    for (int i = 0; i <= 12; ++i) {
      const double f = std::pow(10.0, -1.0 + 3.0 * i / 12.0);
      const double wr = omega_from_hz(f) * std::pow(10.0, log10_aT);
      csv += "mix," + format_value(T) + "," + format_value(f) + "," +
             format_value(m.modulus_abs_Pa(wr)) + "," + format_value(m.phase_deg(wr)) + "\n";
    }
  }
  return csv;
}

}  // namespace

TEST_CASE("run_fit: files, errors of a known Burgers law, exact material round trip",
          "[commands][fit]") {
  TempDir d("fit");
  write(d.file("data.csv"), synthetic_csv());
  FitRunOptions o;
  o.data = d.file("data.csv");
  o.fit.model = "burgers";
  o.fit.Tref_C = 30.0;
  o.out_dir = d.file("out");
  o.plots = true;
  const FitRun run = run_fit(o);
  for (const char* f : {"material.toml", "fit.json", "fit_points.csv", "master_curve.csv",
                        "master_model.csv", "summary.json"})
    CHECK(fs::exists(fs::path(o.out_dir) / f));
  {
    const auto sj = nlohmann::json::parse(io::read_text_file(o.out_dir + "/summary.json"));
    CHECK(sj["command"] == "fit");
    CHECK(sj["status"] == "complete");
    CHECK(sj["inputs"]["model"] == "burgers");
    CHECK(sj["results"]["errors"]["Gstar_pct"].get<double>() == run.result.overall.Gstar_pct);
    CHECK(sj["wall_s"].get<double>() > 0.0);
  }
  // Plots asked for, and gnuplot is there (the CI installs it): the three figures, drawn.
  INFO(run.plot_note);
  for (const char* f : {"master_Gstar.png", "master_phase.png", "black_diagram.png"}) {
    const fs::path png = fs::path(o.out_dir) / f;
    REQUIRE(fs::exists(png));
    CHECK(fs::file_size(png) > 1000);
  }
  // The data are the model itself: the fit recovers it (seed 002 errors far below 1 %).
  CHECK(run.result.overall.n == 39);
  CHECK(run.result.overall.Gstar_pct < 0.5);
  CHECK(run.result.overall.phase_deg < 0.2);
  const auto j = nlohmann::json::parse(io::read_text_file(o.out_dir + "/fit.json"));
  CHECK(j["command"] == "fit");
  CHECK(j["errors"]["per_temperature"].size() == 3);
  CHECK(j["errors"]["overall"]["phase_deg"].get<double>() < 0.2);
  CHECK(j["shift"]["free"].size() == 3);
  CHECK(j.contains("replicates"));
  CHECK(j.contains("selection"));
  CHECK(j.contains("notes"));
  // master_curve.csv: one row per point, the reduced data next to the model.
  const io::CsvTable t = io::read_csv_file(o.out_dir + "/master_curve.csv");
  CHECK(t.rows.size() == 39);
  CHECK(t.column("Gstar_model_Pa"));
  // Round trip: the file read back is the fitted model exactly, and writes the same text again.
  const std::string text = io::read_text_file(o.out_dir + "/material.toml");
  const io::MaterialFile back = io::read_material_file(o.out_dir + "/material.toml");
  CHECK(io::material_toml(back) == text);
  CHECK(back.model.Em_Pa() == run.result.model.Em_Pa());
  CHECK(back.model.Cm_Pa_s() == run.result.model.Cm_Pa_s());
  REQUIRE(back.model.kelvin_count() == run.result.model.kelvin_count());
  CHECK(back.model.kelvin()[0].E_Pa == run.result.model.kelvin()[0].E_Pa);
  CHECK(back.model.kelvin()[0].C_Pa_s == run.result.model.kelvin()[0].C_Pa_s);
  REQUIRE(back.shift);
  CHECK(back.shift->Tref_C() == 30.0);
  // ... and a scenario file takes it unchanged (at another temperature through its shift).
  write(d.file("s.toml"),
        "[specimen]\nkind = \"cubic\"\ndiameter_m = 0.8e-3\nheight_m = 0.4e-3\nradius_m = 1e-4\n"
        "[material]\nfile = \"out/material.toml\"\n[test]\nkind = \"dsr\"\nfreq_Hz = [1.0]\n"
        "temp_C = 40.0\n[integrator]\nkind = \"frequency\"\n");
  const Scenario s = read_scenario(d.file("s.toml"));
  REQUIRE(s.material.law.normal.data);
  CHECK(s.material.law.normal.data->model.Em_Pa() == run.result.model.Em_Pa());
}

TEST_CASE(
    "run_fit with --delta-scenario: delta in material.toml makes the DEM modulus the macro one",
    "[commands][fit]") {
  TempDir d("fit_delta");
  write(d.file("data.csv"), synthetic_csv());
  // The scenario gives the specimen and plates; its own delta (2.0) and material are not used.
  const std::string scenario = tiny_scenario(d);
  FitRunOptions o;
  o.data = d.file("data.csv");
  o.fit.model = "burgers";
  o.fit.Tref_C = 30.0;
  o.out_dir = d.file("out");
  o.plots = false;
  o.delta_scenario = scenario;
  o.alpha = 0.5;
  const FitRun run = run_fit(o);
  REQUIRE(run.delta);
  // Rigid plates, one law: delta is frequency independent (the identity, docs/DESIGN.md section 1)
  // to the round-off of two sparse solves.
  CHECK(run.delta->spread < 1e-9);
  CHECK(run.delta->alpha == 0.5);
  CHECK(run.delta->delta > 0.0);
  const io::MaterialFile back = io::read_material_file(o.out_dir + "/material.toml");
  REQUIRE(back.dem);
  CHECK(*back.dem->delta == run.delta->delta);
  CHECK(*back.dem->alpha == 0.5);
  const auto j = nlohmann::json::parse(io::read_text_file(o.out_dir + "/fit.json"));
  CHECK(j["delta"]["delta"].get<double>() == run.delta->delta);
  CHECK(j["delta"]["particles"].get<std::size_t>() == run.delta_particles);
  // A scenario on the same specimen that names the fitted material and gives no delta or alpha
  // inherits them, and its frequency-domain DEM |G*| is then the macro |G*| itself.
  write(d.file("use.toml"),
        "[specimen]\nkind = \"cubic\"\ndiameter_m = 0.8e-3\nheight_m = 0.6e-3\nradius_m = 1e-4\n"
        "[material]\nfile = \"out/material.toml\"\n[test]\nkind = \"dsr\"\n"
        "freq_Hz = [0.1, 10.0]\nstrain = 5e-5\ntemp_C = 30.0\n"
        "[integrator]\nkind = \"frequency\"\ninertia = false\n");
  const Scenario s = read_scenario(d.file("use.toml"));
  CHECK(s.material.law.delta_source == "material");
  CHECK(s.material.law.alpha_source == "material");
  SimulateOptions so;
  so.out_dir = d.file("sim");
  run_simulation(s, so);
  const auto sj = nlohmann::json::parse(io::read_text_file(so.out_dir + "/summary.json"));
  REQUIRE(sj["results"].size() == 2);
  for (const auto& e : sj["results"])
    CHECK(e["ratio_to_macro"].get<double>() == Approx(1.0).epsilon(1e-9));
  // A bad alpha names the option, before anything is written.
  o.alpha = -1.0;
  o.out_dir = d.file("bad");
  CHECK_THAT(error_of([&] { run_fit(o); }), Contains("--alpha = -1"));
  CHECK_FALSE(fs::exists(d.file("bad")));
}

TEST_CASE("run_fit: bad data name file, line, column and value, and leave nothing",
          "[commands][fit][errors]") {
  TempDir d("fit_bad");
  std::string csv = synthetic_csv();
  const auto p = csv.find("mix,30,");
  csv.replace(csv.rfind(',', csv.find('\n', p)) + 1, 0,
              "x");  // the phase of line 15 becomes "x<number>"
  write(d.file("data.csv"), csv);
  FitRunOptions o;
  o.data = d.file("data.csv");
  o.out_dir = d.file("out");
  const std::string e = error_of([&] { run_fit(o); });
  CHECK_THAT(
      e, Contains("data.csv:15, column 5 (phase_deg): 'x") && Contains("is not a finite number"));
  CHECK(e.find('\n') == std::string::npos);
  CHECK(!fs::exists(o.out_dir));
  o.data = d.file("missing.csv");
  CHECK_THAT(error_of([&] { run_fit(o); }), Contains("missing.csv"));
  CHECK(!fs::exists(o.out_dir));
  write(d.file("data.csv"), synthetic_csv());
  o.data = d.file("data.csv");
  o.fit.Tref_C = 60.0;
  CHECK_THAT(error_of([&] { run_fit(o); }),
             Contains("--tref = 60 must lie within the measured temperatures (20 to 40 C)"));
  CHECK(!fs::exists(o.out_dir));
  o.fit.Tref_C.reset();
  o.fit.model = "gk:0";
  CHECK_THAT(error_of([&] { run_fit(o); }), Contains("model = 'gk:0'"));
  CHECK(!fs::exists(o.out_dir));
}

TEST_CASE("seed 002 table as data: the M-0 master curve, and the rules of --material and --tref",
          "[commands][fit]") {
  const std::string table = std::string(VEDEM_SOURCE_DIR) + "/data/seed002_gk_params.csv";
  CHECK(is_seed002_table(table));
  CHECK(!is_seed002_table(std::string(VEDEM_SOURCE_DIR) + "/data/tfhrc_ptf_binders_lanes1-5.csv"));
  const calibrate::Dataset d = seed002_dataset(table, "M-0", 30.0);
  CHECK(d.points.size() == 74);
  CHECK(d.temperatures() == std::vector<double>{30.0});
  CHECK_THAT(error_of([&] { seed002_dataset(table, "M-0", std::nullopt); }),
             Contains("--tref must choose one"));
  CHECK_THAT(error_of([&] { seed002_dataset(table, "M-0", 40.0); }),
             Contains("--tref = 40 must be"));
  CHECK_THAT(error_of([&] { seed002_dataset(table, "M-7", 30.0); }),
             Contains("--material = \"M-7\" is not a mastic"));
  CHECK_THAT(error_of([&] { seed002_dataset(table, "", 30.0); }),
             Contains("--material must name a mastic"));
}

TEST_CASE("run_simulation, frequency domain without inertia: the DEM identity, files, VTK",
          "[commands][simulate]") {
  TempDir d("simulate");
  const std::string path = tiny_scenario(d, "kind = \"frequency\"\ninertia = false",
                                         "[output]\nvtk = true\nplots = true\n");
  SimulateOptions o;
  o.out_dir = d.file("out");
  int lines = 0;
  o.progress = [&](const std::string&) { ++lines; };
  const SimulationRun run = run_simulation(read_scenario(path), o);
  CHECK(lines == 4);  // the system, then one per frequency
  for (const char* f : {"summary.json", "results.csv", "particles.vtk"})
    CHECK(fs::exists(fs::path(o.out_dir) / f));
  const auto j = nlohmann::json::parse(io::read_text_file(o.out_dir + "/summary.json"));
  // [output] plots = true, and gnuplot is there (the CI installs it): the figure, drawn.
  INFO(j["plots"]);
  REQUIRE(fs::exists(fs::path(o.out_dir) / "results.png"));
  CHECK(fs::file_size(fs::path(o.out_dir) / "results.png") > 1000);
  CHECK(j["status"] == "complete");
  CHECK(j["command"] == "simulate");
  CHECK(j["inputs"]["test"]["kind"] == "dsr");
  REQUIRE(j["results"].size() == 3);
  // One law everywhere, rigid plates, no inertia: the phase is the macro phase and |G*| the macro
  // |G*| times one constant (docs/DESIGN.md section 1).
  const double ratio0 = j["results"][0]["ratio_to_macro"].get<double>();
  for (const auto& e : j["results"]) {
    CHECK(e["integrator"] == "frequency");
    CHECK(std::abs(e["phase_deg"].get<double>() - e["macro_phase_deg"].get<double>()) < 1e-5);
    CHECK(e["ratio_to_macro"].get<double>() == Approx(ratio0).epsilon(1e-7));
    CHECK(e["Gstar_Pa"].get<double>() > 0.0);
    CHECK(e.contains("steps"));
    CHECK(e.contains("wall_s"));
  }
  // The VTK snapshot is the exact steady state: its plate reaction is Re(R*) s0.
  CHECK(j["vtk"]["reaction_check_rel"].get<double>() < 1e-9);
  const std::string vtk = io::read_text_file(o.out_dir + "/particles.vtk");
  CHECK_THAT(vtk, Contains("VECTORS displacement_m double") &&
                      Contains("TENSORS stress_Pa double") && Contains("SCALARS phase int 1"));
  // contacts.vtk: one line per contact with its force; the plate-contact forces of the top layer
  // sum (as torque about the axis) to the plate reaction, which the summary checked above, so here
  // the file's structure and counts are checked.
  const std::string cvtk = io::read_text_file(o.out_dir + "/contacts.vtk");
  CHECK_THAT(cvtk,
             Contains("VECTORS force_N double") && Contains("SCALARS normal_force_N double 1"));
  const std::size_t contacts = j["system"]["active_contacts"].get<std::size_t>();
  CHECK_THAT(cvtk,
             Contains("LINES " + std::to_string(contacts) + " " + std::to_string(3 * contacts)));
  const io::CsvTable t = io::read_csv_file(o.out_dir + "/results.csv");
  CHECK(t.rows.size() == 3);
  CHECK(t.column("macro_Gstar_Pa"));
}

TEST_CASE("run_simulation, explicit time domain: one point close to the exact steady state",
          "[commands][simulate]") {
  TempDir d("simulate_explicit");
  std::string path = tiny_scenario(d, "kind = \"explicit\"\nsafety = 0.5");
  std::string text = io::read_text_file(path);
  text = replaced(text, "freq_Hz = [1.0, 10.0, 100.0]",
                  "freq_Hz = [2000.0]\ncycles = 3\nramp_cycles = 1");
  write(path, text);
  SimulateOptions o;
  o.out_dir = d.file("out");
  const SimulationRun run = run_simulation(read_scenario(path), o);
  const auto& e = run.summary["results"][0];
  CHECK(e["integrator"] == "explicit");
  CHECK(e["steps"].get<long>() > 0);
  CHECK(e["counters"]["steps"].get<long>() == e["steps"].get<long>());
  CHECK(run.summary["integrator_totals"]["steps"].get<long>() == e["steps"].get<long>());
  // Against the exact steady state with inertia (frequency domain) of the same system.
  write(path, replaced(text, "kind = \"explicit\"\nsafety = 0.5", "kind = \"frequency\""));
  o.out_dir = d.file("out_exact");
  const SimulationRun exact = run_simulation(read_scenario(path), o);
  const auto& x = exact.summary["results"][0];
  CHECK(e["Gstar_Pa"].get<double>() == Approx(x["Gstar_Pa"].get<double>()).epsilon(1e-3));
  CHECK(std::abs(e["phase_deg"].get<double>() - x["phase_deg"].get<double>()) < 0.05);
}

TEST_CASE("run_simulation: bad input is a one-line error and leaves nothing",
          "[commands][simulate][errors]") {
  TempDir d("simulate_bad");
  const std::string out = d.file("out");
  SimulateOptions o;
  o.out_dir = out;
  // A rule of the scenario file (reader): creep cannot run in the frequency domain.
  std::string path = tiny_scenario(d);
  std::string text = io::read_text_file(path);
  text = replaced(text, "freq_Hz = [1.0, 10.0, 100.0]", "freq_Hz = [1.0]\nwobble = 2");
  write(path, text);
  std::string e = error_of([&] { run_simulation(read_scenario(path), o); });
  CHECK_THAT(e, Contains("tiny.toml:") && Contains("wobble"));
  CHECK(e.find('\n') == std::string::npos);
  CHECK(!fs::exists(out));
}

TEST_CASE("run_simulation, CVODE time domain: one point against the exact steady state",
          "[commands][simulate]") {
  TempDir d("simulate_cvode");
  std::string path = tiny_scenario(d, "kind = \"cvode\"\nrtol = 1e-6");
  std::string text = replaced(io::read_text_file(path), "freq_Hz = [1.0, 10.0, 100.0]",
                              "freq_Hz = [2000.0]\ncycles = 3\nramp_cycles = 1");
  write(path, text);
  SimulateOptions o;
  o.out_dir = d.file("out");
  const SimulationRun run = run_simulation(read_scenario(path), o);
  const auto& e = run.summary["results"][0];
  CHECK(e["integrator"] == "cvode");
  CHECK(e["steady"] == true);
  CHECK(e["counters"]["steps"].get<long>() > 0);
  CHECK(e["counters"]["factorizations"].get<long>() > 0);
  write(path, replaced(text, "kind = \"cvode\"\nrtol = 1e-6", "kind = \"frequency\""));
  o.out_dir = d.file("out_exact");
  const SimulationRun exact = run_simulation(read_scenario(path), o);
  const auto& x = exact.summary["results"][0];
  CHECK(e["Gstar_Pa"].get<double>() == Approx(x["Gstar_Pa"].get<double>()).epsilon(1e-3));
  CHECK(std::abs(e["phase_deg"].get<double>() - x["phase_deg"].get<double>()) < 0.05);
  // The condensed linear solver gives the same point to the integration tolerance.
  write(path, replaced(text, "kind = \"cvode\"\nrtol = 1e-6",
                       "kind = \"cvode\"\nrtol = 1e-6\nlinear_solver = \"condensed\""));
  o.out_dir = d.file("out_condensed");
  const SimulationRun cond = run_simulation(read_scenario(path), o);
  const auto& c = cond.summary["results"][0];
  CHECK(c["Gstar_Pa"].get<double>() == Approx(x["Gstar_Pa"].get<double>()).epsilon(1e-3));
  CHECK(std::abs(c["phase_deg"].get<double>() - x["phase_deg"].get<double>()) < 0.05);
}

TEST_CASE(
    "run_verification --quick: every case passes, each with its measured value, and is written",
    "[commands][verify]") {
  TempDir d("verify");
  VerifyOptions o;
  o.quick = true;
  o.out_dir = d.file("out");
  int lines = 0;
  o.progress = [&](const std::string&) { ++lines; };
  const VerifyRun run = run_verification(o);
  REQUIRE(run.cases.size() == 7);
  CHECK(lines == 7);
  CHECK(run.failed == 0);
  for (const auto& c : run.cases) {
    INFO(c.id << ": " << c.measured << " (bound " << c.bound << ")");
    CHECK(c.passed);
    CHECK(std::isfinite(c.measured));
    CHECK(c.measured <= c.bound);
  }
  const auto j = nlohmann::json::parse(io::read_text_file(o.out_dir + "/summary.json"));
  CHECK(j["command"] == "verify");
  CHECK(j["passed"] == true);
  CHECK(j["cases"].size() == 7);
  CHECK(io::read_csv_file(o.out_dir + "/verify.csv").rows.size() == 7);
}
