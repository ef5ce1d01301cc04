// Residual size, runs and bands (residuals.hpp).
#include "vedem/diagnose/residuals.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"

namespace vedem::diagnose {

namespace {

// Runs z-score of the signs of `v` (sequences given as index lists).
double runs_z(const std::vector<std::vector<double>>& seqs) {
  double R = 0, E = 0, V = 0;
  for (const auto& s : seqs) {
    double np = 0, nm = 0;
    int runs = 0;
    int last = 0;
    for (double x : s) {
      const int sg = x > 0 ? 1 : (x < 0 ? -1 : 0);
      if (sg == 0) continue;
      (sg > 0 ? np : nm) += 1;
      if (sg != last) ++runs;
      last = sg;
    }
    const double n = np + nm;
    if (n < 2) continue;
    R += runs;
    E += 1.0 + 2.0 * np * nm / n;
    V += 2.0 * np * nm * (2.0 * np * nm - n) / (n * n * (n - 1.0));
  }
  return V > 0 ? (R - E) / std::sqrt(V) : 0.0;
}

Band make_band(const std::string& axis, double lo, double hi,
               const std::vector<const PointResidual*>& pts, const NoiseModel& nz, double zc) {
  Band b;
  b.axis = axis;
  b.lo = lo;
  b.hi = hi;
  b.n = static_cast<int>(pts.size());
  double sG = 0, sP = 0, zG = 0, zP = 0;
  for (const auto* p : pts) {
    sG += p->d_lnG;
    sP += p->d_phase_deg;
    zG += p->z_G;
    zP += p->z_phase;
  }
  if (b.n > 0) {
    b.mean_dG_pct = 100.0 * (std::exp(sG / b.n) - 1.0);
    b.mean_dphase_deg = sP / b.n;
    b.z_G = zG / std::sqrt(static_cast<double>(b.n));
    b.z_phase = zP / std::sqrt(static_cast<double>(b.n));
  }
  (void)nz;
  b.significant = std::abs(b.z_G) > zc || std::abs(b.z_phase) > zc;
  return b;
}

}  // namespace

void ResidualOptions::validate() const {
  require_positive_finite("z_critical", z_critical);
  if (min_band_points < 2)
    throw Error("min_band_points = " + std::to_string(min_band_points) + " must be at least 2");
}

ResidualAnalysis analyse_residuals(const std::vector<DataPoint>& pts, const ExtendedModel& m,
                                   const NoiseModel& nz, const ResidualOptions& opt) {
  opt.validate();
  ResidualAnalysis a;
  a.symbol = modulus_symbol(pts);
  a.n = static_cast<int>(pts.size());
  a.k = m.parameter_count();
  const double sG = nz.sigma_lnG > 0 ? nz.sigma_lnG : 1.0,
               sP = nz.sigma_phase_rad > 0 ? nz.sigma_phase_rad : 1.0;
  for (const auto& p : pts) {
    const auto z = m.predict(p);
    PointResidual r;
    r.T_C = p.T_C;
    r.rep = p.rep;
    r.line = p.line;
    r.kind = p.kind;
    r.freq_Hz = p.omega_rad_s / (2.0 * kPi);
    r.reduced_freq_Hz = r.freq_Hz * std::pow(10.0, m.log10_aT[static_cast<std::size_t>(p.group)]);
    r.modulus_Pa = p.modulus_Pa;
    r.modulus_fit_Pa = std::abs(z);
    r.phase_deg = p.phase_deg;
    r.phase_fit_deg = std::atan2(z.imag(), z.real()) / kRadPerDeg;
    r.d_lnG = std::log(r.modulus_fit_Pa / r.modulus_Pa);
    r.d_phase_deg = r.phase_fit_deg - r.phase_deg;
    r.z_G = r.d_lnG / sG;
    r.z_phase = r.d_phase_deg * kRadPerDeg / sP;
    a.chi2_G += r.z_G * r.z_G;
    a.chi2_phase += r.z_phase * r.z_phase;
    a.points.push_back(r);
  }
  // size
  a.expected = std::max(1.0, a.n - 0.5 * a.k);
  const double var = 2.0 * a.expected + (nz.dof > 0 ? 2.0 * a.expected * a.expected / nz.dof : 0.0);
  a.allowance = opt.z_critical * std::sqrt(var);
  a.size_beyond_noise =
      a.chi2_G > a.expected + a.allowance || a.chi2_phase > a.expected + a.allowance;
  // runs within each sweep
  std::map<std::tuple<int, double, int>, std::vector<std::pair<double, const PointResidual*>>>
      sweeps;
  for (const auto& r : a.points)
    sweeps[{static_cast<int>(r.kind), r.T_C, r.rep}].push_back({r.freq_Hz, &r});
  std::vector<std::vector<double>> sg, sp;
  for (auto& [key, v] : sweeps) {
    std::sort(v.begin(), v.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    // A residual within z_critical resolution floors of zero has no sign (it is below what the
    // data record and the arithmetic resolve): counted as neither + nor - in the runs.
    std::vector<double> g, p;
    for (const auto& e : v) {
      const PointResidual& r = *e.second;
      g.push_back(std::abs(r.d_lnG) > opt.z_critical * nz.resolution_lnG ? r.z_G : 0.0);
      p.push_back(std::abs(r.d_phase_deg * kRadPerDeg) > opt.z_critical * nz.resolution_phase_rad
                      ? r.z_phase
                      : 0.0);
    }
    sg.push_back(g);
    sp.push_back(p);
  }
  a.runs_z_G = runs_z(sg);
  a.runs_z_phase = runs_z(sp);
  a.structured = a.runs_z_G < -opt.z_critical || a.runs_z_phase < -opt.z_critical;
  a.within_noise = !a.size_beyond_noise && !a.structured;
  // bands of reduced frequency: whole decades, merged upward until min_band_points
  std::vector<const PointResidual*> order;
  for (const auto& r : a.points) order.push_back(&r);
  std::sort(order.begin(), order.end(),
            [](auto* x, auto* y) { return x->reduced_freq_Hz < y->reduced_freq_Hz; });
  std::vector<const PointResidual*> cur;
  double lo = 0;
  for (std::size_t i = 0; i < order.size(); ++i) {
    if (cur.empty()) lo = std::floor(std::log10(order[i]->reduced_freq_Hz));
    cur.push_back(order[i]);
    const bool last = i + 1 == order.size();
    const double next_decade = last ? 1e300 : std::floor(std::log10(order[i + 1]->reduced_freq_Hz));
    const int remaining = static_cast<int>(order.size() - i - 1);
    if (last ||
        (next_decade > std::floor(std::log10(order[i]->reduced_freq_Hz)) &&
         static_cast<int>(cur.size()) >= opt.min_band_points && remaining >= opt.min_band_points)) {
      const double hi = last ? std::ceil(std::log10(order[i]->reduced_freq_Hz) + 1e-12)
                             : std::floor(std::log10(order[i]->reduced_freq_Hz)) + 1.0;
      a.frequency_bands.push_back(make_band("reduced_freq_Hz", std::pow(10.0, lo),
                                            std::pow(10.0, hi), cur, nz, opt.z_critical));
      cur.clear();
    }
  }
  std::map<double, std::vector<const PointResidual*>> byT;
  for (const auto& r : a.points) byT[r.T_C].push_back(&r);
  for (const auto& [T, v] : byT)
    a.temperature_bands.push_back(make_band("T_C", T, T, v, nz, opt.z_critical));

  a.text = "chi2 " + a.symbol + " " + format_significant(a.chi2_G, 3) + ", phase " +
           format_significant(a.chi2_phase, 3) + " for " + format_significant(a.expected, 3) +
           " +- " + format_significant(a.allowance, 3) +
           " expected from the noise; runs of one sign z = " + format_significant(a.runs_z_G, 3) +
           " (" + a.symbol + "), " + format_significant(a.runs_z_phase, 3) + " (phase): " +
           (a.within_noise ? "within the noise"
                           : std::string(a.size_beyond_noise ? "misfit beyond the noise" : "") +
                                 (a.size_beyond_noise && a.structured ? ", " : "") +
                                 (a.structured ? "structured (follows frequency)" : ""));
  return a;
}

std::string ResidualAnalysis::where() const {
  std::string s;
  // Adjacent significant bands are reported as one range with the largest mean misfits in it.
  for (std::size_t i = 0; i < frequency_bands.size(); ++i) {
    if (!frequency_bands[i].significant) continue;
    std::size_t j = i;
    double mg = 0, mp = 0;
    for (; j < frequency_bands.size() && frequency_bands[j].significant; ++j) {
      if (std::abs(frequency_bands[j].mean_dG_pct) > std::abs(mg))
        mg = frequency_bands[j].mean_dG_pct;
      if (std::abs(frequency_bands[j].mean_dphase_deg) > std::abs(mp))
        mp = frequency_bands[j].mean_dphase_deg;
    }
    s += (s.empty() ? "" : "; ") + std::string("aT f ") +
         format_significant(frequency_bands[i].lo, 3) + "-" +
         format_significant(frequency_bands[j - 1].hi, 3) + " Hz (mean model-minus-data up to " +
         symbol + " " + format_significant(mg, 3) + " %, phase " + format_significant(mp, 3) +
         " deg)";
    i = j - 1;
  }
  for (const auto& b : temperature_bands)
    if (b.significant)
      s += (s.empty() ? "" : "; ") + format_significant(b.lo, 3) + " C (" + symbol + " " +
           format_significant(b.mean_dG_pct, 3) + " %, phase " +
           format_significant(b.mean_dphase_deg, 3) + " deg)";
  return s.empty() ? "nowhere significant" : s;
}

}  // namespace vedem::diagnose
