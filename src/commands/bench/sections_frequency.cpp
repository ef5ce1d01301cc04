// The frequency-domain sections of `vedem bench` (commands/bench.hpp): frequency, scaling and
// sweep.
#include <algorithm>
#include <cmath>

#include "commands/bench/context.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/integrate/condensed_solver.hpp"
#include "vedem/integrate/frequency_solver.hpp"

namespace vedem::bench {

json section_frequency(Context& c) {
  json s;
  s["what"] =
      "frequency-domain solve, inertia on: GMRES preconditioned by CHOLMOD (default) vs complex LU";
  auto t0 = Clock::now();
  FrequencySolver fs(*c.sys, true);
  s["construction_s"] = seconds_since(t0);
  s["matrix_nonzeros"] = fs.matrix_nonzeros();
  const double mf = modulus_factor(*c.sys);
  json rows = json::array();
  c.exact = json::array();
  for (double f : c.freqs) {
    const auto r = fs.solve(omega_from_hz(f));
    const double G = std::abs(r.plate_stiffness) * mf, ph = phase_deg(r.plate_stiffness);
    c.exact.push_back({{"freq_Hz", f}, {"Gstar_Pa", G}, {"phase_deg", ph}});
    rows.push_back({{"freq_Hz", f},
                    {"method", r.method},
                    {"Gstar_Pa", G},
                    {"phase_deg", ph},
                    {"iterations", r.iterations},
                    {"relative_residual", r.relative_residual},
                    {"assemble_s", r.assemble_s},
                    {"factor_s", r.factor_s},
                    {"solve_s", r.solve_s},
                    {"wall_s", r.wall_s},
                    {"factor_nonzeros", r.factor_nonzeros},
                    {"load_1min", load1()}});
    c.say("  frequency " + fmt("%g", f) + " Hz: " + fmt("%.3f", r.wall_s) + " s (factor " +
          fmt("%.3f", r.factor_s) + ", GMRES " + std::to_string(r.iterations) + " it, residual " +
          fmt("%.1e", r.relative_residual) + ")" + load_tag());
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
                 {"relative_difference_to_krylov",
                  std::abs(r.plate_stiffness - rk.plate_stiffness) / std::abs(rk.plate_stiffness)},
                 {"load_1min", load1()}};
  c.say("  frequency 1 Hz by complex LU: " + fmt("%.2f", r.wall_s) + " s (factor " +
        fmt("%.2f", r.factor_s) + ")" + load_tag());
  return s;
}

json section_scaling(Context& c) {
  json s;
  std::vector<int> counts = c.opt.scaling_particles;
  if (counts.empty())
    counts = c.opt.quick ? std::vector<int>{500, 3642} : std::vector<int>{500, 3642, 15000, 60000};
  const int cvode_limit = c.opt.scaling_cvode_max_particles >= 0 ? c.opt.scaling_cvode_max_particles
                                                                 : (c.opt.quick ? 500 : 15000);
  json rows = json::array();
  std::vector<double> n_fd, t_fd, n_cv, t_cv, n_ch, t_ch;
  for (int N : counts) {
    json r;
    r["particles_requested"] = N;
    reset_peak_rss();
    auto t0 = Clock::now();
    const Specimen sp = seed002_specimen(N);
    r["specimen_s"] = seconds_since(t0);
    t0 = Clock::now();
    const DemSystem sys(sp, seed002_bonds(), SystemOptions{});
    r["system_s"] = seconds_since(t0);
    r["particles"] = sp.particles.size();
    r["free_particles"] = sys.free_particles();
    r["states"] = sys.state_size();
    // Not assembled: the frequency domain and the condensed solver never need the full Jacobian.
    r["jacobian_nonzeros"] =
        sys.jacobian_assembled() ? json(sys.jacobian().nnz()) : json("not assembled");
    r["system_peak_rss_bytes"] = peak_rss_bytes();
    {
      FrequencySolver fs(sys, true);
      const auto f1 = fs.solve(omega_from_hz(1.0));  // includes the CHOLMOD analysis
      const auto f2 = fs.solve(omega_from_hz(1.0));
      r["frequency"] = {
          {"first_wall_s", f1.wall_s},
          {"wall_s", f2.wall_s},
          {"factor_s", f2.factor_s},
          {"solve_s", f2.solve_s},
          {"iterations", f2.iterations},
          {"relative_residual", f2.relative_residual},
          {"factor_nonzeros", f2.factor_nonzeros},
          {"matrix_nonzeros", fs.matrix_nonzeros()},
          {"fill_ratio", f2.factor_nonzeros / (0.5 * (fs.matrix_nonzeros() + sys.dof()))},
          {"peak_rss_bytes", peak_rss_bytes()},
          {"load_1min", load1()}};
      n_fd.push_back(sp.particles.size());
      t_fd.push_back(f2.wall_s);
    }
    {
      CondensedSolver cs(sys);
      t0 = Clock::now();
      cs.factor(1e-3);
      const double first = seconds_since(t0);
      t0 = Clock::now();
      cs.factor(2e-3);
      r["condensed_factor"] = {{"first_s", first},
                               {"refactor_s", seconds_since(t0)},
                               {"factor_nonzeros", cs.factor_nonzeros()},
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
      r["cvode_1Hz"] =
          "not run (a time-domain point at this size exceeds the benchmark's budget): frequency "
          "domain and "
          "condensed factorization only";
    }
    r["peak_rss_bytes"] = peak_rss_bytes();
    c.say("  scaling " + std::to_string(sp.particles.size()) + " particles (" +
          std::to_string(sys.state_size()) + " states): frequency " +
          fmt("%.2f", r["frequency"]["wall_s"].get<double>()) + " s, condensed refactor " +
          fmt("%.2f", r["condensed_factor"]["refactor_s"].get<double>()) + " s (fill " +
          fmt("%.1f", r["condensed_factor"]["fill_ratio"].get<double>()) + "x)" + cv_note +
          ", peak " + fmt("%.2f", r["peak_rss_bytes"].get<double>() / 1e9) + " GB" + load_tag());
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
      "exponents: least-squares slope of log time over log particle count. The fill ratio (factor "
      "nonzeros over "
      "matrix nonzeros) grows with N as 3D nested-dissection fill does (separators ~ N^(2/3)): "
      "past the sizes where "
      "factor time dominates the point, the next solver option is a Krylov solver preconditioned "
      "by an incomplete "
      "or coarse factorization (for the frequency domain: GMRES with a reused or incomplete "
      "Cholesky of P).";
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
    const double w = seconds_since(t0);
    s[reuse ? "frequency_domain_reuse_factor" : "frequency_domain"] = {
        {"wall_s", w},
        {"factorizations", fs.factorizations()},
        {"gmres_iterations", iterations},
        {"worst_relative_residual", worst},
        {"load_1min", load1()}};
    c.say("  sweep: 31 points in the frequency domain" +
          std::string(reuse ? " (factor reused)" : "") + ": " + fmt("%.1f", w) + " s, " +
          std::to_string(fs.factorizations()) + " factorizations" + load_tag());
  }
  s["points"] = 31;
  s["range_Hz"] = {0.01, 100.0};
  if (!c.cvode_wall.empty()) {
    double mean = 0.0;
    for (double w : c.cvode_wall) mean += w / c.cvode_wall.size();
    s["cvode_projected_wall_s"] = 31 * mean;
    s["cvode_how"] =
        "projected: 31 x the mean CVODE point time of the cvode section (points run one after "
        "another); "
        "the cvode_sweep section measures it";
  }
  return s;
}

// The 31-point master-curve sweep in the time domain, measured: every point a CVODE run as in the
// cvode section, the points work items over the MPI ranks (one after another without MPI). The
// sweep's wall time runs from the first item handed out to the last result back on rank 0 (the
// specimen and system, built once per process before the sections, are outside it and reported).
// The errors against the frequency-domain answers are computed afterwards, outside the timing.
}  // namespace vedem::bench
