// The outputs of `vedem simulate` (write.hpp).
#include "commands/simulate/write.hpp"

#include <sstream>

#include "vedem/core/format.hpp"
#include "vedem/core/version.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/io/csv.hpp"
#include "vedem/run/finite_results.hpp"
#include "vedem/specimen/specimen_io.hpp"

namespace vedem::simulate_command {

namespace {

using json = nlohmann::json;

constexpr int kVtkDigits = 9;  // significant digits of the VTK views

json spread_json(const Spread& s) {
  return {{"mean", s.mean}, {"std", s.std}, {"min", s.min}, {"max", s.max}};
}

}  // namespace

std::string results_csv(const ResultsTable& t) {
  std::ostringstream csv;
  const std::string lead =
      std::string(t.seed_column ? "seed," : "") + (t.temp_column ? "temp_C," : "");
  const std::string& mod = t.modulus_key;
  if (t.kind == TableKind::dynamic)
    csv << lead << "freq_Hz," << mod << ",phase_deg,macro_" << mod
        << ",macro_phase_deg,ratio_to_macro,phase_minus_macro_deg,integrator,steps,wall_s,steady\n";
  else if (t.kind == TableKind::creep)
    csv << lead << "t_s,J_1_Pa,macro_J_1_Pa,ratio_to_macro,strain,stress_Pa\n";
  else
    csv << lead << "t_s,G_Pa,macro_G_Pa,ratio_to_macro,strain,stress_Pa\n";
  for (const ResultRow& r : t.rows) {
    if (t.seed_column) csv << r.seed << ',';
    if (t.temp_column) csv << io::csv_number(r.temp_C) << ',';
    if (t.kind == TableKind::dynamic) {
      const DynamicEntry& e = r.point;
      csv << io::csv_number(e.freq_Hz) << ',' << io::csv_number(e.modulus_Pa) << ','
          << io::csv_number(e.phase_deg) << ',' << io::csv_number(e.macro_modulus_Pa) << ','
          << io::csv_number(e.macro_phase_deg) << ',' << io::csv_number(e.ratio_to_macro) << ','
          << io::csv_number(e.phase_minus_macro_deg) << ',' << e.integrator << ',' << e.steps << ','
          << io::csv_number(e.wall_s) << ',' << (e.steady ? 1 : 0) << '\n';
    } else {
      const HistoryEntry& e = r.history;
      csv << io::csv_number(e.t_s) << ',' << io::csv_number(e.value) << ','
          << io::csv_number(e.macro_value) << ',' << io::csv_number(e.ratio_to_macro) << ','
          << io::csv_number(e.strain) << ',' << io::csv_number(e.stress_Pa) << '\n';
    }
  }
  return csv.str();
}

std::string mscr_results_csv(const MscrTables& t) {
  std::ostringstream csv;
  auto n = [](double x) { return io::csv_number(x); };
  csv << (t.temp_column ? "temp_C," : "")
      << "stress_Pa,R_fraction,Jnr_1_kPa,macro_R_fraction,macro_Jnr_1_kPa,Jnr_ratio_to_macro\n";
  for (const MscrItemTables& it : t.items)
    for (const MscrStressRow& r : it.stresses) {
      if (t.temp_column) csv << n(it.temp_C) << ',';
      csv << n(r.stress_Pa) << ',' << n(r.R_fraction) << ',' << n(r.Jnr_1_kPa) << ','
          << n(r.macro_R_fraction) << ',' << n(r.macro_Jnr_1_kPa) << ',' << n(r.Jnr_ratio_to_macro)
          << '\n';
    }
  return csv.str();
}

std::string mscr_cycles_csv(const MscrTables& t) {
  std::ostringstream csv;
  auto n = [](double x) { return io::csv_number(x); };
  csv << (t.temp_column ? "temp_C," : "")
      << "cycle,stress_Pa,conditioning,e0,ec,er,R_fraction,Jnr_1_kPa,macro_e0,macro_ec,macro_er\n";
  for (const MscrItemTables& it : t.items)
    for (const MscrCycleRow& r : it.cycles) {
      if (t.temp_column) csv << n(it.temp_C) << ',';
      csv << r.cycle << ',' << n(r.stress_Pa) << ',' << (r.conditioning ? 1 : 0) << ',' << n(r.e0)
          << ',' << n(r.ec) << ',' << n(r.er) << ',' << n(r.R_fraction) << ',' << n(r.Jnr_1_kPa)
          << ',' << n(r.macro_e0) << ',' << n(r.macro_ec) << ',' << n(r.macro_er) << '\n';
    }
  return csv.str();
}

std::string mscr_curve_csv(const MscrTables& t) {
  std::ostringstream csv;
  auto n = [](double x) { return io::csv_number(x); };
  csv << (t.temp_column ? "temp_C," : "") << "t_s,strain,stress_Pa,macro_strain\n";
  for (const MscrItemTables& it : t.items)
    for (const MscrCurveRow& r : it.curve) {
      if (t.temp_column) csv << n(it.temp_C) << ',';
      csv << n(r.t_s) << ',' << n(r.strain) << ',' << n(r.stress_Pa) << ',' << n(r.macro_strain)
          << '\n';
    }
  return csv.str();
}

PlotOutcome draw_mscr_plot(const std::string& dir, const std::vector<double>& temps,
                           const std::string& title) {
  // mscr_curve.csv columns: [temp_C,] t_s, strain, stress_Pa, macro_strain
  const int lead = temps.empty() ? 0 : 1;
  auto col = [&](int c) { return std::to_string(c + lead); };
  auto series = [&](int y, const std::string& style, const std::string& name) {
    if (temps.empty())
      return "'mscr_curve.csv' every ::1 using " + col(1) + ":" + col(y) + " " + style +
             " title '" + name + "'";
    std::string out;
    for (std::size_t k = 0; k < temps.size(); ++k) {
      if (!out.empty()) out += ", ";
      out += "'mscr_curve.csv' every ::1 using " + col(1) +
             ":(column(1) == " + io::csv_number(temps[k]) + " ? column(" + col(y) + ") : 1/0) " +
             style + " lc " + std::to_string(k + 1) + " title '" + name + " " +
             format_significant(temps[k], 4) + " C'";
    }
    return out;
  };
  // Two panels: linear strain (the high-stress cycles) and logarithmic (the low-stress ones).
  const std::string curves = series(2, "with linespoints pt 7 ps 0.5 lw 2", "DEM") + ", " +
                             series(4, "with lines dt 2 lw 1", "macro law (same ramped load)");
  PlotRequest p{"results.png",
                "set multiplot layout 2,1 title " + gnuplot_quote(title) +
                    "\nset xlabel 't (s)'\nset ylabel 'shear strain (-)'\nplot " + curves +
                    "\nset logscale y\nset format y '10^{%T}'\nset ylabel 'shear strain (-), "
                    "log scale'\nplot " +
                    curves + "\nunset multiplot"};
  return draw_plots(dir, "results_plot.gp", {p});
}

std::string ensemble_csv(const EnsembleTable& t) {
  std::ostringstream ec;
  const std::string& v = t.value_key;
  const std::string tcol = t.temp_column ? "temp_C," : "";
  if (t.dynamic)
    ec << tcol << "freq_Hz,specimens," << v << "_mean," << v << "_std," << v << "_min," << v
       << "_max,"
       << "phase_deg_mean,phase_deg_std,phase_deg_min,phase_deg_max"
       << (t.delta_scales ? ",delta_for_macro_mean,delta_for_macro_std,delta_for_macro_min,"
                            "delta_for_macro_max"
                          : "")
       << '\n';
  else
    ec << tcol << "t_s,specimens," << v << "_mean," << v << "_std," << v << "_min," << v
       << "_max\n";
  auto put = [&](const Spread& s) {
    ec << ',' << io::csv_number(s.mean) << ',' << io::csv_number(s.std) << ','
       << io::csv_number(s.min) << ',' << io::csv_number(s.max);
  };
  for (const EnsembleRow& row : t.rows) {
    if (t.temp_column) ec << io::csv_number(*row.temp_C) << ',';
    ec << io::csv_number(row.x) << ',' << row.seeds.size();
    put(row.value);
    if (t.dynamic) put(row.phase_deg);
    if (t.dynamic && t.delta_scales) put(row.delta_for_macro);
    ec << '\n';
  }
  return ec.str();
}

json ensemble_json(const EnsembleTable& t) {
  json points = json::array();
  for (const EnsembleRow& row : t.rows) {
    json p{{t.dynamic ? "freq_Hz" : "t_s", row.x},
           {"specimens", row.seeds.size()},
           {"seeds", row.seeds},
           {t.value_key, spread_json(row.value)}};
    if (t.temp_column) p["temp_C"] = *row.temp_C;
    if (t.dynamic) p["phase_deg"] = spread_json(row.phase_deg);
    if (t.dynamic && t.delta_scales) p["delta_for_macro"] = spread_json(row.delta_for_macro);
    points.push_back(p);
  }
  const bool with_delta = t.dynamic && t.delta_scales;
  return {{"what",
           "spread over the specimens (seeds): mean, std (n - 1 denominator; 0 for one), min, max" +
               std::string(with_delta ? "; delta_for_macro = delta x macro / DEM modulus (the "
                                        "delta matching the macroscopic modulus: one law, rigid "
                                        "plates)"
                                      : "")},
          {"delta", t.delta},
          {"points", points}};
}

std::string particles_vtk(const ParticleView& v) {
  const Specimen& sp = *v.specimen;
  auto num = [](double x) { return format_significant(x, kVtkDigits); };
  std::string o;
  append_vtk_points(o, sp, v.title, 0, kVtkDigits);
  append_vtk_vertices(o, sp);
  o += "POINT_DATA " + std::to_string(sp.particles.size()) + '\n';
  append_vtk_phase(o, sp, VtkArrayStyle::scalars);
  append_vtk_radius(o, sp, VtkArrayStyle::scalars, kVtkDigits);
  o += "VECTORS displacement_m double\n";
  for (const auto& d : v.displacement_m) o += num(d[0]) + ' ' + num(d[1]) + ' ' + num(d[2]) + '\n';
  o += "TENSORS stress_Pa double\n";  // {xx, yy, zz, xy, xz, yz} as a symmetric 3x3
  for (const auto& s : v.stress_Pa)
    o += num(s[0]) + ' ' + num(s[3]) + ' ' + num(s[4]) + '\n' + num(s[3]) + ' ' + num(s[1]) + ' ' +
         num(s[5]) + '\n' + num(s[4]) + ' ' + num(s[5]) + ' ' + num(s[2]) + "\n\n";
  return o;
}

std::string contacts_vtk(const ContactView& v) {
  const Specimen& sp = *v.specimen;
  auto num = [](double x) { return format_significant(x, kVtkDigits); };
  const std::size_t nc = v.lines.size();
  std::string o;
  append_vtk_points(o, sp, v.title, v.wall_points_m.size(), kVtkDigits);
  for (const auto& p : v.wall_points_m) o += num(p[0]) + ' ' + num(p[1]) + ' ' + num(p[2]) + '\n';
  o += "LINES " + std::to_string(nc) + ' ' + std::to_string(3 * nc) + '\n';
  for (const auto& l : v.lines)
    o += "2 " + std::to_string(l.first) + ' ' + std::to_string(l.second) + '\n';
  o += "CELL_DATA " + std::to_string(nc) + "\nSCALARS wall int 1\nLOOKUP_TABLE default\n";
  for (int w : v.wall) o += std::to_string(w) + '\n';
  o += "SCALARS normal_force_N double 1\nLOOKUP_TABLE default\n";
  for (double f : v.normal_force_N) o += num(f) + '\n';
  o += "VECTORS force_N double\n";
  for (const auto& f : v.force_N) o += num(f[0]) + ' ' + num(f[1]) + ' ' + num(f[2]) + '\n';
  return o;
}

PlotOutcome draw_results_plot(const std::string& dir, const ResultsPlot& p) {
  // results.csv columns (an ensemble's first column is the seed, then the temperature with
  // several; the points are drawn per temperature).
  const int lead = p.lead_columns;
  const bool per_T = !p.temperatures_C.empty();
  auto col = [&](int c) { return std::to_string(c + lead); };
  auto series = [&](int x, int y, const std::string& style, const std::string& title) {
    if (!per_T)
      return "'results.csv' every ::1 using " + col(x) + ":" + col(y) + " " + style + " title '" +
             title + "'";
    std::string out;
    for (std::size_t tk = 0; tk < p.temperatures_C.size(); ++tk) {
      if (!out.empty()) out += ", ";
      const std::string T = io::csv_number(p.temperatures_C[tk]);
      out += "'results.csv' every ::1 using " + col(x) + ":(column(" + std::to_string(lead) +
             ") == " + T + " ? column(" + col(y) + ") : 1/0) " + style + " lc " +
             std::to_string(tk + 1) + " title '" + title + " " +
             format_significant(p.temperatures_C[tk], 4) + " C'";
    }
    return out;
  };
  std::vector<PlotRequest> plots;
  if (p.kind == TableKind::dynamic) {
    const std::string M = p.axial ? "|E*|" : "|G*|";
    plots.push_back(
        {"results.png",
         "set multiplot layout 2,1 title " + gnuplot_quote(p.title) +
             "\nset logscale xy\nset format x '10^{%T}'\nset format y '10^{%T}'\nset xlabel "
             "'frequency (Hz)'\nset ylabel '" +
             M + " (Pa)'\nplot " + series(1, 2, "with linespoints pt 7 lw 2", "DEM") + ", " +
             series(1, 4, "with linespoints pt 6 lw 1 dt 2", "macro law") +
             "\nunset logscale y\nset format y '%g'\nset ylabel 'phase angle (deg)'\nplot " +
             series(1, 3, "with linespoints pt 7 lw 2", "DEM") + ", " +
             series(1, 5, "with linespoints pt 6 lw 1 dt 2", "macro law") + "\nunset multiplot"});
  } else {
    const bool creep = p.kind == TableKind::creep;
    plots.push_back({"results.png",
                     std::string("set logscale xy\nset format x '10^{%T}'\nset xlabel 't (s)'\n") +
                         "set ylabel '" + (creep ? "J(t) (1/Pa)" : "G(t) (Pa)") + "'\nplot " +
                         series(1, 2, "with linespoints pt 7 lw 2", "DEM") + ", " +
                         series(1, 3, "with lines dt 2 lw 1", "macro law")});
  }
  return draw_plots(dir, "results_plot.gp", plots);
}

json write_batch_summary(const std::string& path, const BatchSummary& b) {
  json list = json::array();
  for (const BatchScenario& s : b.scenarios)
    list.push_back({{"scenario", s.scenario},
                    {"name", s.name},
                    {"out_dir", s.out_dir},
                    {"summary", s.summary},
                    {"status", s.status},
                    {"test", s.test},
                    {"items", s.items},
                    {"finished", s.finished},
                    {"item_inputs", s.item_inputs},
                    {"failed_items", s.failed_items}});
  json j{{"vedem_version", kVersion}, {"command", "simulate"}, {"batch", true}};
  j["status"] = b.status;
  j["scenarios"] = list;
  j["work"] = {{"scenarios", b.scenarios.size()},
               {"items", b.items},
               {"finished", b.finished},
               {"failed", b.failed},
               {"ranks", b.ranks},
               {"threads", b.threads},
               {"mpi_built", b.mpi_built},
               {"resumed", b.resumed}};
  j["wall_s"] = b.wall_s;
  io::write_file_atomic(path, j.dump(2) + "\n");
  return j;
}

void write_json_file(const std::string& path, const json& j) {
  require_finite_json(j, path);
  io::write_file_atomic(path, j.dump(2) + "\n");
}

}  // namespace vedem::simulate_command
