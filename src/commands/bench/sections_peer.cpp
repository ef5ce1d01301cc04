// The equal-accuracy sections of `vedem bench` (commands/bench.hpp): peer (CVODE at the automatic
// rtol against the density-scaled explicit peer at the automatic mass scale, both for the same
// target, measured side by side) and accuracy (error against wall time: CVODE at several rtol,
// explicit at several mass scales).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "commands/bench/context.hpp"
#include "vedem/core/constants.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/experiment/accuracy_target.hpp"
#include "vedem/experiment/mass_scale_choice.hpp"
#include "vedem/experiment/mscr_test.hpp"
#include "vedem/experiment/reference_cases.hpp"
#include "vedem/integrate/explicit_integrator.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/run/integrator_factory.hpp"
#include "vedem/run/integrator_json.hpp"
#include "vedem/run/mass_scale_json.hpp"

namespace vedem::bench {

namespace {

// The target both sides are tuned to: 0.05 deg in phase, 0.1 % in |G*| (and in J for creep).
const AccuracyTarget kTarget{0.05, 1e-3};
constexpr double kPeerSafety = 0.9;  // explicit step: 0.9 of the stability limit

ExplicitOptions peer_explicit() {
  ExplicitOptions e;
  e.safety = kPeerSafety;
  return e;
}

json exact_point(const DemSystem& sys, double f) {
  const FrequencyPoint p = frequency_point_exact(sys, f, true);
  return {{"Gstar_Pa", p.modulus_Pa}, {"phase_deg", p.phase_deg}, {"wall_s", p.wall_s}};
}

json point_json(const FrequencyPoint& p, const json& exact) {
  json j{{"wall_s", p.wall_s},       {"steps", p.summary.steps},
         {"Gstar_Pa", p.modulus_Pa}, {"phase_deg", p.phase_deg},
         {"steady", p.steady},       {"counters", integrator_summary_to_json(p.summary)},
         {"load_1min", load1()}};
  add_errors(j, exact);
  j["meets_target"] = std::abs(j["phase_error_deg"].get<double>()) <= *kTarget.phase_deg &&
                      std::abs(j["modulus_error_rel"].get<double>()) <= *kTarget.rel;
  return j;
}

MassScaleChoice dsr_choice(const Context& c, double f) {
  MassScaleOptions mo;
  mo.target = kTarget;
  return choose_mass_scale(*c.sys, f, mo);
}

DemSystem scaled(const Specimen& sp, double s, PlateDrive drive = PlateDrive::prescribed) {
  SystemOptions o;
  o.mass_scale = s;
  o.drive = drive;
  return DemSystem(sp, seed002_bonds(), o);
}

FrequencyPoint cvode_at(const DemSystem& sys, double f, double rtol) {
  CvodeOptions o;
  o.rtol = rtol;
  o.linear_solver = LinearSolver::condensed;
  return frequency_point_time(sys, f, DynamicTestOptions{}, cvode_factory(o, kStrain));
}

// The explicit stable step at the physical masses (mass scale s gives dt sqrt(s): w_max ~ 1 /
// sqrt(mass)).
double explicit_dt(const DemSystem& physical) {
  const ExplicitIntegrator ei(
      physical, [](double) { return 0.0; }, peer_explicit());
  return ei.dt();
}

}  // namespace

// The density-scaled explicit peer of a history test (creep, mscr) on the loaded plate: its mass
// scale chosen for the history target from the first reading t1_s on (as vedem simulate does),
// its cost per step measured over 2000 steps (500 quick) on the scaled system and projected to
// duration_s (a fixed step: steps x cost per step). Sets "explicit"; returns the projected wall s.
struct ExplicitProjection {
  json j;
  double steps = 0.0, wall_s = 0.0, mass_scale = 0.0;
};
ExplicitProjection explicit_history_projection(Context& c, const DemSystem& loaded, double t1_s,
                                               double duration_s) {
  MassScaleOptions mo;
  mo.target = AccuracyTarget{std::nullopt, *kTarget.rel};
  mo.budget_fraction = kHistoryInertiaBudget;
  mo.loaded_plate_inertia = loaded.plate_inertia();
  const MassScaleChoice ch = choose_mass_scale(*c.sys, history_equivalent_frequency_Hz(t1_s), mo);
  const DemSystem heavy = scaled(*c.specimen, ch.mass_scale, PlateDrive::loaded);
  ExplicitIntegrator ei(
      heavy, [](double) { return 0.0; }, peer_explicit());
  std::vector<double> y(static_cast<std::size_t>(heavy.state_size()), 0.0);
  ei.reset(0.0, y);
  const int nsteps = c.opt.quick ? 500 : 2000;
  const auto t0 = Clock::now();
  ei.advance(nsteps * ei.dt(), y);
  const double per_step = seconds_since(t0) / nsteps;
  ExplicitProjection p;
  p.steps = duration_s / ei.dt();
  p.wall_s = p.steps * per_step;
  p.mass_scale = ch.mass_scale;
  p.j = {
      {"mass_scale_choice", mass_scale_choice_to_json(ch)},
      {"dt_s", ei.dt()},
      {"steps", p.steps},
      {"cost_per_step_s", per_step},
      {"measured_steps", nsteps},
      {"projected_wall_s", p.wall_s},
      {"how", "projected: " + fmt("%g", duration_s) + " s / dt x the cost per step measured over " +
                  std::to_string(nsteps) + " steps on the scaled system"}};
  return p;
}

json section_peer(Context& c) {
  json s;
  s["what"] =
      "equal accuracy, measured side by side: CVODE (condensed, rtol = \"auto\": "
      "experiment/accuracy_target.hpp) against explicit velocity Verlet at safety 0.9 with the "
      "automatic density scaling (mass_scale = \"auto\": experiment/mass_scale_choice.hpp), both "
      "for 0.05 deg and 0.1 % |G*| against the frequency-domain answer at the physical masses; "
      "DSR points of 2 ramp + 3 steady cycles";
  s["target"] = {{"phase_deg", *kTarget.phase_deg}, {"modulus_rel", *kTarget.rel}};
  const std::vector<double> measured =
      c.opt.quick ? std::vector<double>{100.0} : std::vector<double>{100.0, 1.0, 0.01};
  const std::vector<double> all = c.opt.quick ? std::vector<double>{1.0, 100.0}
                                              : std::vector<double>{0.01, 0.1, 1.0, 10.0, 100.0};
  const double dt1 = explicit_dt(*c.sys);
  s["explicit_dt_physical_s"] = dt1;
  json rows = json::array();
  std::vector<double> cost_per_step;  // of each measured explicit point
  for (double f : all) {
    const bool run_explicit = std::find(measured.begin(), measured.end(), f) != measured.end();
    json r{{"freq_Hz", f}};
    const json ex = exact_point(*c.sys, f);
    r["exact"] = ex;
    const double rtol = cvode_rtol_for(kTarget, {f});
    const FrequencyPoint cv = cvode_at(*c.sys, f, rtol);
    r["cvode"] = point_json(cv, ex);
    r["cvode"]["rtol"] = rtol;
    const MassScaleChoice ch = dsr_choice(c, f);
    r["mass_scale_choice"] = mass_scale_choice_to_json(ch);
    const double steps_needed = 5.0 / f / (dt1 * std::sqrt(ch.mass_scale));
    r["explicit_steps_at_choice"] = steps_needed;
    if (run_explicit) {
      const DemSystem sys = scaled(*c.specimen, ch.mass_scale);
      const FrequencyPoint p =
          frequency_point_time(sys, f, DynamicTestOptions{}, explicit_factory(peer_explicit()));
      r["explicit"] = point_json(p, ex);
      r["explicit"]["mass_scale"] = ch.mass_scale;
      r["explicit"]["cost_per_step_s"] = p.wall_s / p.summary.steps;
      r["explicit"]["how"] = "measured";
      cost_per_step.push_back(p.wall_s / p.summary.steps);
      r["speedup_at_equal_accuracy"] = p.wall_s / cv.wall_s;
    }
    c.say("  peer " + fmt("%g", f) + " Hz: CVODE rtol " + fmt("%.2g", rtol) + " " +
          fmt("%.1f", cv.wall_s) + " s (" + std::to_string(cv.summary.steps) +
          " steps, phase error " + fmt("%.2g", r["cvode"]["phase_error_deg"].get<double>()) +
          " deg); mass scale " + fmt("%.3g", ch.mass_scale) +
          (run_explicit
               ? ", explicit " + fmt("%.1f", r["explicit"]["wall_s"].get<double>()) + " s (" +
                     std::to_string(r["explicit"]["steps"].get<long>()) + " steps, phase error " +
                     fmt("%.2g", r["explicit"]["phase_error_deg"].get<double>()) +
                     " deg), speedup " + fmt("%.3g", r["speedup_at_equal_accuracy"].get<double>())
               : std::string(", explicit projected below")) +
          load_tag());
    rows.push_back(r);
    s["points"] = rows;
    c.report["sections"]["peer"] = s;
    c.save();
  }
  // Projection of the explicit side from the measured cost per step (mean), and how well it
  // agrees where the point was measured (each measured point projected from the others' mean).
  double mean = 0.0;
  for (double x : cost_per_step) mean += x;
  mean /= static_cast<double>(cost_per_step.size());
  s["explicit_mean_cost_per_step_s"] = mean;
  json agreement = json::array();
  for (auto& r : rows) {
    const double steps = r["explicit_steps_at_choice"].get<double>();
    const double cvw = r["cvode"]["wall_s"].get<double>();
    r["explicit_projected_wall_s"] = steps * mean;
    r["speedup_projected"] = steps * mean / cvw;
    // The physical-density peer (mass scale 1), projected the same way: the figure older benches
    // reported as the explicit time.
    const double steps1 = 5.0 / r["freq_Hz"].get<double>() / dt1;
    r["physical_density"] = {{"steps", steps1},
                             {"projected_wall_s", steps1 * mean},
                             {"speedup_projected", steps1 * mean / cvw}};
    if (r.contains("explicit") && cost_per_step.size() > 1) {
      double others = 0.0;
      for (double x : cost_per_step)
        if (x != r["explicit"]["cost_per_step_s"].get<double>()) others += x;
      others /= static_cast<double>(cost_per_step.size() - 1);
      agreement.push_back({{"freq_Hz", r["freq_Hz"]},
                           {"measured_wall_s", r["explicit"]["wall_s"]},
                           {"projected_from_others_s", steps * others},
                           {"ratio", steps * others / r["explicit"]["wall_s"].get<double>()}});
    }
  }
  s["points"] = rows;
  s["projection_agreement"] = agreement;
  c.report["sections"]["peer"] = s;
  c.save();
  // Creep 1e-3 .. 1e4 s, 1 kPa, ramp 1e-3 s: CVODE at the automatic rtol for 0.1 % from the first
  // output time (tolerance scales from the strain there), checked against a run at rtol / 10;
  // explicit at the automatic mass scale, projected from its measured cost per step (1e4 s of it
  // is ~1e8 steps or more: days).
  {
    json cr;
    SystemOptions lo;
    lo.drive = PlateDrive::loaded;
    const DemSystem loaded(*c.specimen, seed002_bonds(), lo);
    CreepOptions co;
    co.stress_Pa = 1e3;
    co.ramp_s = 1e-3;
    for (double t = 1e-3; t <= 1e4 * 1.0001; t *= std::sqrt(10.0)) co.output_times_s.push_back(t);
    const double strain_t1 = co.stress_Pa * m0_30C().creep_compliance(co.output_times_s.front());
    const double rtol = cvode_rtol_for(AccuracyTarget{std::nullopt, *kTarget.rel}, {});
    auto run = [&](double tol, IntegratorSummary& sum) {
      CvodeOptions o;
      o.rtol = tol;
      o.max_order = 2;
      o.linear_solver = LinearSolver::condensed;
      return creep_test(loaded, co, cvode_factory(o, strain_t1), &sum);
    };
    IntegratorSummary s1, s2;
    auto t0 = Clock::now();
    const auto h = run(rtol, s1);
    const double wall = seconds_since(t0);
    t0 = Clock::now();
    const auto href = run(rtol / 10.0, s2);
    const double wall_ref = seconds_since(t0);
    double worst = 0.0;
    for (std::size_t i = 0; i < h.size(); ++i)
      worst = std::max(worst, std::abs(h[i].value / href[i].value - 1));
    cr["cvode"] = {{"rtol", rtol},
                   {"wall_s", wall},
                   {"steps", s1.steps},
                   {"counters", integrator_summary_to_json(s1)},
                   {"max_rel_change_vs_rtol_over_10", worst},
                   {"rtol_over_10_wall_s", wall_ref},
                   {"rtol_over_10_steps", s2.steps},
                   {"load_1min", load1()}};
    const ExplicitProjection ex =
        explicit_history_projection(c, loaded, co.output_times_s.front(), 1e4);
    cr["explicit"] = ex.j;
    cr["speedup_projected"] = ex.wall_s / wall;
    c.say("  peer creep 1e4 s: CVODE rtol " + fmt("%.2g", rtol) + " " + fmt("%.1f", wall) + " s (" +
          std::to_string(s1.steps) + " steps, change at rtol/10 " + fmt("%.2g", worst) +
          "); explicit at mass scale " + fmt("%.3g", ex.mass_scale) + ": " + fmt("%.3g", ex.steps) +
          " steps, " + fmt("%.3g", ex.wall_s) + " s projected; speedup " +
          fmt("%.3g", ex.wall_s / wall) + load_tag());
    s["creep"] = cr;
  }
  s["mscr"] = "see the section mscr (vedem bench --sections mscr)";
  return s;
}

json section_mscr(Context& c) {
  // The MSCR protocol (T 350-19, 200 s, 40 load ramps of 1 ms) on the same specimen with the
  // loaded plate, at the history target (1e-3 on the strains read): CVODE measured over the
  // whole protocol (and again at rtol / 10 for its error); explicit at its automatic mass scale
  // (chosen from t1 = ramp_s, as vedem simulate does for mscr), its cost per step measured and
  // projected to the protocol's 200 s (a fixed step: the projection is steps x cost per step).
  json mr;
  SystemOptions lo = c.sys->options();
  lo.drive = PlateDrive::loaded;
  const DemSystem loaded(*c.specimen, seed002_bonds(), lo);
  MscrTestOptions mo;
  if (c.opt.quick) mo.protocol.cycles = 1;
  const double strain_scale =
      mo.protocol.stresses_Pa.front() * m0_30C().creep_compliance(mo.protocol.creep_s);
  const double rtol = cvode_rtol_for(AccuracyTarget{std::nullopt, *kTarget.rel}, {});
  auto run = [&](double tol) {
    CvodeOptions o;
    o.rtol = tol;
    o.max_order = 2;
    o.linear_solver = LinearSolver::condensed;
    return mscr_test(loaded, mo, cvode_factory(o, strain_scale));
  };
  const MscrTestResult a = run(rtol);
  const MscrTestResult b = run(rtol / 10.0);
  double worst = 0.0;
  for (std::size_t k = 0; k < a.mscr.cycles.size(); ++k) {
    worst = std::max(worst, std::abs(a.mscr.cycles[k].ec / b.mscr.cycles[k].ec - 1));
    worst = std::max(worst, std::abs(a.mscr.cycles[k].er / b.mscr.cycles[k].er - 1));
  }
  mr["protocol"] = {{"cycles_per_stress", mo.protocol.cycles},
                    {"stresses_Pa", mo.protocol.stresses_Pa},
                    {"duration_s", mo.protocol.duration_s()},
                    {"ramp_s", mo.ramp_s}};
  mr["cvode"] = {
      {"rtol", rtol},
      {"wall_s", a.wall_s},
      {"steps", a.summary.steps},
      {"counters", integrator_summary_to_json(a.summary)},
      {"R_fraction", {a.mscr.per_stress.front().R_fraction, a.mscr.per_stress.back().R_fraction}},
      {"max_rel_change_vs_rtol_over_10", worst},
      {"rtol_over_10_wall_s", b.wall_s},
      {"rtol_over_10_steps", b.summary.steps},
      {"load_1min", load1()}};
  const ExplicitProjection ex =
      explicit_history_projection(c, loaded, mo.ramp_s, mo.protocol.duration_s());
  mr["explicit"] = ex.j;
  mr["speedup_projected"] = ex.wall_s / a.wall_s;
  c.say("  peer mscr " + fmt("%g", mo.protocol.duration_s()) + " s: CVODE rtol " +
        fmt("%.2g", rtol) + " " + fmt("%.1f", a.wall_s) + " s (" + std::to_string(a.summary.steps) +
        " steps, change at rtol/10 " + fmt("%.2g", worst) + "); explicit at mass scale " +
        fmt("%.3g", ex.mass_scale) + ": " + fmt("%.3g", ex.steps) + " steps, " +
        fmt("%.3g", ex.wall_s) + " s projected; speedup " + fmt("%.3g", ex.wall_s / a.wall_s) +
        load_tag());
  return mr;
}

json section_accuracy(Context& c) {
  json s;
  s["what"] =
      "error against wall time of one DSR point: CVODE (condensed) at rtol 3e-4 .. 1e-6, explicit "
      "(safety 0.9) at multiples of the automatic mass scale; errors against the frequency-domain "
      "answer at the physical masses";
  const std::vector<double> freqs =
      c.opt.quick ? std::vector<double>{100.0} : std::vector<double>{100.0, 1.0, 0.01};
  json per = json::array();
  for (double f : freqs) {
    json fj{{"freq_Hz", f}};
    const json ex = exact_point(*c.sys, f);
    fj["exact"] = ex;
    const MassScaleChoice ch = dsr_choice(c, f);
    fj["mass_scale_choice"] = mass_scale_choice_to_json(ch);
    json rows = json::array();
    const std::vector<double> rtols = c.opt.quick
                                          ? std::vector<double>{1e-4, 1e-6}
                                          : std::vector<double>{3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6};
    for (double rtol : rtols) {
      json r = point_json(cvode_at(*c.sys, f, rtol), ex);
      r["integrator"] = "cvode";
      r["setting"] = rtol;
      rows.push_back(r);
      c.say("  accuracy " + fmt("%g", f) + " Hz cvode rtol " + fmt("%g", rtol) + ": " +
            fmt("%.2e", r["phase_error_deg"].get<double>()) + " deg, " +
            fmt("%.1f", r["wall_s"].get<double>()) + " s" + load_tag());
    }
    // The 0.01 Hz explicit runs below the chosen scale take hours: from 16x up only there (the
    // chosen scale itself is the peer section's point).
    const std::vector<double> factors = c.opt.quick ? std::vector<double>{1.0, 4.0}
                                        : f < 0.1   ? std::vector<double>{16.0, 64.0}
                                                    : std::vector<double>{0.25, 1.0, 4.0, 16.0};
    for (double k : factors) {
      const DemSystem sys = scaled(*c.specimen, k * ch.mass_scale);
      json r = point_json(
          frequency_point_time(sys, f, DynamicTestOptions{}, explicit_factory(peer_explicit())),
          ex);
      r["integrator"] = "explicit";
      r["setting"] = k * ch.mass_scale;
      r["times_chosen_scale"] = k;
      rows.push_back(r);
      c.say("  accuracy " + fmt("%g", f) + " Hz explicit mass scale " +
            fmt("%.3g", k * ch.mass_scale) + ": " +
            fmt("%.2e", r["phase_error_deg"].get<double>()) + " deg, " +
            fmt("%.1f", r["wall_s"].get<double>()) + " s" + load_tag());
      fj["runs"] = rows;
      s["frequencies"] = per;
      s["frequencies"].push_back(fj);
      c.report["sections"]["accuracy"] = s;
      c.save();
    }
    fj["runs"] = rows;
    // CSV and, with gnuplot, a PNG of both fronts.
    const std::string tag = "accuracy_" + fmt("%g", f) + "Hz";
    std::string csv =
        "integrator,setting,abs_phase_error_deg,abs_modulus_error_rel,steps,wall_s,load_1min\n";
    for (const json& r : rows)
      csv += r["integrator"].get<std::string>() + "," + fmt("%.6g", r["setting"].get<double>()) +
             "," + fmt("%.6g", std::abs(r["phase_error_deg"].get<double>())) + "," +
             fmt("%.6g", std::abs(r["modulus_error_rel"].get<double>())) + "," +
             std::to_string(r["steps"].get<long>()) + "," + fmt("%.6g", r["wall_s"].get<double>()) +
             "," + fmt("%.3g", r["load_1min"].get<double>()) + "\n";
    const std::string dir = c.opt.out_dir + "/";
    io::write_file_atomic(dir + tag + ".csv", csv);
    const std::string gp =
        "set terminal pngcairo size 900,600\nset output '" + dir + tag +
        ".png'\nset datafile separator ','\nset logscale xy\nset grid\nset key top right\n"
        "set xlabel 'wall time of the point [s]'\nset ylabel '|phase error| [deg]'\n"
        "set title 'DSR point at " +
        fmt("%g", f) + " Hz, " + std::to_string(c.sys->state_size()) +
        " states: error against cost (target 0.05 deg dashed)'\n"
        "plot '" +
        dir + tag +
        ".csv' using (strcol(1) eq 'cvode' ? $6 : 1/0):3 with linespoints pt 7 title 'CVODE "
        "(rtol)', \\\n  '" +
        dir + tag +
        ".csv' using (strcol(1) eq 'explicit' ? $6 : 1/0):3 with linespoints pt 5 title 'explicit, "
        "density-scaled (mass scale)', \\\n  0.05 with lines dt 2 lc rgb 'black' notitle\n";
    io::write_file_atomic(dir + tag + ".gp", gp);
    if (std::system("command -v gnuplot > /dev/null 2>&1") == 0 &&
        std::system(("gnuplot '" + dir + tag + ".gp' 2> /dev/null").c_str()) == 0)
      fj["png"] = tag + ".png";
    fj["csv"] = tag + ".csv";
    per.push_back(fj);
    s["frequencies"] = per;
    c.report["sections"]["accuracy"] = s;
    c.save();
  }
  return s;
}

}  // namespace vedem::bench
