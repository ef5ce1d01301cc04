#include "vedem/calibrate/replicates.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "vedem/core/error.hpp"

namespace vedem::calibrate {

namespace {

struct Curve {                  // one replicate at one temperature, sorted by frequency
  std::vector<double> x, g, p;  // log10 w, log10 |G*|, phase
};

// Linear interpolation of the reference at x, inside its range only.
std::optional<std::pair<double, double>> interp(const Curve& c, double x) {
  const double tol = 1e-9;
  if (c.x.empty() || x < c.x.front() - tol || x > c.x.back() + tol) return std::nullopt;
  auto it = std::lower_bound(c.x.begin(), c.x.end(), x - tol);
  std::size_t k = static_cast<std::size_t>(it - c.x.begin());
  if (k < c.x.size() && std::abs(c.x[k] - x) <= tol) return std::make_pair(c.g[k], c.p[k]);
  if (k == 0 || k >= c.x.size()) return std::nullopt;
  const double w = (x - c.x[k - 1]) / (c.x[k] - c.x[k - 1]);
  return std::make_pair(c.g[k - 1] + w * (c.g[k] - c.g[k - 1]),
                        c.p[k - 1] + w * (c.p[k] - c.p[k - 1]));
}

struct Diff {
  int n = 0;
  double mean_d = 0, mean_e = 0, ss_d = 0, ss_e = 0;
  double dmin = 0, dmax = 0, emin = 0, emax = 0;
};

Diff compare(const Curve& r, const Curve& ref) {
  std::vector<double> d, e;
  for (std::size_t i = 0; i < r.x.size(); ++i)
    if (auto v = interp(ref, r.x[i])) {
      d.push_back(r.g[i] - v->first);
      e.push_back(r.p[i] - v->second);
    }
  Diff out;
  out.n = static_cast<int>(d.size());
  if (out.n == 0) return out;
  for (std::size_t i = 0; i < d.size(); ++i) {
    out.mean_d += d[i] / out.n;
    out.mean_e += e[i] / out.n;
  }
  out.dmin = *std::min_element(d.begin(), d.end());
  out.dmax = *std::max_element(d.begin(), d.end());
  out.emin = *std::min_element(e.begin(), e.end());
  out.emax = *std::max_element(e.begin(), e.end());
  for (std::size_t i = 0; i < d.size(); ++i) {
    out.ss_d += (d[i] - out.mean_d) * (d[i] - out.mean_d);
    out.ss_e += (e[i] - out.mean_e) * (e[i] - out.mean_e);
  }
  return out;
}

std::string fmt(double v, int digits = 3) {
  std::ostringstream o;
  o.precision(digits);
  o << v;
  return o.str();
}

}  // namespace

void ReplicateOptions::validate() const {
  require_positive_finite("replicate tolerance_pct", tolerance_pct);
  require_positive_finite("replicate phase_tolerance_deg", phase_tolerance_deg);
  require_positive_finite("replicate z_critical", z_critical);
}

ReplicateReport analyse_replicates(const Dataset& data, const ReplicateOptions& opt) {
  opt.validate();
  ReplicateReport rep;
  rep.options = opt;
  const auto mats = data.materials();
  if (mats.size() > 1)
    throw Error("replicate analysis takes one material; " + data.source + " selection holds " +
                std::to_string(mats.size()));
  if (!mats.empty()) rep.material = mats.front();
  if (!data.points.empty() && data.points.front().kind == ModulusKind::axial)
    rep.modulus_symbol = "|E*|";

  // (T, rep) -> curve
  std::map<double, std::map<int, Curve>> by_T;
  std::map<int, std::set<double>> temps_of_rep;
  std::set<int> kinds;
  for (const auto& m : data.points) {
    if (m.inertia_affected) continue;
    kinds.insert(static_cast<int>(m.kind));
    Curve& c = by_T[m.T_C][m.rep];
    c.x.push_back(std::log10(m.omega_rad_s));
    c.g.push_back(std::log10(m.modulus_Pa));
    c.p.push_back(m.phase_deg);
    temps_of_rep[m.rep].insert(m.T_C);
  }
  if (kinds.size() > 1)
    throw Error(
        "replicate analysis takes one modulus kind; the selection mixes shear and axial rows");
  for (auto& [T, reps] : by_T)
    for (auto& [r, c] : reps) {
      std::vector<std::size_t> idx(c.x.size());
      for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
      std::sort(idx.begin(), idx.end(),
                [&](std::size_t a, std::size_t b) { return c.x[a] < c.x[b]; });
      Curve s;
      for (auto i : idx) {
        s.x.push_back(c.x[i]);
        s.g.push_back(c.g[i]);
        s.p.push_back(c.p[i]);
      }
      c = std::move(s);
    }
  for (const auto& [r, t] : temps_of_rep) rep.replicates.push_back(r);
  int best = -1;
  std::size_t most = 0;
  for (const auto& [r, t] : temps_of_rep)
    if (t.size() > most) {
      most = t.size();
      best = r;
    }
  rep.reference_rep = best;

  // Noise: every pair of replicates at every temperature.
  double ss_d = 0, ss_e = 0;
  int dof = 0;
  for (const auto& [T, reps] : by_T) {
    if (reps.size() < 2) continue;
    rep.has_replicates = true;
    for (auto a = reps.begin(); a != reps.end(); ++a)
      for (auto b = std::next(a); b != reps.end(); ++b) {
        const Diff d = compare(b->second, a->second);
        if (d.n < 2) continue;
        ss_d += d.ss_d;
        ss_e += d.ss_e;
        dof += d.n - 1;
      }
  }
  rep.noise_dof = dof;
  if (dof > 0) {
    rep.sigma_log10G = std::sqrt(ss_d / (2.0 * dof));
    rep.sigma_phase_deg = std::sqrt(ss_e / (2.0 * dof));
    rep.scatter_exceeds_tolerance =
        rep.sigma_log10G > std::log10(1.0 + opt.tolerance_pct / 100.0) ||
        rep.sigma_phase_deg > opt.phase_tolerance_deg;
  }

  // Comparisons with the reference (or, where it is absent, the lowest replicate present).
  const double tol_d = std::log10(1.0 + opt.tolerance_pct / 100.0);
  for (const auto& [T, reps] : by_T) {
    if (reps.size() < 2) continue;
    const int ref = reps.count(rep.reference_rep) ? rep.reference_rep : reps.begin()->first;
    for (const auto& [r, c] : reps) {
      if (r == ref) continue;
      const Diff d = compare(c, reps.at(ref));
      if (d.n == 0) continue;
      ReplicateComparison cmp;
      cmp.T_C = T;
      cmp.rep = r;
      cmp.reference_rep = ref;
      cmp.n = d.n;
      cmp.factor = std::pow(10.0, d.mean_d);
      cmp.factor_min = std::pow(10.0, d.dmin);
      cmp.factor_max = std::pow(10.0, d.dmax);
      cmp.phase_offset_deg = d.mean_e;
      cmp.phase_offset_min_deg = d.emin;
      cmp.phase_offset_max_deg = d.emax;
      const double se_d = rep.sigma_log10G * std::sqrt(2.0 / d.n);
      const double se_e = rep.sigma_phase_deg * std::sqrt(2.0 / d.n);
      cmp.modulus_disagrees =
          std::abs(d.mean_d) > opt.z_critical * se_d && std::abs(d.mean_d) > tol_d;
      cmp.phase_disagrees = std::abs(d.mean_e) > opt.z_critical * se_e &&
                            std::abs(d.mean_e) > opt.phase_tolerance_deg;
      rep.comparisons.push_back(cmp);
    }
  }

  // Findings, one per disagreeing replicate.
  std::map<std::pair<int, int>, ReplicateFinding> f;
  for (const auto& c : rep.comparisons) {
    if (!c.disagrees()) continue;
    auto key = std::make_pair(c.rep, c.reference_rep);
    auto [it, fresh] = f.try_emplace(key);
    ReplicateFinding& x = it->second;
    if (fresh) {
      x.material = rep.material;
      x.rep = c.rep;
      x.reference_rep = c.reference_rep;
      x.factor_min = x.factor_max = c.factor;
      x.point_factor_min = c.factor_min;
      x.point_factor_max = c.factor_max;
      x.phase_offset_min_deg = x.phase_offset_max_deg = c.phase_offset_deg;
    }
    x.T_C.push_back(c.T_C);
    x.factor_min = std::min(x.factor_min, c.factor);
    x.factor_max = std::max(x.factor_max, c.factor);
    x.point_factor_min = std::min(x.point_factor_min, c.factor_min);
    x.point_factor_max = std::max(x.point_factor_max, c.factor_max);
    x.phase_offset_min_deg = std::min(x.phase_offset_min_deg, c.phase_offset_deg);
    x.phase_offset_max_deg = std::max(x.phase_offset_max_deg, c.phase_offset_deg);
  }
  for (auto& [k, x] : f) {
    std::ostringstream o;
    o << "'" << x.material << "' replicate " << x.rep << " disagrees with replicate "
      << x.reference_rep << " at T =";
    for (std::size_t i = 0; i < x.T_C.size(); ++i) o << (i ? ", " : " ") << fmt(x.T_C[i]);
    o << " C: " << rep.modulus_symbol << " factor " << fmt(x.factor_min)
      << (x.factor_max != x.factor_min ? "-" + fmt(x.factor_max) : "") << " (point by point "
      << fmt(x.point_factor_min) << "-" << fmt(x.point_factor_max) << "), phase offset "
      << fmt(x.phase_offset_min_deg, 2) << " to " << fmt(x.phase_offset_max_deg, 2)
      << " deg; the scatter between replicates is "
      << fmt(100.0 * (std::pow(10.0, rep.sigma_log10G) - 1.0), 2) << " % in " << rep.modulus_symbol
      << " and " << fmt(rep.sigma_phase_deg, 2) << " deg";
    x.text = o.str();
    rep.findings.push_back(x);
  }
  return rep;
}

std::string ReplicateReport::summary() const {
  std::ostringstream o;
  if (!has_replicates) {
    o << "'" << material << "': no temperature has two or more replicates; no replicate scatter\n";
    return o.str();
  }
  o << "'" << material << "': replicates";
  for (int r : replicates) o << " " << r;
  o << ", reference " << reference_rep << "; scatter between replicates (noise) "
    << fmt(100.0 * (std::pow(10.0, sigma_log10G) - 1.0), 2) << " % in " << modulus_symbol << " ("
    << fmt(sigma_log10G, 3) << " log10), " << fmt(sigma_phase_deg, 2) << " deg in phase ("
    << noise_dof << " degrees of freedom)\n";
  if (scatter_exceeds_tolerance)
    o << "  the replicates do not agree: their scatter exceeds the tolerance of "
      << fmt(options.tolerance_pct) << " % and " << fmt(options.phase_tolerance_deg)
      << " deg, so no single replicate's offset can be told from it\n";
  else if (findings.empty())
    o << "  all replicates agree within " << fmt(options.tolerance_pct) << " % and "
      << fmt(options.phase_tolerance_deg) << " deg\n";
  for (const auto& f : findings) o << "  " << f.text << "\n";
  return o.str();
}

}  // namespace vedem::calibrate
