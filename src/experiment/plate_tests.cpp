#include "vedem/experiment/plate_tests.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>

#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/experiment/harmonic_fit.hpp"
#include "vedem/integrate/frequency_solver.hpp"

namespace vedem {

namespace {
void check_times(const std::vector<double>& t, const char* what) {
  if (t.empty()) throw Error(std::string(what) + ": output_times_s is empty");
  for (std::size_t i = 0; i < t.size(); ++i) {
    require_positive_finite(std::string(what) + " output_times_s[" + std::to_string(i) + "]", t[i]);
    if (i > 0 && !(t[i] > t[i - 1]))
      throw Error(std::string(what) + " output_times_s[" + std::to_string(i) +
                  "] = " + format_value(t[i]) + " must be greater than the one before");
  }
}
// A time-domain run in segments: advances the integrator, takes the scheduled checkpoints
// (CheckpointPolicy, plate_tests.hpp) on the way, restarts at the restart times
// (LoadHistoryOptions, plate_tests.hpp) and answers stop requests. With no checkpoints, no
// restart times and no resume it is one integrator from rest, exactly the plain run.
class SegmentedRun {
 public:
  // end_s: the simulated time the test ends at (for progress reports). restarts: increasing
  // times > 0 at which the integrator restarts, each seeing the input held beyond the next one.
  SegmentedRun(const DemSystem& sys, PlateInput input, const IntegratorFactory& make,
               const CheckpointPolicy& pol, std::string test, double end_s,
               std::function<void(TestCheckpoint&)> fill, std::vector<double> restarts = {})
      : sys_(sys),
        input_(std::move(input)),
        make_(make),
        pol_(pol),
        test_(std::move(test)),
        fill_(std::move(fill)),
        restarts_(std::move(restarts)),
        end_s_(end_s),
        wall0_(std::chrono::steady_clock::now()),
        last_report_(wall0_) {
    pol_.validate();
    double t0 = 0.0;
    y_.assign(static_cast<std::size_t>(sys.state_size()), 0.0);
    if (pol_.resume) {
      const TestCheckpoint& c = *pol_.resume;
      if (c.test != test_)
        throw Error("checkpoint of a " + c.test + " test cannot resume a " + test_ + " test");
      if (c.y.size() != y_.size())
        throw Error("checkpoint state has " + std::to_string(c.y.size()) + " entries, the system " +
                    std::to_string(y_.size()));
      t0 = c.t_s;
      if (c.scheduled) last_scheduled_ = c.t_s;
      y_ = c.y;
      done_ = c.counters;
    }
    t_start_ = t0;
    next_restart_ = static_cast<std::size_t>(
        std::upper_bound(restarts_.begin(), restarts_.end(), t0) - restarts_.begin());
    integ_ = start(t0);
    if (pol_.every_s > 0.0) {
      next_k_ = static_cast<long>(std::floor(t0 / pol_.every_s)) + 1;
      while (next_k_ * pol_.every_s <= t0) ++next_k_;
    }
  }
  const std::vector<double>& y() const { return y_; }
  // Advances to t, taking the checkpoints and restarts due strictly before t (the caller's
  // position, as its fill reads it, is "t not yet reached"); a restart due at t follows in after().
  void advance(double t) {
    for (;;) {
      const double tc = pol_.every_s > 0.0 ? next_time() : kNever;
      const double tr = next_restart_ < restarts_.size() ? restarts_[next_restart_] : kNever;
      const double te = std::min(tc, tr);
      if (!(te < t)) break;
      advance_to(te);
      report(te);
      if (tc == te) {
        take(te, true);  // restarts there too
        skip_restarts(te);
        poll(te);
      } else {
        skip_restarts(te);
        restart(te);
      }
    }
    advance_to(t);
    report(t);
  }
  // After the caller recorded what it reads at t: the checkpoint due at t (or else the restart due
  // at t), then a stop request.
  void after(double t) {
    const bool restart_due = next_restart_ < restarts_.size() && restarts_[next_restart_] == t;
    skip_restarts(t);
    if (pol_.every_s > 0.0 && next_time() == t)
      take(t, true);
    else if (restart_due)
      restart(t);
    poll(t);
  }
  IntegratorSummary summary() const {
    IntegratorSummary s = done_;
    add_integrator_counters(s, integ_->summary());
    return s;
  }

 private:
  static constexpr double kNever = std::numeric_limits<double>::infinity();
  double next_time() const { return static_cast<double>(next_k_) * pol_.every_s; }
  void skip_restarts(double t) {
    while (next_restart_ < restarts_.size() && restarts_[next_restart_] <= t) ++next_restart_;
  }
  // The input an integrator started at t0 sees: input_ held beyond the first restart time after
  // t0 (input_ itself without restart times).
  PlateInput segment_input(double t0) const {
    const auto it = std::upper_bound(restarts_.begin(), restarts_.end(), t0);
    if (it == restarts_.end()) return input_;
    const double hold = *it;
    return [in = input_, hold](double t) { return in(std::min(t, hold)); };
  }
  // A restart at t without a checkpoint (LoadHistoryOptions::restart_times_s): the same
  // integrator with the next segment's input where it can (CVODE keeps its stored factors), else a
  // new one.
  void restart(double t) {
    add_integrator_counters(done_, integ_->summary());
    if (!integ_->restart(t, y_, segment_input(t))) integ_ = start(t);
  }
  // A new integrator from (t0, y_), with an interrupt that reports progress and answers a stop
  // request within kInterruptEvery_s of wall time even inside one long advance.
  static constexpr double kInterruptEvery_s = 0.2;
  std::unique_ptr<Integrator> start(double t0) {
    std::unique_ptr<Integrator> in = make_(sys_, segment_input(t0));
    in->reset(t0, y_);
    if (pol_.stop_requested || pol_.progress) {
      Integrator* raw = in.get();
      in->set_interrupt(
          [this, raw] {
            report(raw->time());
            return pol_.stop_requested && pol_.stop_requested();
          },
          kInterruptEvery_s);
    }
    return in;
  }
  // integ_->advance(t); when the interrupt ended it early on a stop request, the stop (poll): an
  // unscheduled checkpoint at the time reached (no scheduled checkpoints) or none (with them).
  void advance_to(double t) {
    integ_->advance(t, y_);
    while (integ_->interrupted()) {
      poll(integ_->time());  // throws on a stop request
      integ_->advance(t, y_);
    }
  }
  // A progress report at simulated time t, when one is due (CheckpointPolicy::progress).
  void report(double t) {
    if (!pol_.progress) return;
    const auto now = std::chrono::steady_clock::now();
    if (pol_.progress_every_s > 0.0 &&
        std::chrono::duration<double>(now - last_report_).count() < pol_.progress_every_s)
      return;
    last_report_ = now;
    TestProgress p;
    p.test = test_;
    p.t_s = t;
    p.end_s = end_s_;
    p.steps = summary().steps;
    p.wall_s = std::chrono::duration<double>(now - wall0_).count();
    p.left_s = t > t_start_ ? p.wall_s * std::max(0.0, end_s_ - t) / (t - t_start_) : 0.0;
    pol_.progress(p);
  }
  TestCheckpoint snapshot(double t, bool scheduled) {
    TestCheckpoint c;
    c.test = test_;
    c.t_s = t;
    c.y = y_;
    c.scheduled = scheduled;
    fill_(c);
    c.counters = summary();
    return c;
  }
  // A scheduled checkpoint: saved, then the integrator restarts from it (as a resumed run does).
  void take(double t, bool scheduled) {
    const TestCheckpoint c = snapshot(t, scheduled);
    if (pol_.save) pol_.save(c);
    add_integrator_counters(done_, integ_->summary());
    integ_ = start(t);
    ++next_k_;
    just_saved_ = t;
    last_scheduled_ = t;
  }
  void poll(double t) {
    if (!pol_.stop_requested || !pol_.stop_requested()) return;
    if (pol_.every_s >
        0.0)  // resumed from the last scheduled checkpoint: the same arithmetic as without the stop
      throw TestStopped(test_ + " test stopped on request at t = " + format_value(t) +
                        " s; it resumes from its last scheduled checkpoint (" +
                        (last_scheduled_ > 0.0 ? "t = " + format_value(last_scheduled_) + " s"
                                               : std::string("none yet: from the start")) +
                        ")");
    if (just_saved_ != t && pol_.save) pol_.save(snapshot(t, false));
    throw TestStopped(test_ + " test stopped on request at t = " + format_value(t) +
                      " s after writing a checkpoint");
  }

  const DemSystem& sys_;
  PlateInput input_;
  const IntegratorFactory& make_;
  const CheckpointPolicy& pol_;
  std::string test_;
  std::function<void(TestCheckpoint&)> fill_;
  std::vector<double> restarts_;
  std::size_t next_restart_ = 0;
  std::unique_ptr<Integrator> integ_;
  std::vector<double> y_;
  IntegratorSummary done_;
  long next_k_ = 0;
  double just_saved_ = -1.0;
  double last_scheduled_ = 0.0;  // the last scheduled checkpoint taken (or resumed from) [s]
  double end_s_ = 0.0, t_start_ = 0.0;
  std::chrono::steady_clock::time_point wall0_, last_report_;
};
}  // namespace

double smooth_ramp(double t, double T) {
  if (T <= 0.0 || t >= T) return 1.0;
  if (t <= 0.0) return 0.0;
  const double x = t / T;
  return x * x * x * x * (35.0 + x * (-84.0 + x * (70.0 - 20.0 * x)));
}

double modulus_factor(const DemSystem& s) {
  const double r = s.radius_m(), h = s.height_m();
  return s.options().mode == PlateMode::torsion ? 2.0 * h / (kPi * r * r * r * r)
                                                : h / (kPi * r * r);
}

double plate_amplitude(const DemSystem& s, double strain) {
  return s.options().mode == PlateMode::torsion ? strain * s.height_m() / s.radius_m()
                                                : strain * s.height_m();
}

void DynamicTestOptions::validate() const {
  require_positive_finite("strain", strain);
  if (ramp_cycles < 0)
    throw Error("ramp_cycles = " + std::to_string(ramp_cycles) + " must be >= 0");
  if (fit_cycles < 1) throw Error("fit_cycles = " + std::to_string(fit_cycles) + " must be >= 1");
  if (steady_cycles < std::max(2, fit_cycles))
    throw Error("steady_cycles = " + std::to_string(steady_cycles) +
                " must be >= max(2, fit_cycles = " + std::to_string(fit_cycles) + ")");
  if (samples_per_cycle < 8)
    throw Error("samples_per_cycle = " + std::to_string(samples_per_cycle) + " must be >= 8");
  require_positive_finite("cycle_tolerance", cycle_tolerance);
}

FrequencyPoint frequency_point_exact(const DemSystem& system, double f, bool inertia,
                                     const FrequencySolverOptions& options) {
  require_positive_finite("freq_Hz", f);
  const auto t0 = std::chrono::steady_clock::now();
  FrequencySolver solver(system, inertia, options);
  const auto r = solver.solve(omega_from_hz(f));
  FrequencyPoint p;
  p.freq_Hz = f;
  p.modulus_Pa = std::abs(r.plate_stiffness) * modulus_factor(system);
  p.phase_deg = std::arg(r.plate_stiffness) * kDegPerRad;
  p.integrator = "frequency";
  p.wall_s = seconds_since(t0);
  return p;
}

FrequencyPoint frequency_point_time(const DemSystem& system, double f,
                                    const DynamicTestOptions& opt, const IntegratorFactory& make) {
  return frequency_point_time(system, f, opt, make, CheckpointPolicy{});
}

FrequencyPoint frequency_point_time(const DemSystem& system, double f,
                                    const DynamicTestOptions& opt, const IntegratorFactory& make,
                                    const CheckpointPolicy& checkpoints) {
  require_positive_finite("freq_Hz", f);
  opt.validate();
  if (system.plate_node() >= 0) throw Error("a dynamic frequency point needs a prescribed plate");
  const auto t0 = std::chrono::steady_clock::now();
  const double w = omega_from_hz(f), period = 1.0 / f, s0 = plate_amplitude(system, opt.strain);
  const double Tr = opt.ramp_cycles * period;
  const PlateInput input = [=](double t) { return s0 * smooth_ramp(t, Tr) * std::sin(w * t); };
  const int total = opt.ramp_cycles + opt.steady_cycles;
  const int n = opt.samples_per_cycle;
  std::vector<double> ts, torque, angle;
  long next = 0;  // the next sample, 0-based over all cycles
  if (checkpoints.resume) {
    const TestCheckpoint& c = *checkpoints.resume;
    ts = c.ts;
    torque = c.reaction;
    angle = c.drive;
    next = c.next;
    if (next < 0 || next > static_cast<long>(total) * n)
      throw Error("checkpoint sample " + std::to_string(next) + " is outside the run's " +
                  std::to_string(static_cast<long>(total) * n) + " samples");
  }
  SegmentedRun run(system, input, make, checkpoints, "dynamic", total * period,
                   [&](TestCheckpoint& c) {
                     c.next = next;
                     c.ts = ts;
                     c.reaction = torque;
                     c.drive = angle;
                   });
  const int first_kept = total - opt.fit_cycles - 1;  // keep one more cycle for the agreement check
  for (long j = next; j < static_cast<long>(total) * n; ++j) {
    const int cyc = static_cast<int>(j / n), k = static_cast<int>(j % n) + 1;
    const double t = (cyc + static_cast<double>(k) / n) * period;
    run.advance(t);
    const std::vector<double>& y = run.y();
    if (cyc >= first_kept) {
      ts.push_back(t);
      torque.push_back(system.plate_reaction(y.data(), input(t)));
      angle.push_back(input(t));
    }
    next = j + 1;
    run.after(t);
  }
  // Read the last fit_cycles cycles together, and the last two single cycles apart.
  auto slice = [&](const std::vector<double>& v, int from_cycle, int cycles) {
    const auto a = v.begin() + static_cast<long>(from_cycle) * n;
    return std::vector<double>(a, a + static_cast<long>(cycles) * n);
  };
  const int kept = total - first_kept;
  auto read = [&](int from, int cycles) {
    const auto tt = slice(ts, from, cycles);
    const HarmonicFit T = fit_harmonic(tt, slice(torque, from, cycles), w);
    const HarmonicFit S = fit_harmonic(tt, slice(angle, from, cycles), w);
    return std::pair<double, double>(T.amplitude / S.amplitude, T.phase_rad - S.phase_rad);
  };
  const auto [ratio, lag] = read(kept - opt.fit_cycles, opt.fit_cycles);
  const auto [r1, l1] = read(kept - 2, 1);
  const auto [r2, l2] = read(kept - 1, 1);
  FrequencyPoint p;
  p.freq_Hz = f;
  p.modulus_Pa = ratio * modulus_factor(system);
  double ph = lag * kDegPerRad;
  while (ph > 180.0) ph -= 360.0;
  while (ph <= -180.0) ph += 360.0;
  p.phase_deg = ph;
  p.summary = run.summary();
  p.integrator = p.summary.integrator;
  p.cycles_used = opt.fit_cycles;
  p.cycle_amplitude_change = std::abs(r2 / r1 - 1.0);
  p.cycle_phase_change_deg = std::abs(l2 - l1) * kDegPerRad;
  p.steady =
      p.cycle_amplitude_change <= opt.cycle_tolerance && std::abs(l2 - l1) <= opt.cycle_tolerance;
  p.wall_s = seconds_since(t0);
  return p;
}

void CreepOptions::validate() const {
  require_positive_finite("stress_Pa", stress_Pa);
  require_positive_finite("ramp_s", ramp_s);
  require_non_negative_finite("unload_at_s", unload_at_s);
  if (unload_at_s > 0.0 && unload_at_s < ramp_s)
    throw Error("unload_at_s = " + format_value(unload_at_s) +
                " s must be 0 (no unloading) or at least ramp_s = " + format_value(ramp_s) + " s");
  check_times(output_times_s, "creep");
}

void RelaxationOptions::validate() const {
  require_positive_finite("strain", strain);
  require_positive_finite("ramp_s", ramp_s);
  check_times(output_times_s, "relaxation");
}

std::vector<HistoryPoint> creep_test(const DemSystem& system, const CreepOptions& opt,
                                     const IntegratorFactory& make, IntegratorSummary* summary) {
  return creep_test(system, opt, make, summary, CheckpointPolicy{});
}

// The history tests (creep, relaxation): one output at each output time, checkpointed.
namespace {
std::vector<HistoryPoint> history_run(
    const DemSystem& system, const std::vector<double>& times, PlateInput input,
    const IntegratorFactory& make, IntegratorSummary* summary, const CheckpointPolicy& checkpoints,
    const std::string& test,
    const std::function<HistoryPoint(double, const std::vector<double>&)>& read,
    std::vector<double> restarts = {}) {
  std::vector<HistoryPoint> out;
  long next = 0;
  if (checkpoints.resume) {
    out = checkpoints.resume->history;
    next = checkpoints.resume->next;
    if (next < 0 || next > static_cast<long>(times.size()) || static_cast<long>(out.size()) != next)
      throw Error("checkpoint output index " + std::to_string(next) + " does not fit the test's " +
                  std::to_string(times.size()) + " output times (" + std::to_string(out.size()) +
                  " recorded)");
  }
  SegmentedRun run(
      system, std::move(input), make, checkpoints, test, times.back(),
      [&](TestCheckpoint& c) {
        c.next = next;
        c.history = out;
      },
      std::move(restarts));
  for (long i = next; i < static_cast<long>(times.size()); ++i) {
    const double t = times[static_cast<std::size_t>(i)];
    run.advance(t);
    out.push_back(read(t, run.y()));
    next = i + 1;
    run.after(t);
  }
  if (summary) *summary = run.summary();
  return out;
}
}  // namespace

namespace {
// A loaded-plate run: the plate load `input`, the nominal stress it gives `stress` (for the
// readings), the strain read at each output time (creep_test, load_history_test).
std::vector<HistoryPoint> loaded_plate_run(
    const DemSystem& system, const std::vector<double>& times, PlateInput input,
    std::function<double(double)> stress, double reference_stress_Pa, const IntegratorFactory& make,
    IntegratorSummary* summary, const CheckpointPolicy& checkpoints, const std::string& test,
    std::vector<double> restarts) {
  const double r = system.radius_m(), h = system.height_m();
  const bool torsion = system.options().mode == PlateMode::torsion;
  const std::int64_t ps = system.node_offset(system.plate_node());
  return history_run(
      system, times, std::move(input), make, summary, checkpoints, test,
      [&](double t, const std::vector<double>& y) {
        HistoryPoint p;
        p.t_s = t;
        p.strain = torsion ? y[ps] * r / h : y[ps] / h;
        p.stress_Pa = stress(t);
        p.value = p.strain / reference_stress_Pa;
        return p;
      },
      std::move(restarts));
}

// The plate load per unit nominal stress: T = tau pi r^3 / 2, or F = sigma pi r^2.
double load_per_Pa(const DemSystem& system) {
  const double r = system.radius_m();
  return system.options().mode == PlateMode::torsion ? kPi * r * r * r / 2.0 : kPi * r * r;
}

}  // namespace

std::vector<HistoryPoint> creep_test(const DemSystem& system, const CreepOptions& opt,
                                     const IntegratorFactory& make, IntegratorSummary* summary,
                                     const CheckpointPolicy& checkpoints) {
  opt.validate();
  if (system.plate_node() < 0)
    throw Error("a creep test needs a loaded plate (PlateDrive::loaded)");
  const double r = system.radius_m();
  const bool torsion = system.options().mode == PlateMode::torsion;
  // Load that gives the nominal stress: T = tau pi r^3 / 2, or F = sigma pi r^2 (the same
  // arithmetic as load_per_Pa x stress_Pa, kept as it was).
  const double load = torsion ? opt.stress_Pa * kPi * r * r * r / 2.0 : opt.stress_Pa * kPi * r * r;
  const double Tr = opt.ramp_s, tu = opt.unload_at_s;
  // r(t) - r(t - tu): smooth_ramp is 0 for negative times.
  const auto level = [=](double t) {
    return smooth_ramp(t, Tr) - (tu > 0.0 ? smooth_ramp(t - tu, Tr) : 0.0);
  };
  const PlateInput input = [=](double t) { return load * level(t); };
  const double s0 = opt.stress_Pa;
  return loaded_plate_run(system, opt.output_times_s, input,
                          [=](double t) { return s0 * level(t); }, s0, make, summary, checkpoints,
                          "creep", {});
}

void LoadHistoryOptions::validate() const {
  if (test.empty()) throw Error("load history: test name is empty");
  if (!stress_Pa) throw Error("load history " + test + ": stress_Pa(t) is not set");
  require_positive_finite(test + " reference_stress_Pa", reference_stress_Pa);
  check_times(output_times_s, test.c_str());
  for (std::size_t i = 0; i < restart_times_s.size(); ++i) {
    require_positive_finite(test + " restart_times_s[" + std::to_string(i) + "]",
                            restart_times_s[i]);
    if (i > 0 && !(restart_times_s[i] > restart_times_s[i - 1]))
      throw Error(test + " restart_times_s[" + std::to_string(i) + "] = " +
                  format_value(restart_times_s[i]) + " must be greater than the one before");
  }
}

std::vector<HistoryPoint> load_history_test(const DemSystem& system, const LoadHistoryOptions& opt,
                                            const IntegratorFactory& make,
                                            IntegratorSummary* summary,
                                            const CheckpointPolicy& checkpoints) {
  opt.validate();
  if (system.plate_node() < 0)
    throw Error("a " + opt.test + " test needs a loaded plate (PlateDrive::loaded)");
  const double per_Pa = load_per_Pa(system);
  const std::function<double(double)> stress = opt.stress_Pa;
  const PlateInput input = [stress, per_Pa](double t) { return stress(t) * per_Pa; };
  return loaded_plate_run(system, opt.output_times_s, input, stress, opt.reference_stress_Pa, make,
                          summary, checkpoints, opt.test, opt.restart_times_s);
}

std::vector<HistoryPoint> relaxation_test(const DemSystem& system, const RelaxationOptions& opt,
                                          const IntegratorFactory& make,
                                          IntegratorSummary* summary) {
  return relaxation_test(system, opt, make, summary, CheckpointPolicy{});
}

std::vector<HistoryPoint> relaxation_test(const DemSystem& system, const RelaxationOptions& opt,
                                          const IntegratorFactory& make, IntegratorSummary* summary,
                                          const CheckpointPolicy& checkpoints) {
  opt.validate();
  if (system.plate_node() >= 0) throw Error("a relaxation test needs a prescribed plate");
  const double s0 = plate_amplitude(system, opt.strain), Tr = opt.ramp_s;
  const PlateInput input = [=](double t) { return s0 * smooth_ramp(t, Tr); };
  return history_run(system, opt.output_times_s, input, make, summary, checkpoints, "relaxation",
                     [&](double t, const std::vector<double>& y) {
                       HistoryPoint p;
                       p.t_s = t;
                       p.strain = opt.strain * smooth_ramp(t, Tr);
                       // stress per unit reaction = modulus_factor * (strain per unit s) =
                       // modulus_factor / s(strain = 1).
                       p.stress_Pa = system.plate_reaction(y.data(), input(t)) *
                                     modulus_factor(system) / plate_amplitude(system, 1.0);
                       p.value = p.stress_Pa / p.strain;
                       return p;
                     });
}

void CheckpointPolicy::validate() const {
  require_non_negative_finite("checkpoint every_s", every_s);
  require_non_negative_finite("progress_every_s", progress_every_s);
}

void add_integrator_counters(IntegratorSummary& total, const IntegratorSummary& s) {
  if (total.integrator.empty()) total.integrator = s.integrator;
  if (total.linear_solver.empty()) total.linear_solver = s.linear_solver;
  total.steps += s.steps;
  total.rhs_evals += s.rhs_evals;
  total.jac_evals += s.jac_evals;
  total.factorizations += s.factorizations;
  total.factor_reuses += s.factor_reuses;
  total.newton_iters += s.newton_iters;
  total.linear_iterations += s.linear_iterations;
  total.newton_conv_fails += s.newton_conv_fails;
  total.error_test_fails += s.error_test_fails;
  total.last_order = s.last_order;
  total.last_step_s = s.last_step_s;
  total.dt_s = s.dt_s;
  total.mass_scale = s.mass_scale;
  total.wall_s += s.wall_s;
}

}  // namespace vedem
