// Leave-one-isotherm-out cross-validation (cross_validation.hpp).
#include "vedem/diagnose/cross_validation.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <thread>

#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/golden_section.hpp"
#include "vedem/core/timing.hpp"

namespace vedem::diagnose {

namespace {

double chi2_of(const std::vector<DataPoint>& pts, const ExtendedModel& m, const NoiseModel& nz) {
  const double wG = nz.sigma_lnG > 0 ? 1.0 / nz.sigma_lnG : 1.0;
  const double wP = nz.sigma_phase_rad > 0 ? 1.0 / nz.sigma_phase_rad : 1.0;
  double c = 0.0;
  for (const auto& p : pts) {
    const auto z = m.predict(p);
    const double a = std::abs(z);
    if (!(a > 0.0) || !std::isfinite(a)) return std::numeric_limits<double>::infinity();
    const double dG = wG * std::log(a / p.modulus_Pa);
    const double dP = wP * (std::atan2(z.imag(), z.real()) - p.phase_deg * kRadPerDeg);
    c += dG * dG + dP * dP;
  }
  return c;
}

// The held-out group's log10 aT minimising chi2 over its points: a scan of +-1.5 decades in steps
// of 0.05 around the start, then golden section on the bracketing step.
double fit_shift(const std::vector<DataPoint>& pts, ExtendedModel& m, std::size_t g,
                 const NoiseModel& nz) {
  const double a0 = m.log10_aT[g];
  auto f = [&](double a) {
    m.log10_aT[g] = a;
    return chi2_of(pts, m, nz);
  };
  double best = a0, fbest = f(a0);
  for (int i = -30; i <= 30; ++i) {
    const double a = a0 + 0.05 * i, fa = f(a);
    if (fa < fbest) {
      fbest = fa;
      best = a;
    }
  }
  GoldenSectionOptions go;
  go.tolerance = 1e-7;
  go.max_iterations = 40;
  go.choice = GoldenSectionChoice::best_interior;
  const GoldenSectionResult gs = golden_section_minimise(f, best - 0.05, best + 0.05, go);
  const double a = gs.x, fa = gs.f;
  m.log10_aT[g] = fa < fbest ? a : best;
  return std::min(fa, fbest);
}

}  // namespace

std::string CrossValidation::text() const {
  if (!done) return "held-out temperatures: not done (" + reason + ")";
  std::string s = "held-out temperatures: chi2 " + format_significant(chi2, 4) + " over " +
                  std::to_string(n) + " points (";
  for (std::size_t i = 0; i < folds.size(); ++i)
    s += (i ? ", " : "") + format_significant(folds[i].T_C, 3) + " C " +
         format_significant(folds[i].chi2, 3);
  if (!skipped_T_C.empty()) {
    s += "; not held out:";
    for (double T : skipped_T_C) s += " " + format_significant(T, 3) + " C";
  }
  return s + "); predicted " + symbol + " " + format_significant(errors.Gstar_pct, 3) +
         " %, phase " + format_significant(errors.phase_deg, 3) + " deg";
}

namespace {

// One held-out isotherm g (steps 1-3 of cross_validation.hpp).
struct Fold {
  enum Status { empty, no_train, skipped, done } status = empty;
  HeldOutIsotherm fold;
  std::vector<std::array<double, 4>>
      predicted;  // measured |X*|, predicted, measured phase, predicted
};

Fold one_fold(const std::vector<DataPoint>& pts, const ExtendedModel& model,
              const ExtendedModel& frame, const NoiseModel& noise,
              const ExtendedFitOptions& options, std::size_t g) {
  const std::size_t G = model.T_C.size();
  Fold out;
  std::vector<DataPoint> train, held;
  for (const auto& p : pts) (static_cast<std::size_t>(p.group) == g ? held : train).push_back(p);
  if (held.empty()) return out;
  if (train.empty()) {
    out.status = Fold::no_train;
    return out;
  }
  // The others must still overlap one another in reduced frequency (within one frequency
  // step): across a gap neither the law nor the relative shifts of the two sides are determined.
  {
    std::map<int, std::pair<double, double>> range;  // group -> log10 reduced frequency range
    double step = 0.0;
    std::map<int, std::vector<double>> xs;
    for (const auto& p : train) {
      const double x =
          frame.log10_aT[static_cast<std::size_t>(p.group)] + std::log10(p.omega_rad_s);
      auto it = range.find(p.group);
      if (it == range.end())
        range[p.group] = {x, x};
      else
        it->second = {std::min(it->second.first, x), std::max(it->second.second, x)};
      xs[p.group].push_back(std::log10(p.omega_rad_s));
    }
    for (auto& [k, v] : xs) {
      std::sort(v.begin(), v.end());
      v.erase(std::unique(v.begin(), v.end(),
                          [](double a, double b) { return std::abs(a - b) < 1e-9; }),
              v.end());
      for (std::size_t i = 1; i < v.size(); ++i) step = std::max(step, v[i] - v[i - 1]);
    }
    std::vector<std::pair<double, double>> iv;
    for (const auto& [k, r] : range) iv.push_back(r);
    std::sort(iv.begin(), iv.end());
    double reach = iv.front().second;
    bool connected = true;
    for (std::size_t i = 1; i < iv.size(); ++i) {
      if (iv[i].first > reach + step * (1 + 1e-9)) connected = false;
      reach = std::max(reach, iv[i].second);
    }
    if (!connected) {
      out.status = Fold::skipped;
      return out;
    }
  }
  ExtendedModel start = model;
  if (static_cast<std::size_t>(start.ref_group) == g)
    start.ref_group = g > 0 ? static_cast<int>(g) - 1 : 1;
  ExtendedModel m = fit_extended(train, start, noise, options).model;
  if (m.vertical) {
    // log10 bT_g from the other temperatures' trend (least-squares line in T).
    double sx = 0, sy = 0, sxx = 0, sxy = 0, k = 0;
    for (std::size_t h = 0; h < G; ++h)
      if (h != g) {
        sx += m.T_C[h];
        sy += m.log10_bT[h];
        sxx += m.T_C[h] * m.T_C[h];
        sxy += m.T_C[h] * m.log10_bT[h];
        k += 1;
      }
    const double den = k * sxx - sx * sx;
    const double b = den > 0 ? (k * sxy - sx * sy) / den : 0.0;
    m.log10_bT[g] = (sy - b * sx) / k + b * m.T_C[g];
  }
  if (m.d2_free()) {
    // the second mechanism's relative shift from the other groups', by the rule the law predicts
    // other temperatures with (extended_model.hpp: linear in T between the neighbours on both
    // sides, along the two nearest beyond the end), so it has no freedom of its own
    std::vector<double> T_others, d_others;  // groups ascend in temperature
    for (std::size_t h = 0; h < G; ++h)
      if (h != g) {
        T_others.push_back(m.T_C[h]);
        d_others.push_back(m.log10_d2_free[h]);
      }
    m.log10_d2_free[g] = linear_in_T(T_others, d_others, m.T_C[g]);
  }
  // Only where the held-out isotherm overlaps the others' reduced-frequency range (at the full
  // fit's shift): beyond it a law is extrapolated, which tells nothing about the hypothesis.
  std::vector<double> xt;  // log10 reduced frequencies of the others
  for (const auto& p : train)
    xt.push_back(frame.log10_aT[static_cast<std::size_t>(p.group)] + std::log10(p.omega_rad_s));
  std::sort(xt.begin(), xt.end());
  std::vector<double> xh;  // the held-out sweep's own frequencies
  for (const auto& p : held) xh.push_back(std::log10(p.omega_rad_s));
  std::sort(xh.begin(), xh.end());
  xh.erase(
      std::unique(xh.begin(), xh.end(), [](double a, double b) { return std::abs(a - b) < 1e-9; }),
      xh.end());
  double step = 0.0;  // its largest frequency step [decades]
  for (std::size_t i = 1; i < xh.size(); ++i) step = std::max(step, xh[i] - xh[i - 1]);
  std::vector<DataPoint> inside;
  for (const auto& p : held) {
    const double x = frame.log10_aT[g] + std::log10(p.omega_rad_s);
    const auto it = std::lower_bound(xt.begin(), xt.end(), x);
    double dist = std::numeric_limits<double>::infinity();
    if (it != xt.end()) dist = *it - x;
    if (it != xt.begin()) dist = std::min(dist, x - *(it - 1));
    if (dist <= step * (1 + 1e-9)) inside.push_back(p);
  }
  if (inside.size() < 3) {  // no overlap to predict
    out.status = Fold::skipped;
    return out;
  }
  held.swap(inside);
  HeldOutIsotherm& f = out.fold;
  f.T_C = model.T_C[g];
  f.n = static_cast<int>(held.size());
  f.chi2 = fit_shift(held, m, g, noise);
  f.log10_aT = m.log10_aT[g];
  calibrate::ErrorAccumulator acc;
  for (const auto& p : held) {
    const auto z = m.predict(p);
    const double ph = std::atan2(z.imag(), z.real()) / kRadPerDeg;
    acc.add(p.modulus_Pa, std::abs(z), p.phase_deg, ph);
    out.predicted.push_back({p.modulus_Pa, std::abs(z), p.phase_deg, ph});
  }
  f.errors = acc.summary();
  out.status = Fold::done;
  return out;
}

}  // namespace

CrossValidation leave_one_isotherm_out(const std::vector<DataPoint>& pts,
                                       const ExtendedModel& model, const NoiseModel& noise,
                                       const ExtendedFitOptions& options,
                                       const ExtendedModel* frame_model) {
  const ExtendedModel& frame = frame_model ? *frame_model : model;
  const auto t0 = std::chrono::steady_clock::now();
  CrossValidation cv;
  cv.symbol = modulus_symbol(pts);
  const std::size_t G = model.T_C.size();
  if (G < 2) {
    cv.reason = "one temperature";
    return cv;
  }
  // The folds are independent: run on the hardware's threads (each its own copies), gathered in
  // temperature order so the result does not depend on the thread count.
  std::vector<Fold> folds(G);
  {
    const std::size_t nt =
        std::max<std::size_t>(1, std::min<std::size_t>(G, std::thread::hardware_concurrency()));
    std::atomic<std::size_t> next{0};
    std::vector<std::exception_ptr> errors(nt);
    auto work = [&](std::size_t t) {
      try {
        for (std::size_t g = next++; g < G; g = next++)
          folds[g] = one_fold(pts, model, frame, noise, options, g);
      } catch (...) {
        errors[t] = std::current_exception();
      }
    };
    std::vector<std::thread> threads;
    for (std::size_t t = 1; t < nt; ++t) threads.emplace_back(work, t);
    work(0);
    for (auto& th : threads) th.join();
    for (const auto& e : errors)
      if (e) std::rethrow_exception(e);
  }
  calibrate::ErrorAccumulator all;
  for (std::size_t g = 0; g < G; ++g) {
    const Fold& f = folds[g];
    if (f.status == Fold::no_train) {
      cv.reason = "all points at one temperature";
      return cv;
    }
    if (f.status == Fold::skipped) cv.skipped_T_C.push_back(model.T_C[g]);
    if (f.status != Fold::done) continue;
    for (const auto& q : f.predicted) all.add(q[0], q[1], q[2], q[3]);
    cv.n += f.fold.n;
    cv.chi2 += f.fold.chi2;
    cv.folds.push_back(f.fold);
  }
  if (cv.folds.empty()) {
    cv.reason = "no isotherm overlaps the others in reduced frequency";
    return cv;
  }
  cv.errors = all.summary();
  cv.done = true;
  cv.seconds = seconds_since(t0);
  return cv;
}

}  // namespace vedem::diagnose
