// The outputs of `vedem fit` (write.hpp) and master_curve_csv (commands/fit.hpp).
#include "commands/fit/write.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "commands/shared/point_prediction_output.hpp"
#include "vedem/commands/curve.hpp"
#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/core/version.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/io/csv.hpp"
#include "vedem/run/finite_results.hpp"
#include "vedem/run/plot.hpp"
#include "vedem/run/run_summary.hpp"

namespace vedem {

std::string master_curve_csv(const calibrate::FitResult& r) {
  std::ostringstream o;
  const std::string M = r.modulus == "axial" ? "Estar" : "Gstar";  // the data's modulus kind
  o << "T_C,rep,omega_rad_s,aT,bT,omega_reduced_rad_s,freq_reduced_Hz," << M
    << "_reduced_Pa,phase_deg," << M << "_model_Pa,phase_model_deg,used\n";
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

namespace fit_command {

namespace {

using ojson = nlohmann::ordered_json;

// |G*|, phase and Black-space plots of master_curve.csv and master_model.csv (gnuplot).
PlotOutcome draw_fit_plots(const calibrate::FitResult& r, const std::string& out_dir) {
  const std::string title = (r.material.empty() ? std::string("material") : r.material) + ", " +
                            r.model_choice + ", Tref " + format_value(r.shift.Tref_C()) + " C";
  const std::string data_pts =
      "'master_curve.csv' every ::1 using 7:($12==1 ? $8 : 1/0):1 with points pt 7 ps 0.7 lc "
      "palette "
      "title 'data reduced to Tref (colour: T, C)', "
      "'master_curve.csv' every ::1 using 7:($12==0 ? $8 : 1/0) with points pt 6 ps 0.9 lc rgb "
      "'gray40' "
      "title 'data not fitted'";
  const std::string sym = r.modulus_symbol();  // |E*| for axial data
  std::vector<PlotRequest> plots;
  plots.push_back({"master_Gstar.png",
                   "set title " + gnuplot_quote(title) +
                       "\nset logscale xy\nset format x '10^{%T}'\nset format y '10^{%T}'\n"
                       "set xlabel 'reduced frequency a_T f (Hz)'\nset ylabel '" +
                       sym +
                       " / b_T (Pa)'\n"
                       "set cblabel 'T (C)'\nplot " +
                       data_pts +
                       ", 'master_model.csv' every ::1 using 1:3 with lines lw 2 lc rgb 'black' "
                       "title 'model'"});
  plots.push_back(
      {"master_phase.png",
       "set title " + gnuplot_quote(title) +
           "\nset logscale x\nset format x '10^{%T}'\nset xlabel 'reduced frequency a_T f (Hz)'\n"
           "set ylabel 'phase angle (deg)'\nset cblabel 'T (C)'\nset key bottom left\nplot "
           "'master_curve.csv' every ::1 using 7:($12==1 ? $9 : 1/0):1 with points pt 7 ps 0.7 lc "
           "palette title 'data (colour: T, C)', 'master_curve.csv' every ::1 using 7:($12==0 ? $9 "
           ": "
           "1/0) with points pt 6 ps 0.9 lc rgb 'gray40' title 'data not fitted', "
           "'master_model.csv' "
           "every ::1 using 1:4 with lines lw 2 lc rgb 'black' title 'model'"});
  plots.push_back(
      {"black_diagram.png",
       "set title " + gnuplot_quote("Black diagram: " + title) +
           "\nset logscale x\nset format x '10^{%T}'\nset xlabel '" + sym +
           " / b_T (Pa)'\n"
           "set ylabel 'phase angle (deg)'\nset cblabel 'T (C)'\nset key bottom left\nplot "
           "'master_curve.csv' every ::1 using ($12==1 ? $8 : 1/0):9:1 with points pt 7 ps 0.7 lc "
           "palette title 'data (colour: T, C)', 'master_model.csv' every ::1 using 3:4 with lines "
           "lw 2 lc rgb 'black' title 'model'"});
  return draw_plots(out_dir, "fit_plots.gp", plots);
}

// fit.json: the calibrate report (`report`, as calibrate::write_fit_outputs wrote it) after the
// version, the command and the inputs, then delta, the plot note and the files.
ojson fit_json(const FitRun& run, const FitOutputInputs& in, const ojson& report) {
  const FitRunOptions& opt = *in.options;
  const calibrate::FitOptions& fo = in.fit;
  ojson head;
  head["vedem_version"] = kVersion;
  head["command"] = "fit";
  head["inputs"] = {{"data", opt.data},
                    {"data_description", run.data_description},
                    {"material", opt.fit.material},
                    {"model", fo.model},
                    {"Tref_C", fo.Tref_C ? ojson(*fo.Tref_C) : ojson(nullptr)},
                    {"shift", fo.shift},
                    {"shift_given", opt.shift_given},
                    {"vertical_shift", fo.vertical},
                    {"replicates", fo.replicates},
                    {"refine_shifts", fo.refine_shifts},
                    {"delta_scenario", opt.delta_scenario}};
  for (auto it = report.begin(); it != report.end(); ++it) head[it.key()] = it.value();
  head["warnings"] = run.warnings;  // the data's plausibility warnings (also on stderr)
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
  if (run.prediction) head["predicted"] = point_prediction_json(*run.prediction, opt.predict);
  head["plots"] = run.plot_note;
  head["files"] = run.files;
  return head;
}

}  // namespace

void write_fit_outputs(FitRun& run, const FitOutputInputs& in, const io::MaterialFile& material) {
  const FitRunOptions& opt = *in.options;
  const calibrate::FitResult& r = run.result;
  const std::filesystem::path dir(opt.out_dir);
  const std::string master = (dir / "master_curve.csv").string();
  const std::string model_csv = (dir / "master_model.csv").string();
  const double f_lo = in.omega_reduced_lo_rad_s / (2.0 * kPi);
  const double f_hi = in.omega_reduced_hi_rad_s / (2.0 * kPi);
  // The CSV texts are made and checked (no NaN or inf) before anything is written.
  const std::string master_text = master_curve_csv(r);
  const std::string model_text = curve_csv(r.model, log_spaced(f_lo / 3.0, f_hi * 3.0, 241));
  require_finite_csv(master_text, master);
  require_finite_csv(model_text, model_csv);
  calibrate::write_fit_outputs(r, opt.out_dir);
  if (run.delta) io::write_material_file((dir / "material.toml").string(), material);
  io::write_file_atomic(master, master_text);
  io::write_file_atomic(model_csv, model_text);
  run.files = {(dir / "material.toml").string(), (dir / "fit.json").string(),
               (dir / "fit_points.csv").string(), master, model_csv};

  if (opt.plots) {
    const PlotOutcome po = draw_fit_plots(r, opt.out_dir);
    run.plot_note = po.note;
    for (const auto& f : po.files) run.files.push_back(f);
  } else {
    run.plot_note = "plots not requested";
  }

  if (run.prediction) {
    const std::string text = point_prediction_csv(*run.prediction);
    const std::string pf = (dir / "predicted_points.csv").string();
    require_finite_csv(text, pf);
    io::write_file_atomic(pf, text);
    run.files.push_back(pf);
  }
  const std::string fit_json_path = (dir / "fit.json").string();
  run.files.push_back((dir / "summary.json").string());
  const ojson head = fit_json(run, in, ojson::parse(io::read_text_file(fit_json_path)));
  require_finite_json(head, fit_json_path);
  io::write_file_atomic(fit_json_path, head.dump(2) + "\n");
  // summary.json: inputs, the headline results, wall time and files (details in fit.json)
  ojson results;
  results["material"] = r.material;
  results["model"] = r.model_choice;
  results["shift"] = r.shift.kind_name();
  results["Tref_C"] = r.shift.Tref_C();
  if (head.contains("errors") && head["errors"].contains("overall"))
    results["errors"] = head["errors"]["overall"];
  if (run.delta) results["delta"] = head["delta"];
  results["details"] = fit_json_path;
  results["warnings"] = run.warnings;
  write_run_summary(opt.out_dir, "fit", head["inputs"], results, seconds_since(in.started),
                    run.files);
}

std::vector<std::string> fit_report(const FitRun& run, const FitRunOptions& opt, double wall_s) {
  std::vector<std::string> lines;
  const auto& r = run.result;
  lines.push_back("vedem fit: " + run.data_description);
  lines.push_back("  model " + r.model_choice + "; shift " + r.shift.kind_name() + ", Tref " +
                  format_value(r.shift.Tref_C()) + " C" + (r.vertical ? " + vertical shifts" : ""));
  lines.push_back("  overall: " + r.overall.text(r.modulus_symbol()));
  for (const auto& t : r.per_temperature)
    lines.push_back("  " + format_significant(t.T_C, 3) + " C (log10 aT " +
                    format_significant(t.log10_aT, 3) + "): " + t.errors.text(r.modulus_symbol()));
  {
    std::istringstream summary(r.replicates.summary());
    for (std::string line; std::getline(summary, line);)
      lines.push_back("  replicates: " + line.substr(line.find_first_not_of(' ')));
  }
  for (const auto& h : r.replicate_handling)
    lines.push_back("  replicate " + std::to_string(h.rep) + " at " + format_significant(h.T_C, 3) +
                    " C " + h.action + " (factor " + format_significant(h.factor, 3) +
                    "): " + h.reason);
  for (const auto& n : r.notes) lines.push_back("  note: " + n);
  if (run.delta)
    lines.push_back("  delta " + format_significant(run.delta->delta, 3) + " (alpha " +
                    format_significant(run.delta->alpha, 3) + ") on " +
                    std::to_string(run.delta_particles) + " particles of " + opt.delta_scenario +
                    "; spread over " + format_significant(run.delta->freq_Hz.front(), 3) + "-" +
                    format_significant(run.delta->freq_Hz.back(), 3) + " Hz " +
                    format_significant(run.delta->spread, 3) + ", DEM-macro phase <= " +
                    format_significant(run.delta->max_phase_difference_deg, 3) + " deg (" +
                    format_significant(run.delta->wall_s, 3) + " s)");
  if (run.prediction) {
    const calibrate::PointPrediction& P = *run.prediction;
    lines.push_back("  predicted " + std::to_string(P.points.size()) + " points of " + opt.predict +
                    " (shift: " + P.fit_shift_name +
                    (P.wlf_shift_name.empty() ? "" : "; and " + P.wlf_shift_name) + ")");
    for (const auto& t : P.per_temperature)
      lines.push_back("    " + format_significant(t.T_C, 4) + " C" +
                      (t.extrapolated ? " (extrapolated)" : "") + ": fit shift " +
                      t.fit_shift.text(r.modulus_symbol()) +
                      (t.wlf_shift.n > 0 ? "; WLF " + t.wlf_shift.text(r.modulus_symbol()) : ""));
  }
  lines.push_back("  " + run.plot_note);
  bool png = false;
  for (const auto& f : run.files)
    png = png || (f.size() > 4 && f.compare(f.size() - 4, 4, ".png") == 0);
  lines.push_back("  wrote " + opt.out_dir +
                  "/{material.toml, fit.json, summary.json, fit_points.csv, master_curve.csv, "
                  "master_model.csv" +
                  (png ? ", *.png}" : "}") + " in " + format_significant(wall_s, 3) + " s");
  return lines;
}

}  // namespace fit_command

}  // namespace vedem
