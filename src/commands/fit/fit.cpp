// run_fit: `vedem fit` as a library function (fit_run.hpp).
#include "vedem/commands/fit.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "vedem/core/format.hpp"
#include "vedem/calibrate/seed002.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/io/csv.hpp"
#include "vedem/scenario/build.hpp"
#include "vedem/commands/curve.hpp"
#include "vedem/run/run_summary.hpp"
#include "vedem/run/plot.hpp"
#include "vedem/core/version.hpp"

namespace vedem {

namespace {

using calibrate::Dataset;
using calibrate::FitResult;

std::string joined_values(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ", ") + format_value(x);
  return s;
}

}  // namespace

bool is_seed002_table(const std::string& path) {
  const io::CsvTable t = io::read_csv_file(path);
  for (const char* c : {"mastic", "Tref_C", "element", "E_kPa", "C_kPa_s"})
    if (!t.column(c)) return false;
  return true;
}

Dataset seed002_dataset(const std::string& table_path, const std::string& mastic, std::optional<double> Tref_C,
                        std::string* description) {
  const std::string dir = std::filesystem::path(table_path).parent_path().string();
  const auto cases = calibrate::read_seed002_cases(dir.empty() ? "." : dir);
  if (mastic.empty()) {
    std::set<std::string> names;
    for (const auto& c : cases) names.insert(c.mastic);
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw Error(table_path + ": a seed 002 parameter table: --material must name a mastic (" + list + ")");
  }
  std::vector<const calibrate::Seed002Case*> found;
  std::vector<double> temps;
  for (const auto& c : cases)
    if (c.mastic == mastic) {
      temps.push_back(c.Tref_C);
      if (!Tref_C || *Tref_C == c.Tref_C) found.push_back(&c);
    }
  if (temps.empty()) {
    std::string list;
    for (const auto& c : cases)
      if (list.find(c.mastic) == std::string::npos) list += (list.empty() ? "" : ", ") + c.mastic;
    throw Error(table_path + ": --material = \"" + mastic + "\" is not a mastic of the table (" + list + ")");
  }
  if (found.empty())
    throw Error(table_path + ": --tref = " + format_value(*Tref_C) + " must be a temperature of " + mastic +
                "'s master curves (" + joined_values(temps) + " C)");
  if (found.size() > 1)
    throw Error(table_path + ": " + mastic + " has master curves at " + joined_values(temps) +
                " C: --tref must choose one");
  const calibrate::Seed002Case& c = *found.front();
  Dataset d;
  d.source = table_path + " (seed 002 " + c.mastic + " GK master curve at " + format_value(c.Tref_C) + " C)";
  d.points = calibrate::seed002_curve_points(c);
  if (description)
    *description = "seed 002 " + c.mastic + " GK master curve (" + std::to_string(c.gk.kelvin_count()) +
                   " Kelvin elements) at " + format_value(c.Tref_C) + " C, " + std::to_string(d.points.size()) +
                   " points from " + format_value(c.f_lo_Hz) + " to " + format_value(c.f_hi_Hz) + " Hz";
  return d;
}

std::string master_curve_csv(const FitResult& r) {
  std::ostringstream o;
  o << "T_C,rep,omega_rad_s,aT,bT,omega_reduced_rad_s,freq_reduced_Hz,Gstar_reduced_Pa,phase_deg,"
       "Gstar_model_Pa,phase_model_deg,used\n";
  for (const auto& p : r.points) {
    const double wr = p.aT * p.omega_rad_s;
    o << io::csv_number(p.T_C) << ',' << p.rep << ',' << io::csv_number(p.omega_rad_s) << ','
      << io::csv_number(p.aT) << ',' << io::csv_number(p.bT) << ',' << io::csv_number(wr) << ','
      << io::csv_number(wr / (2.0 * kPi)) << ',' << io::csv_number(p.modulus_Pa / p.bT) << ','
      << io::csv_number(p.phase_deg) << ',' << io::csv_number(r.model.modulus_abs_Pa(wr)) << ','
      << io::csv_number(r.model.phase_deg(wr)) << ',' << (p.used ? 1 : 0) << '\n';
  }
  return o.str();
}

FitRun run_fit(const FitRunOptions& opt) {
  if (opt.out_dir.empty()) throw Error("--out must name an output directory");
  const auto t_start = std::chrono::steady_clock::now();
  FitRun run;
  // ---- data
  Dataset data;
  if (is_seed002_table(opt.data)) {
    data = seed002_dataset(opt.data, opt.fit.material, opt.fit.Tref_C, &run.data_description);
  } else {
    data = calibrate::read_dataset(opt.data);
  }
  calibrate::FitOptions fo = opt.fit;
  if (!opt.shift_given) {
    const Dataset mine = data.select(fo.material);
    fo.shift = mine.temperatures().size() > 1 ? "free" : "none";
  }
  if (fo.Tref_C) {
    const std::vector<double> Ts = data.select(fo.material).temperatures();
    if (*fo.Tref_C < Ts.front() || *fo.Tref_C > Ts.back())
      throw Error("--tref = " + format_value(*fo.Tref_C) + " must lie within the measured temperatures (" +
                  format_value(Ts.front()) + " to " + format_value(Ts.back()) + " C): shift factors are not extrapolated");
  }
  if (run.data_description.empty()) {
    const Dataset mine = data.select(fo.material);
    run.data_description = opt.data + ": " + (mine.points.front().material.empty() ? std::string("(no material column)")
                                                                                    : mine.points.front().material) +
                           ", " + std::to_string(mine.points.size()) + " points at " +
                           std::to_string(mine.temperatures().size()) + " temperatures (" +
                           joined_values(mine.temperatures()) + " C)";
  }

  if (opt.progress) opt.progress("vedem fit: fitting " + run.data_description + " with model " + fo.model + " ...");

  // ---- fit (nothing is written before it succeeds)
  run.result = calibrate::fit_material(data, fo);
  const FitResult& r = run.result;
  double wlo = 0.0, whi = 0.0;  // reduced angular frequency range of the data, rad/s
  for (const auto& p : r.points) {
    const double wr = p.aT * p.omega_rad_s;
    wlo = wlo == 0.0 ? wr : std::min(wlo, wr);
    whi = std::max(whi, wr);
  }

  // ---- delta on the scenario's specimen (still before anything is written)
  io::MaterialFile material = calibrate::to_material_file(r);
  if (!opt.delta_scenario.empty()) {
    ScenarioReadOptions ro;
    ro.load_materials = false;
    const Scenario s = read_scenario(opt.delta_scenario, ro);
    double alpha = 1.0;
    if (opt.alpha) {
      if (!(*opt.alpha > 0.0) || !std::isfinite(*opt.alpha))
        throw Error("--alpha = " + format_value(*opt.alpha) + " must be a positive number");
      alpha = *opt.alpha;
    } else if (s.material.law.alpha_source == "scenario") {
      alpha = s.material.law.alpha;
    }
    if (opt.progress) opt.progress("vedem fit: building the specimen of " + opt.delta_scenario + " for delta ...");
    const BuiltSpecimen built = build_specimen(s);
    SystemOptions so = make_system_options(s);
    so.drive = PlateDrive::prescribed;  // a creep scenario's loaded plate: delta is calibrated under a drive
    if (opt.progress)
      opt.progress("vedem fit: calibrating delta on " + std::to_string(built.specimen.particles.size()) +
                   " particles (alpha " + format_value(alpha) + ", frequency domain at " +
                   format_significant(wlo / (2.0 * kPi), 4) + " and " + format_significant(whi / (2.0 * kPi), 4) + " Hz) ...");
    run.delta = calibrate_delta(built.specimen, r.model, alpha, so, {wlo / (2.0 * kPi), whi / (2.0 * kPi)});
    run.delta_particles = built.specimen.particles.size();
    material.dem = io::DemFactors{run.delta->delta, alpha};
  }

  // ---- outputs
  calibrate::write_fit_outputs(r, opt.out_dir);
  const std::filesystem::path dir(opt.out_dir);
  if (run.delta) io::write_material_file((dir / "material.toml").string(), material);
  const std::string master = (dir / "master_curve.csv").string();
  io::write_file_atomic(master, master_curve_csv(r));
  const std::string model_csv = (dir / "master_model.csv").string();
  io::write_file_atomic(model_csv, curve_csv(r.model, log_spaced(wlo / (2.0 * kPi) / 3.0, whi / (2.0 * kPi) * 3.0, 241)));
  run.files = {(dir / "material.toml").string(), (dir / "fit.json").string(), (dir / "fit_points.csv").string(),
               master, model_csv};

  if (opt.plots) {
    const std::string title = (r.material.empty() ? std::string("material") : r.material) + ", " + r.model_choice +
                              ", Tref " + format_value(r.shift.Tref_C()) + " C";
    const std::string data_pts =
        "'master_curve.csv' every ::1 using 7:($12==1 ? $8 : 1/0):1 with points pt 7 ps 0.7 lc palette "
        "title 'data reduced to Tref (colour: T, C)', "
        "'master_curve.csv' every ::1 using 7:($12==0 ? $8 : 1/0) with points pt 6 ps 0.9 lc rgb 'gray40' "
        "title 'data not fitted'";
    std::vector<PlotRequest> plots;
    plots.push_back({"master_Gstar.png",
                     "set title " + gnuplot_quote(title) +
                         "\nset logscale xy\nset format x '10^{%T}'\nset format y '10^{%T}'\n"
                         "set xlabel 'reduced frequency a_T f (Hz)'\nset ylabel '|G*| / b_T (Pa)'\n"
                         "set cblabel 'T (C)'\nplot " + data_pts +
                         ", 'master_model.csv' every ::1 using 1:3 with lines lw 2 lc rgb 'black' title 'model'"});
    plots.push_back({"master_phase.png",
                     "set title " + gnuplot_quote(title) +
                         "\nset logscale x\nset format x '10^{%T}'\nset xlabel 'reduced frequency a_T f (Hz)'\n"
                         "set ylabel 'phase angle (deg)'\nset cblabel 'T (C)'\nset key bottom left\nplot "
                         "'master_curve.csv' every ::1 using 7:($12==1 ? $9 : 1/0):1 with points pt 7 ps 0.7 lc "
                         "palette title 'data (colour: T, C)', 'master_curve.csv' every ::1 using 7:($12==0 ? $9 : "
                         "1/0) with points pt 6 ps 0.9 lc rgb 'gray40' title 'data not fitted', 'master_model.csv' "
                         "every ::1 using 1:4 with lines lw 2 lc rgb 'black' title 'model'"});
    plots.push_back({"black_diagram.png",
                     "set title " + gnuplot_quote("Black diagram: " + title) +
                         "\nset logscale x\nset format x '10^{%T}'\nset xlabel '|G*| / b_T (Pa)'\n"
                         "set ylabel 'phase angle (deg)'\nset cblabel 'T (C)'\nset key bottom left\nplot "
                         "'master_curve.csv' every ::1 using ($12==1 ? $8 : 1/0):9:1 with points pt 7 ps 0.7 lc "
                         "palette title 'data (colour: T, C)', 'master_model.csv' every ::1 using 3:4 with lines "
                         "lw 2 lc rgb 'black' title 'model'"});
    const PlotOutcome po = draw_plots(opt.out_dir, "fit_plots.gp", plots);
    run.plot_note = po.note;
    for (const auto& f : po.files) run.files.push_back(f);
  } else {
    run.plot_note = "plots not requested";
  }

  // ---- fit.json: the calibrate report plus the inputs, the version and the files
  const std::string fit_json = (dir / "fit.json").string();
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(io::read_text_file(fit_json));
  nlohmann::ordered_json head;
  head["vedem_version"] = kVersion;
  head["command"] = "fit";
  head["inputs"] = {{"data", opt.data},
                    {"data_description", run.data_description},
                    {"material", opt.fit.material},
                    {"model", fo.model},
                    {"Tref_C", fo.Tref_C ? nlohmann::ordered_json(*fo.Tref_C) : nlohmann::ordered_json(nullptr)},
                    {"shift", fo.shift},
                    {"shift_given", opt.shift_given},
                    {"vertical_shift", fo.vertical},
                    {"replicates", fo.replicates},
                    {"refine_shifts", fo.refine_shifts},
                    {"delta_scenario", opt.delta_scenario}};
  for (auto it = j.begin(); it != j.end(); ++it) head[it.key()] = it.value();
  if (run.delta) {
    const DeltaCalibration& d = *run.delta;
    head["delta"] = {{"scenario", opt.delta_scenario},
                     {"particles", run.delta_particles},
                     {"delta", d.delta},
                     {"alpha", d.alpha},
                     {"freq_Hz", d.freq_Hz},
                     {"delta_at_freq", d.delta_at},
                     {"spread", d.spread},
                     {"max_phase_difference_deg", d.max_phase_difference_deg},
                     {"wall_s", d.wall_s}};
  }
  head["plots"] = run.plot_note;
  run.files.push_back((dir / "summary.json").string());
  head["files"] = run.files;
  io::write_file_atomic(fit_json, head.dump(2) + "\n");
  // ---- summary.json: inputs, the headline results, wall time and files (details in fit.json)
  nlohmann::ordered_json results;
  results["material"] = r.material;
  results["model"] = r.model_choice;
  results["shift"] = r.shift.kind_name();
  results["Tref_C"] = r.shift.Tref_C();
  if (head.contains("errors") && head["errors"].contains("overall")) results["errors"] = head["errors"]["overall"];
  if (run.delta) results["delta"] = head["delta"];
  results["details"] = fit_json;
  write_run_summary(opt.out_dir, "fit", head["inputs"], results,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count(), run.files);
  return run;
}

}  // namespace vedem
