// The scaling_amg section of `vedem bench` (commands/bench.hpp): the condensed particle system by
// CHOLMOD against multigrid-preconditioned CG (integrate/amg_solver.hpp) on specimens of growing
// size, and the CVODE 1 Hz point with each, measured side by side in one run.
#include <cmath>
#include <limits>

#include "commands/bench/context.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/integrate/condensed_solver.hpp"
#include "vedem/integrate/frequency_solver.hpp"

namespace vedem::bench {

namespace {

// The Newton step size of a 1 Hz point: CVODE takes ~70 steps per cycle at order 5 there (h ~
// 0.014 s), gamma = h l_0 ~ 5e-3 s; the refresh is a 20 % change, CVODE's own refactor trigger.
constexpr double kGamma = 5e-3, kGamma2 = 6e-3;

// The multigrid first (its peak memory is then its own), then CHOLMOD.
json particle_solves(const DemSystem& sys, bool with_direct) {
  json r;
  std::vector<double> b(static_cast<std::size_t>(sys.state_size()), 0.0);
  // A right-hand side with every particle DOF loaded (smooth and rough parts alike).
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = std::sin(0.37 * static_cast<double>(i));
  std::vector<double> xd, xa(b.size());
  json a;
  {
    reset_peak_rss();
    CondensedOptions o;
    o.particle_solver = ParticleSolver::amg;
    o.amg.rtol = 1e-8;
    CondensedSolver amg(sys, o);
    auto t0 = Clock::now();
    amg.factor(kGamma);
    amg.solve(b.data(), xa.data());
    const AmgSummary s1 = amg.amg_summary();
    const double first = seconds_since(t0);
    t0 = Clock::now();
    amg.factor(kGamma2);
    amg.solve(b.data(), xa.data());
    const double second = seconds_since(t0);
    const AmgSummary s2 = amg.amg_summary();
    a = {{"rtol", o.amg.rtol},
         {"first_setup_s", s1.setup_s},
         {"first_solve_s", s1.solve_s},
         {"first_iterations", s1.last_iterations},
         {"first_total_s", first},
         {"refresh_setup_s", s2.setup_s - s1.setup_s},
         {"refresh_solve_s", s2.solve_s - s1.solve_s},
         {"refresh_iterations", s2.last_iterations},
         {"refresh_total_s", second},
         {"levels", s2.levels},
         {"peak_rss_bytes", peak_rss_bytes()},
         {"load_1min", load1()}};
  }
  if (with_direct) {
    reset_peak_rss();
    CondensedSolver cs(sys);
    auto t0 = Clock::now();
    cs.factor(kGamma);
    const double first = seconds_since(t0);
    t0 = Clock::now();
    cs.factor(kGamma2);
    const double refactor = seconds_since(t0);
    xd.resize(b.size());
    t0 = Clock::now();
    cs.solve(b.data(), xd.data());
    r["direct"] = {{"first_factor_s", first},
                   {"refactor_s", refactor},
                   {"solve_s", seconds_since(t0)},
                   {"factor_nonzeros", cs.factor_nonzeros()},
                   {"peak_rss_bytes", peak_rss_bytes()},
                   {"load_1min", load1()}};
    // Both at gamma2: the difference of the particle DOFs relative to the direct solution.
    double d2 = 0.0, n2 = 0.0;
    for (std::int64_t i = 0; i < sys.dof(); ++i) {
      d2 += (xa[i] - xd[i]) * (xa[i] - xd[i]);
      n2 += xd[i] * xd[i];
    }
    a["difference_to_direct_rel"] = std::sqrt(d2 / n2);
  }
  r["amg"] = a;
  return r;
}

// The frequency-domain point at 1 Hz with CHOLMOD's factor (up to the direct limit) and with the
// multigrid preconditioner: first solve (set-up included) and a second one at 1.25 Hz (the
// multigrid refreshed, the factor redone), iterations, and the differences.
json frequency_points(const DemSystem& sys, bool with_direct) {
  json r;
  auto run = [&](FrequencyPreconditioner pc) {
    reset_peak_rss();
    FrequencySolverOptions o;
    o.preconditioner = pc;
    o.lu_fallback = false;
    FrequencySolver fs(sys, true, o);
    const FrequencyResult a = fs.solve(omega_from_hz(1.0));
    const FrequencyResult b = fs.solve(omega_from_hz(1.25));
    json j{{"first_wall_s", a.wall_s},
           {"first_iterations", a.iterations},
           {"wall_s", b.wall_s},
           {"iterations", b.iterations},
           {"factor_s", b.factor_s},
           {"solve_s", b.solve_s},
           {"relative_residual", b.relative_residual},
           {"phase_deg", phase_deg(a.plate_stiffness)},
           {"peak_rss_bytes", peak_rss_bytes()},
           {"load_1min", load1()}};
    return std::make_pair(j, a.plate_stiffness);
  };
  const auto [amg, ka] = run(FrequencyPreconditioner::amg);
  r["amg"] = amg;
  if (with_direct) {
    const auto [direct, kd] = run(FrequencyPreconditioner::direct);
    r["direct"] = direct;
    r["phase_difference_deg"] = phase_deg(ka) - phase_deg(kd);
    r["modulus_difference_rel"] = std::abs(ka) / std::abs(kd) - 1.0;
  }
  return r;
}

// GMRES iterations with the multigrid preconditioner over 1e-4 .. 1e4 Hz (one solver, the
// hierarchy refreshed at each frequency).
json frequency_iterations(const DemSystem& sys) {
  FrequencySolverOptions o;
  o.preconditioner = FrequencyPreconditioner::amg;
  o.lu_fallback = false;
  FrequencySolver fs(sys, true, o);
  json rows = json::array();
  for (double f : {1e-4, 1e-3, 1e-2, 1e-1, 1.0, 1e1, 1e2, 1e3, 1e4}) {
    const FrequencyResult x = fs.solve(omega_from_hz(f));
    rows.push_back({{"freq_Hz", f},
                    {"iterations", x.iterations},
                    {"wall_s", x.wall_s},
                    {"relative_residual", x.relative_residual}});
  }
  return rows;
}

}  // namespace

json section_scaling_amg(Context& c) {
  json s;
  std::vector<int> counts = c.opt.scaling_particles;
  if (counts.empty()) counts = {3642, 15000, 60000};
  const int cvode_limit =
      c.opt.scaling_cvode_max_particles >= 0 ? c.opt.scaling_cvode_max_particles : 15000;
  const int solves_limit = c.opt.scaling_solves_max_particles;  // -1: every count
  // The direct factor at 60,000 particles takes 45 s and 8.6 GB (bench section scaling); past it
  // only the amg solver runs.
  constexpr int kDirectLimit = 60000;
  // A direct CVODE point past 15,000 particles takes tens of minutes (1477 s at 60,000).
  constexpr int kDirectCvodeLimit = 15000;
  json rows = json::array();
  std::vector<double> n_amg, t_amg, n_cv, t_cv;
  for (int N : counts) {
    json r;
    r["particles_requested"] = N;
    reset_peak_rss();
    auto t0 = Clock::now();
    PackingReport packing;
    const Specimen sp = seed002_specimen(N, &packing);
    r["specimen_s"] = seconds_since(t0);
    r["specimen_sphere_packing_s"] = packing.packing_s;
    r["specimen_tessellation_s"] = packing.tessellation_s;
    r["specimen_peak_rss_bytes"] = peak_rss_bytes();  // the packing's peak (held by the process)
    reset_peak_rss();
    t0 = Clock::now();
    const DemSystem sys(sp, seed002_bonds(), SystemOptions{});
    r["system_s"] = seconds_since(t0);
    r["system_peak_rss_bytes"] = peak_rss_bytes();
    r["particles"] = sp.particles.size();
    r["free_particles"] = sys.free_particles();
    r["states"] = sys.state_size();
    const bool direct = N <= kDirectLimit;
    r["frequency_1Hz"] = frequency_points(sys, direct);
    // The sweep over frequency once, on the first specimen of at most 15,000 particles.
    if (N <= 15000 && !s.contains("frequency_sweep_particles")) {
      r["frequency_amg_iterations"] = frequency_iterations(sys);
      s["frequency_sweep_particles"] = sp.particles.size();
    }
    const json& fq = r["frequency_1Hz"];
    std::string note = "frequency amg " + fmt("%.2f", fq["amg"]["wall_s"].get<double>()) + " s (" +
                       std::to_string(fq["amg"]["iterations"].get<int>()) + " GMRES its, " +
                       fmt("%.2f", fq["amg"]["peak_rss_bytes"].get<double>() / 1e9) + " GB)";
    if (direct) note += ", direct " + fmt("%.2f", fq["direct"]["wall_s"].get<double>()) + " s";
    if (solves_limit < 0 || N <= solves_limit) {
      r["particle_solves"] = particle_solves(sys, direct);
      const json& a = r["particle_solves"]["amg"];
      n_amg.push_back(static_cast<double>(sp.particles.size()));
      t_amg.push_back(a["refresh_total_s"].get<double>());
      note += "; S: amg refresh+solve " + fmt("%.2f", a["refresh_total_s"].get<double>()) + " s (" +
              std::to_string(a["refresh_iterations"].get<int>()) + " CG its)";
      if (direct)
        note += ", direct refactor " +
                fmt("%.2f", r["particle_solves"]["direct"]["refactor_s"].get<double>()) + " s";
    } else {
      r["particle_solves"] = "not run (above --scaling-solves-max)";
    }
    if (N <= cvode_limit) {
      json cv;
      cv["amg"] = cvode_point(sys, 1.0, LinearSolver::condensed, nullptr, ParticleSolver::amg);
      if (N <= kDirectCvodeLimit) {
        cv["direct"] = cvode_point(sys, 1.0, LinearSolver::condensed, nullptr,
                                   ParticleSolver::direct, /*stored_factors=*/false);
        cv["phase_difference_deg"] =
            cv["amg"]["phase_deg"].get<double>() - cv["direct"]["phase_deg"].get<double>();
        cv["modulus_difference_rel"] =
            cv["amg"]["Gstar_Pa"].get<double>() / cv["direct"]["Gstar_Pa"].get<double>() - 1.0;
        note += "; CVODE 1 Hz amg " + fmt("%.1f", cv["amg"]["wall_s"].get<double>()) +
                " s, direct " + fmt("%.1f", cv["direct"]["wall_s"].get<double>()) + " s";
      } else {
        note += "; CVODE 1 Hz amg " + fmt("%.1f", cv["amg"]["wall_s"].get<double>()) + " s";
        cv["direct"] =
            "not run above 15000 particles (at 60000: 1477 s, 18 refactorizations of 45 s, "
            "bench/results/seed002_bench_scaling_60000.json)";
      }
      n_cv.push_back(static_cast<double>(sp.particles.size()));
      t_cv.push_back(cv["amg"]["wall_s"].get<double>());
      r["cvode_1Hz"] = cv;
    } else {
      r["cvode_1Hz"] = "not run (above --scaling-cvode-max)";
    }
    c.say("  scaling_amg " + std::to_string(sp.particles.size()) + " particles: " + note +
          load_tag());
    rows.push_back(r);
    s["points"] = rows;
    c.report["sections"]["scaling_amg"] = s;
    c.save();
  }
  s["points"] = rows;
  s["exponent_amg_refresh_and_solve"] = fitted_exponent(n_amg, t_amg);
  s["exponent_cvode_1Hz_amg"] = fitted_exponent(n_cv, t_cv);
  s["note"] =
      "particle_solves: the condensed matrix S at gamma = 5e-3 s, then 6e-3 s (a 1 Hz point's "
      "Newton steps), right-hand side sin(0.37 i): direct = CHOLMOD factor and solve; amg = PETSc "
      "CG with GAMG to a relative residual of 1e-8 (first: hierarchy set-up and solve; refresh: "
      "the hierarchy's interpolation kept, coarse operators and smoothers recomputed, then the "
      "solve). cvode_1Hz: the DSR point of the cvode section (rtol 1e-6) with each particle solve, "
      "the amg one stopping at CVODE's own linear tolerance, the direct one keeping no factors "
      "for reuse (both on CVODE's gamma rule, so that they take the same steps). Exponents: "
      "least-squares slope of "
      "log time over log particle count.";
  return s;
}

}  // namespace vedem::bench
