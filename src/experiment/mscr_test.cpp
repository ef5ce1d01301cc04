// The MSCR protocol as a DEM test and the macroscopic law's ramped prediction (mscr_test.hpp).
#include "vedem/experiment/mscr_test.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "vedem/core/error.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/experiment/ramp_convolution.hpp"

namespace vedem {

void MscrTestOptions::validate() const {
  protocol.validate();
  if (!(ramp_s > 0.0 && std::isfinite(ramp_s) && ramp_s < protocol.creep_s &&
        ramp_s < protocol.recovery_s))
    throw Error("mscr ramp_s = " + format_value(ramp_s) +
                " s must be positive and below creep_s = " + format_value(protocol.creep_s) +
                " s and recovery_s = " + format_value(protocol.recovery_s) +
                " s (each pulse reaches its plateau before it is removed, and is removed before "
                "the next)");
  if (samples_per_phase < 2 || samples_per_phase > 10000)
    throw Error("mscr samples_per_phase = " + std::to_string(samples_per_phase) +
                " must be an integer in [2, 10000]");
}

double mscr_stress_Pa(const MscrTestOptions& opt, double t) {
  const MscrProtocol& p = opt.protocol;
  if (!(t > 0.0)) return 0.0;
  const long n = p.total_cycles();
  // Only the cycle t falls in carries load (the pulses do not overlap: ramp_s < creep_s,
  // recovery_s); its neighbours are added so that rounding of t / period cannot lose it.
  const long k = static_cast<long>(std::floor(t / p.period_s()));
  double tau = 0.0;
  for (long j = std::max(0L, k - 1); j <= std::min(n - 1, k + 1); ++j) {
    const double tj = p.cycle_start_s(static_cast<int>(j));
    tau += p.cycle_stress_Pa(static_cast<int>(j)) *
           (smooth_ramp(t - tj, opt.ramp_s) - smooth_ramp(t - tj - p.creep_s, opt.ramp_s));
  }
  return tau;
}

std::vector<double> mscr_sample_times(const MscrTestOptions& opt) {
  opt.validate();
  const MscrProtocol& p = opt.protocol;
  const int n = opt.samples_per_phase;
  std::vector<double> t;
  t.reserve(static_cast<std::size_t>(2 * n) * p.total_cycles());
  // log-spaced from the ramp's end (start + ramp_s) to `end` (exact)
  auto phase = [&](double start, double length, double end) {
    for (int j = 0; j < n - 1; ++j)
      t.push_back(start +
                  opt.ramp_s * std::pow(length / opt.ramp_s, static_cast<double>(j) / (n - 1)));
    t.push_back(end);
  };
  for (int k = 0; k < p.total_cycles(); ++k) {
    const double tk = p.cycle_start_s(k), tc = tk + p.creep_s;
    phase(tk, p.creep_s, tc);
    phase(tc, p.recovery_s, p.cycle_start_s(k + 1));
  }
  for (std::size_t i = 1; i < t.size(); ++i)
    if (!(t[i] > t[i - 1]))
      throw Error("mscr: the curve's sample times " + format_value(t[i - 1]) + " and " +
                  format_value(t[i]) +
                  " s do not increase (too many samples_per_phase = " + std::to_string(n) +
                  " for ramp_s = " + format_value(opt.ramp_s) + " s at this time)");
  return t;
}

std::vector<double> mscr_restart_times(const MscrTestOptions& opt) {
  opt.validate();
  const MscrProtocol& p = opt.protocol;
  std::vector<double> t;
  for (int k = 0; k < p.total_cycles(); ++k) {
    if (k > 0) t.push_back(p.cycle_start_s(k));
    t.push_back(p.cycle_start_s(k) + p.creep_s);
  }
  return t;
}

namespace {

// The three readings of every cycle from the strains at the sample times (mscr_sample_times
// order); e0 of the first cycle is the rest state, 0.
std::vector<MscrCycle> cycles_from_samples(const MscrTestOptions& opt,
                                           const std::vector<double>& strain) {
  const MscrProtocol& p = opt.protocol;
  const std::size_t n = static_cast<std::size_t>(opt.samples_per_phase);
  std::vector<MscrCycle> cycles(static_cast<std::size_t>(p.total_cycles()));
  for (int k = 0; k < p.total_cycles(); ++k) {
    MscrCycle& c = cycles[static_cast<std::size_t>(k)];
    const std::size_t base = static_cast<std::size_t>(k) * 2 * n;
    c.k = k;
    c.stress_Pa = p.cycle_stress_Pa(k);
    c.stress_index = p.cycle_stress_index(k);
    c.e0 = k == 0 ? 0.0 : strain[base - 1];
    c.ec = strain[base + n - 1];
    c.er = strain[base + 2 * n - 1];
  }
  return cycles;
}

}  // namespace

MscrTestResult mscr_test(const DemSystem& system, const MscrTestOptions& opt,
                         const IntegratorFactory& make, const CheckpointPolicy& checkpoints) {
  opt.validate();
  if (system.plate_node() < 0)
    throw Error("an MSCR test needs a loaded plate (PlateDrive::loaded)");
  const auto t0 = std::chrono::steady_clock::now();
  LoadHistoryOptions h;
  h.test = "mscr";
  h.stress_Pa = [opt](double t) { return mscr_stress_Pa(opt, t); };
  h.reference_stress_Pa = 1.0;  // value = strain
  h.output_times_s = mscr_sample_times(opt);
  h.restart_times_s = mscr_restart_times(opt);
  MscrTestResult out;
  const std::vector<HistoryPoint> hist =
      load_history_test(system, h, make, &out.summary, checkpoints);
  out.curve.reserve(hist.size() + 1);
  out.curve.push_back(HistoryPoint{});  // t = 0, at rest
  std::vector<double> strain;
  strain.reserve(hist.size());
  for (const HistoryPoint& p : hist) {
    out.curve.push_back(p);
    strain.push_back(p.strain);
  }
  out.mscr = evaluate_mscr(opt.protocol, cycles_from_samples(opt, strain));
  out.wall_s = seconds_since(t0);
  return out;
}

MscrPrediction mscr_ramped_prediction(const FlowMemoryLaw& law, const MscrTestOptions& opt,
                                      int ramp_substeps) {
  opt.validate();
  law.validate();
  if (ramp_substeps < 1)
    throw Error("mscr ramped prediction: ramp_substeps = " + std::to_string(ramp_substeps) +
                " must be >= 1");
  const MscrProtocol& p = opt.protocol;
  const double T = opt.ramp_s;
  MscrPrediction out;
  out.t_s = mscr_sample_times(opt);
  out.strain.assign(out.t_s.size(), 0.0);
  if (law.is_linear()) {
    const GKModel& m = law.model;
    const std::function<double(double)> J = [&m](double u) { return m.creep_compliance(u); };
    // The ramped step response at u after the ramp's start: 0 before it, the convolution from its
    // end on. Sample times lie there up to the rounding of t - t_k (a few ulps of t).
    const double tol = 1e-9 * T;
    auto Jr = [&](double u) {
      if (u <= tol) return 0.0;
      if (u < T) {
        if (u < T - tol)
          throw Error("mscr ramped prediction: t - t_k = " + format_value(u) +
                      " s lies inside a load ramp (0, " + format_value(T) + " s)");
        u = T;
      }
      return ramp_convolution(J, u, T);
    };
    for (std::size_t i = 0; i < out.t_s.size(); ++i) {
      const double t = out.t_s[i];
      double g = 0.0;
      for (int k = 0; k < p.total_cycles(); ++k) {
        const double tk = p.cycle_start_s(k);
        if (t - tk <= tol) break;
        g += p.cycle_stress_Pa(k) * (Jr(t - tk) - Jr(t - tk - p.creep_s));
      }
      out.strain[i] = g;
    }
  } else {
    FlowMemoryState s = FlowMemoryState::at_rest(law);
    const std::function<double(double)> sigma = [&opt](double t) { return mscr_stress_Pa(opt, t); };
    const std::size_t n = static_cast<std::size_t>(opt.samples_per_phase);
    std::size_t i = 0;
    for (int k = 0; k < p.total_cycles(); ++k) {
      const double tk = p.cycle_start_s(k), tc = tk + p.creep_s;
      const double starts[2] = {tk, tc}, level[2] = {p.cycle_stress_Pa(k), 0.0};
      for (int ph = 0; ph < 2; ++ph) {
        // through the ramp, then exactly at constant stress from sample to sample
        advance_stress_history(law, s, sigma, starts[ph], starts[ph] + T, ramp_substeps);
        double t = starts[ph] + T;
        for (std::size_t j = 0; j < n; ++j, ++i) {
          advance_constant_stress(law, s, level[ph], std::max(0.0, out.t_s[i] - t));
          t = std::max(t, out.t_s[i]);
          out.strain[i] = flow_memory_strain(law, s, level[ph]);
        }
      }
    }
  }
  out.mscr = evaluate_mscr(p, cycles_from_samples(opt, out.strain));
  return out;
}

}  // namespace vedem
