// The time-domain sections of `vedem bench` (commands/bench.hpp): cvode, explicit, creep and
// cvode_sweep.
#include <algorithm>
#include <cmath>

#include "commands/bench/context.hpp"
#include "vedem/core/constants.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/experiment/reference_cases.hpp"
#include "vedem/integrate/explicit_integrator.hpp"
#include "vedem/integrate/frequency_solver.hpp"
#include "vedem/run/integrator_json.hpp"
#include "vedem/run/work_queue.hpp"

namespace vedem::bench {

json section_cvode(Context& c) {
  if (c.root) exact_answers(c);
  json s;
  s["what"] =
      "time-domain DSR point (2 ramp + 3 steady cycles, 64 samples per cycle, last 2 read), CVODE "
      "BDF rtol 1e-6";
  json rows = json::array();
  for (std::size_t k = 0; k < c.freqs.size(); ++k) rows.push_back(nullptr);
  c.cvode_wall.assign(c.freqs.size(), -1.0);
  // The points are work items (lowest frequency, the costliest, first): over the MPI ranks when
  // started by mpirun, one after another otherwise. Errors are added on rank 0, which has the
  // frequency-domain answers.
  std::vector<std::size_t> order(c.freqs.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  auto work = [&c](std::size_t k) { return cvode_work_item(*c.sys, c.freqs[k]); };
  auto done = [&](std::size_t k, const std::string& text) {
    json j = cvode_item_result(text, c.freqs[k]);
    add_errors(j, c.exact[k]);
    c.cvode_wall[k] = j["wall_s"];
    c.say("  cvode " + fmt("%g", c.freqs[k]) +
          " Hz (condensed): " + fmt("%.1f", j["wall_s"].get<double>()) + " s (CPU " +
          fmt("%.1f", j["thread_cpu_s"].get<double>()) + " s, rank " +
          std::to_string(j["rank"].get<int>()) + "), " +
          std::to_string(j["counters"]["steps"].get<long>()) + " steps, " +
          std::to_string(j["counters"]["factorizations"].get<long>()) +
          " factorizations, phase error " + fmt("%.2e", j["phase_error_deg"].get<double>()) +
          " deg, peak " + fmt("%.2f", j["peak_rss_bytes"].get<double>() / 1e9) + " GB" +
          load_tag());
    rows[k] = j;
    c.report["sections"]["cvode"]["condensed"] = rows;
    c.save();
  };
  run_work_items(order, work, done, WorkQueueOptions{});
  if (!c.root) return s;
  s["condensed"] = rows;
  double lo = 1e300, hi = 0.0;
  for (double w : c.cvode_wall) lo = std::min(lo, w), hi = std::max(hi, w);
  s["cost_ratio_max_over_min"] = hi / lo;
  s["max_wall_s"] = hi;
  // KLU on the full Jacobian, measured on a 500-particle specimen at 1 Hz.
  {
    std::unique_ptr<Specimen> small;
    std::unique_ptr<DemSystem> sys500;
    const DemSystem* sp = c.sys.get();
    if (c.particles > 500) {  // a smaller bench specimen (tests) is used itself
      small = std::make_unique<Specimen>(seed002_specimen(500));
      sys500 = std::make_unique<DemSystem>(*small, seed002_bonds(), SystemOptions{});
      sp = sys500.get();
    }
    FrequencySolver fs(*sp, true);
    const auto r = fs.solve(omega_from_hz(1.0));
    const json ex{{"Gstar_Pa", std::abs(r.plate_stiffness) * modulus_factor(*sp)},
                  {"phase_deg", phase_deg(r.plate_stiffness)}};
    json kl = cvode_point(*sp, 1.0, LinearSolver::klu, &ex);
    json cd = cvode_point(*sp, 1.0, LinearSolver::condensed, &ex);
    kl["particles"] = cd["particles"] = sp->free_particles();
    s["klu_full_500_particles_1Hz"] = {{"klu", kl},
                                       {"condensed", cd},
                                       {"free_particles", sp->free_particles()},
                                       {"states", sp->state_size()}};
    c.say("  cvode 1 Hz, 500 particles: KLU full " + fmt("%.1f", kl["wall_s"].get<double>()) +
          " s vs condensed " + fmt("%.1f", cd["wall_s"].get<double>()) + " s" + load_tag());
  }
  if (c.klu_full_factor_s > 0 && c.cholmod_factor_s > 0 && c.particles != 500) {
    json proj = json::array();
    for (const json& j : rows) {
      const double nf = j["counters"]["factorizations"].get<double>();
      proj.push_back({{"freq_Hz", j["freq_Hz"]},
                      {"projected_wall_s", j["wall_s"].get<double>() +
                                               nf * (c.klu_full_factor_s - c.cholmod_factor_s)}});
    }
    s["klu_full_projected"] = {{"how",
                                "projected, not run: condensed wall + factorizations x (KLU full "
                                "factor time - CHOLMOD factor time), both "
                                "measured in the solvers section (KLU's refactor is ~25% cheaper "
                                "than its first factor: an upper bound)"},
                               {"points", proj}};
  }
  return s;
}

json section_explicit(Context& c) {
  json s;
  ExplicitOptions eo;
  eo.safety = 0.9;
  const double s0 = plate_amplitude(*c.sys, kStrain);
  const PlateInput in = [s0](double t) {
    return s0 * smooth_ramp(t, 2.0) * std::sin(2.0 * kPi * t);
  };
  auto t0 = Clock::now();
  ExplicitIntegrator ei(*c.sys, in, eo);
  s["setup_s"] = seconds_since(t0);
  const int nsteps = c.opt.quick ? 200 : 400;
  std::vector<double> y(c.sys->state_size(), 0.0);
  ei.reset(0.0, y);
  t0 = Clock::now();
  ei.advance(nsteps * ei.dt(), y);
  const double per_step = seconds_since(t0) / nsteps;
  c.explicit_step_s = per_step;
  c.explicit_dt = ei.dt();
  s["dt_s"] = ei.dt();
  s["critical_dt_s"] = ei.critical_dt();
  s["safety"] = eo.safety;
  s["measured_steps"] = nsteps;
  s["cost_per_step_s"] = per_step;
  s["load_1min"] = load1();
  s["how"] =
      "projected: measured cost per step x steps for 5 periods at dt; the explicit phase error at "
      "its stability limit "
      "is far below 0.05 deg (9e-8 deg measured on the small cubic specimen, "
      "bench/results/accuracy_study_1Hz.json), "
      "so its time at 0.05 deg is this stability-limited time";
  exact_answers(c);
  json rows = json::array();
  for (std::size_t k = 0; k < c.freqs.size(); ++k) {
    const double f = c.freqs[k];
    const double steps = 5.0 / f / ei.dt();
    json r{{"freq_Hz", f}, {"steps", steps}, {"projected_wall_s", steps * per_step}};
    if (k < c.cvode_wall.size() && c.cvode_wall[k] > 0) {
      const json& cv = c.report["sections"]["cvode"]["condensed"][k];
      const bool meets = std::abs(cv["phase_error_deg"].get<double>()) <= 0.05;
      r["implicit_wall_s"] = c.cvode_wall[k];
      r["implicit_phase_error_deg"] = cv["phase_error_deg"];
      r["implicit_meets_accuracy"] = meets;
      r["speedup_at_equal_accuracy"] = steps * per_step / c.cvode_wall[k];
    }
    c.say("  explicit " + fmt("%g", f) + " Hz: " + fmt("%.3g", steps) + " steps x " +
          fmt("%.3g", per_step) + " s = " + fmt("%.3g", steps * per_step) + " s projected" +
          (r.contains("speedup_at_equal_accuracy")
               ? ", speedup at equal accuracy " +
                     fmt("%.3g", r["speedup_at_equal_accuracy"].get<double>())
               : std::string()));
    rows.push_back(r);
  }
  s["points"] = rows;
  s["accuracy_target_deg"] = 0.05;
  return s;
}

json section_creep(Context& c) {
  json s;
  SystemOptions o;
  o.drive = PlateDrive::loaded;
  const DemSystem sys(*c.specimen, seed002_bonds(), o);
  CreepOptions co;
  co.stress_Pa = 1e3;
  co.ramp_s = 1e-3;
  for (double t = 1e-2; t <= 1e4 * 1.0001; t *= 10.0) co.output_times_s.push_back(t);
  // Tolerance scale: the macroscopic creep strain at the end (as vedem simulate does).
  const double strain = co.stress_Pa * m0_30C().creep_compliance(1e4);
  reset_peak_rss();
  IntegratorSummary sum;
  auto t0 = Clock::now();
  const auto pts =
      creep_test(sys, co, bench_cvode_factory(LinearSolver::condensed, 2, strain), &sum);
  const double wall = seconds_since(t0);
  ExplicitIntegrator ei(
      sys, [](double) { return 0.0; }, ExplicitOptions{0.9, 0.0});
  const double steps = 1e4 / ei.dt();
  s["duration_s"] = 1e4;
  s["stress_Pa"] = co.stress_Pa;
  s["implicit"] = {{"wall_s", wall},
                   {"counters", integrator_summary_to_json(sum)},
                   {"peak_rss_bytes", peak_rss_bytes()},
                   {"load_1min", load1()},
                   {"J_end_1_per_Pa", pts.back().value}};
  s["explicit"] = {
      {"dt_s", ei.dt()},
      {"steps", steps},
      {"projected_wall_s", c.explicit_step_s > 0 ? steps * c.explicit_step_s : -1.0},
      {"how", "projected: 1e4 s / dt x the cost per step measured in the explicit section"}};
  c.say("  creep 1e4 s: CVODE " + std::to_string(sum.steps) + " steps, " + fmt("%.1f", wall) +
        " s; explicit would need " + fmt("%.3g", steps) + " steps (" +
        fmt("%.3g", steps * c.explicit_step_s / 86400.0 / 365.0) + " years)" + load_tag());
  return s;
}

json section_cvode_sweep(Context& c) {
  json s;
  const std::vector<double> f = sweep_frequencies();
  s["what"] =
      "31 CVODE DSR points 0.01 .. 100 Hz (as the cvode section: condensed solver, rtol 1e-6, 2 "
      "ramp + 3 "
      "steady cycles), spread over the MPI ranks, lowest frequency first";
  json rows = json::array();
  for (std::size_t k = 0; k < f.size(); ++k) rows.push_back(nullptr);
  std::vector<std::size_t> order(f.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  const auto t0 = Clock::now();
  auto work = [&](std::size_t k) { return cvode_work_item(*c.sys, f[k]); };
  auto done = [&](std::size_t k, const std::string& text) {
    rows[k] = cvode_item_result(text, f[k]);
    c.say("  cvode_sweep " + fmt("%.4g", f[k]) +
          " Hz: " + fmt("%.1f", rows[k]["wall_s"].get<double>()) + " s (rank " +
          std::to_string(rows[k]["rank"].get<int>()) + "), " +
          std::to_string(rows[k]["counters"]["steps"].get<long>()) + " steps, sweep at " +
          fmt("%.0f", seconds_since(t0)) + " s" + load_tag());
    c.report["sections"]["cvode_sweep"]["points"] = rows;
    c.save();
  };
  run_work_items(order, work, done, WorkQueueOptions{});
  if (!c.root) return s;
  const double wall = seconds_since(t0);
  FrequencySolverOptions fo;
  fo.reuse_factor = true;
  FrequencySolver fs(*c.sys, true, fo);
  const double mf = modulus_factor(*c.sys);
  double worst_phase = 0.0, worst_modulus = 0.0, cpu = 0.0, slowest = 0.0;
  long steps = 0;
  for (std::size_t k = 0; k < f.size(); ++k) {
    const auto r = fs.solve(omega_from_hz(f[k]));
    add_errors(rows[k], json{{"Gstar_Pa", std::abs(r.plate_stiffness) * mf},
                             {"phase_deg", phase_deg(r.plate_stiffness)}});
    worst_phase = std::max(worst_phase, std::abs(rows[k]["phase_error_deg"].get<double>()));
    worst_modulus = std::max(worst_modulus, std::abs(rows[k]["modulus_error_rel"].get<double>()));
    cpu += rows[k]["thread_cpu_s"].get<double>();
    slowest = std::max(slowest, rows[k]["wall_s"].get<double>());
    steps += rows[k]["counters"]["steps"].get<long>();
  }
  s["points"] = rows;
  s["ranks"] = process_world().size;
  s["sweep_wall_s"] = wall;
  s["target_wall_s"] = 300.0;
  s["target_met"] = wall < 300.0;
  s["sum_point_cpu_s"] = cpu;
  s["slowest_point_wall_s"] = slowest;
  s["total_steps"] = steps;
  s["max_abs_phase_error_deg"] = worst_phase;
  s["max_abs_modulus_error_rel"] = worst_modulus;
  s["specimen_build_s_per_process"] = c.report["specimen"]["build_s"];
  c.say("  cvode_sweep: 31 points on " + std::to_string(process_world().size) + " rank(s) in " +
        fmt("%.1f", wall) + " s (target 300 s), point CPU " + fmt("%.1f", cpu) +
        " s in all, worst phase error " + fmt("%.2e", worst_phase) + " deg" + load_tag());
  return s;
}

}  // namespace vedem::bench
