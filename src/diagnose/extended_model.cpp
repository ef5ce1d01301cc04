// ExtendedModel prediction and its Levenberg-Marquardt fit (extended_model.hpp).
#include "vedem/diagnose/extended_model.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"

namespace vedem::diagnose {

namespace {

constexpr double kLn10 = 2.302585092994046;

std::complex<double> law_modulus(const GKModel& m, double w) { return 1.0 / m.compliance(w); }

// Log-parameters of one law: [ln J_m], [ln F_m], (ln J_k, ln tau_k) per element.
void pack_law(const GKModel& m, std::vector<double>& p) {
  if (m.has_free_spring()) p.push_back(std::log(1.0 / m.Em_Pa()));
  if (m.has_free_dashpot()) p.push_back(std::log(1.0 / m.Cm_Pa_s()));
  for (const auto& k : m.kelvin()) {
    p.push_back(std::log(1.0 / k.E_Pa));
    p.push_back(std::log(k.tau_s()));
  }
}

GKModel unpack_law(const GKModel& form, const double*& q) {
  std::optional<double> Em;
  if (form.has_free_spring()) Em = std::exp(-*q++);
  std::optional<double> Cm;
  if (form.has_free_dashpot()) Cm = std::exp(-*q++);
  std::vector<KelvinElement> ks;
  for (std::size_t i = 0; i < form.kelvin_count(); ++i) {
    const double E = std::exp(-q[0]), tau = std::exp(q[1]);
    q += 2;
    ks.push_back(KelvinElement{E, tau * E});
  }
  return GKModel(Em, Cm, ks);
}

struct Layout {
  std::vector<double> lo, hi;  // bounds per parameter (+-inf: none)
};

std::vector<double> pack(const ExtendedModel& m) {
  std::vector<double> p;
  pack_law(m.shear, p);
  if (m.axial)
    pack_law(*m.axial, p);
  else if (m.has_axial_rows)
    p.push_back(std::log(m.axial_ratio));
  if (m.inertia) p.push_back(std::log(m.inertia_Pa_s2));
  const int G = static_cast<int>(m.T_C.size());
  for (int g = 0; g < G; ++g)
    if (g != m.ref_group) p.push_back(m.log10_aT[static_cast<std::size_t>(g)]);
  if (m.vertical)
    for (int g = 0; g < G; ++g)
      if (g != m.ref_group) p.push_back(m.log10_bT[static_cast<std::size_t>(g)]);
  if (m.second) {
    pack_law(*m.second, p);
    if (m.d2_free()) {
      for (int g = 0; g < G; ++g)
        if (g != m.ref_group) p.push_back(m.log10_d2_free[static_cast<std::size_t>(g)]);
    } else {
      p.push_back(m.d2_slope_per_10C);
    }
  }
  return p;
}

bool unpack(const ExtendedModel& form, const std::vector<double>& p, ExtendedModel& out) {
  for (double v : p)
    if (!std::isfinite(v) || std::abs(v) > 700.0) return false;
  out = form;
  const double* q = p.data();
  try {
    out.shear = unpack_law(form.shear, q);
    if (form.axial)
      out.axial = unpack_law(*form.axial, q);
    else if (form.has_axial_rows)
      out.axial_ratio = std::exp(*q++);
  } catch (const Error&) {
    return false;  // a parameter under- or overflowed
  }
  if (form.inertia) out.inertia_Pa_s2 = std::exp(*q++);
  const int G = static_cast<int>(form.T_C.size());
  for (int g = 0; g < G; ++g)
    if (g != form.ref_group) out.log10_aT[static_cast<std::size_t>(g)] = *q++;
  if (form.vertical)
    for (int g = 0; g < G; ++g)
      if (g != form.ref_group) out.log10_bT[static_cast<std::size_t>(g)] = *q++;
  if (form.second) {
    try {
      out.second = unpack_law(*form.second, q);
    } catch (const Error&) {
      return false;
    }
    if (form.d2_free()) {
      for (int g = 0; g < G; ++g)
        if (g != form.ref_group) out.log10_d2_free[static_cast<std::size_t>(g)] = *q++;
    } else {
      out.d2_slope_per_10C = *q++;
    }
  }
  return true;
}

Layout bounds(const std::vector<DataPoint>& pts, const ExtendedModel& m,
              const ExtendedFitOptions& o) {
  const std::vector<double> p = pack(m);
  Layout L;
  L.lo.assign(p.size(), -std::numeric_limits<double>::infinity());
  L.hi.assign(p.size(), std::numeric_limits<double>::infinity());
  double wlo = std::numeric_limits<double>::infinity(), whi = 0.0;
  for (const auto& x : pts) {
    const double wr = std::pow(10.0, m.log10_aT[static_cast<std::size_t>(x.group)]) * x.omega_rad_s;
    wlo = std::min(wlo, wr);
    whi = std::max(whi, wr);
  }
  const double margin = o.tau_margin_decades * kLn10;
  auto law_bounds = [&](const GKModel& law, std::size_t& i) {
    i += (law.has_free_spring() ? 1 : 0) + (law.has_free_dashpot() ? 1 : 0);
    for (std::size_t k = 0; k < law.kelvin_count(); ++k, i += 2) {
      L.lo[i + 1] = std::log(1.0 / whi) - margin;
      L.hi[i + 1] = std::log(1.0 / wlo) + margin;
    }
  };
  std::size_t i = 0;
  law_bounds(m.shear, i);
  if (m.axial) law_bounds(*m.axial, i);
  if (m.second) {
    // past the axial ratio, K, aT and bT to the second law (its times in the reduced time of the
    // first mechanism at the reference, so the same bounds)
    if (!m.axial && m.has_axial_rows) i += 1;
    if (m.inertia) i += 1;
    const std::size_t G = m.T_C.size();
    i += (G > 0 ? G - 1 : 0) * (m.vertical ? 2 : 1);
    law_bounds(*m.second, i);
    // the relative shift's slope within +-3 decades per 10 C, a free relative shift within +-20
    // decades (bounds that only keep the search finite)
    const std::size_t nd = m.d2_free() ? (G > 0 ? G - 1 : 0) : 1;
    for (std::size_t j = 0; j < nd; ++j, ++i) {
      L.lo[i] = m.d2_free() ? -ExtendedModel::kFreeShiftBound : -3.0;
      L.hi[i] = m.d2_free() ? ExtendedModel::kFreeShiftBound : 3.0;
    }
  }
  return L;
}

void clamp(std::vector<double>& p, const Layout& L) {
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = std::min(L.hi[i], std::max(L.lo[i], p[i]));
}

double weight(double s) { return s > 0.0 ? 1.0 / s : 1.0; }

// Weighted residuals (2 per point); false when the prediction is not finite or zero.
bool residuals(const std::vector<DataPoint>& pts, const ExtendedModel& m, const NoiseModel& nz,
               Eigen::VectorXd& r) {
  r.resize(static_cast<Eigen::Index>(2 * pts.size()));
  const double wG = weight(nz.sigma_lnG), wP = weight(nz.sigma_phase_rad);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto z = m.predict(pts[i]);
    const double a = std::abs(z);
    if (!(a > 0.0) || !std::isfinite(a)) return false;
    r[static_cast<Eigen::Index>(2 * i)] = wG * (std::log(a) - std::log(pts[i].modulus_Pa));
    r[static_cast<Eigen::Index>(2 * i + 1)] =
        wP * (std::atan2(z.imag(), z.real()) - pts[i].phase_deg * kRadPerDeg);
  }
  return true;
}

// Standard deviation of the rounding of x as recorded: the fewest significant digits d that
// reproduce x exactly, a rounding unit u = 10^(floor(log10 |x|) - d + 1), uniform rounding
// u/sqrt(12).
double rounding_sd(double x) {
  if (!(std::abs(x) > 0.0) || !std::isfinite(x)) return 0.0;
  char buf[64];
  int d = 1;
  for (; d < 17; ++d) {
    std::snprintf(buf, sizeof buf, "%.*e", d - 1, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  const double e = std::floor(std::log10(std::abs(x)));
  return std::pow(10.0, e - d + 1) / std::sqrt(12.0);
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

std::string modulus_symbol(const std::vector<DataPoint>& points) {
  for (const auto& p : points)
    if (p.kind == calibrate::ModulusKind::shear) return "|G*|";
  return points.empty() ? "|G*|" : "|E*|";
}

std::pair<double, double> recorded_resolution(const std::vector<double>& modulus_Pa,
                                              const std::vector<double>& phase_deg) {
  // The double-precision evaluation of a law (sums of a few dozen complex terms, log, atan2).
  const double arithmetic = 1e3 * std::numeric_limits<double>::epsilon();
  std::vector<double> g, p;
  for (double x : modulus_Pa)
    if (x > 0.0) g.push_back(rounding_sd(x) / x);
  for (double x : phase_deg) p.push_back(rounding_sd(x) * kRadPerDeg);
  return {std::max(arithmetic, median_of(g)), std::max(arithmetic, median_of(p))};
}

std::complex<double> ExtendedModel::predict(const DataPoint& p) const {
  const std::size_t g = static_cast<std::size_t>(p.group);
  const double aT = std::pow(10.0, log10_aT[g]);
  const double bT = vertical ? std::pow(10.0, log10_bT[g]) : 1.0;
  double f = 1.0;
  if (!replicate_factor.empty()) {
    auto it = replicate_factor.find({p.rep, p.group});
    if (it != replicate_factor.end()) f = it->second;
  }
  const double wr = aT * p.omega_rad_s;
  if (p.kind == calibrate::ModulusKind::axial && has_axial_rows) {  // axial rows beside shear rows
    const std::complex<double> E =
        axial ? law_modulus(*axial, wr)
              : axial_ratio / shear_compliance(wr, T_C[static_cast<std::size_t>(p.group)]);
    return f * bT * E;
  }
  std::complex<double> G = bT / shear_compliance(wr, T_C[static_cast<std::size_t>(p.group)]);
  if (inertia && p.kind == calibrate::ModulusKind::shear)
    G -= inertia_Pa_s2 * p.omega_rad_s * p.omega_rad_s;
  return f * G;
}

double ExtendedModel::log10_d2(int group) const {
  if (!second) return 0.0;
  if (d2_free()) return log10_d2_free[static_cast<std::size_t>(group)];
  return log10_d2_at(T_C[static_cast<std::size_t>(group)]);
}

double linear_in_T(const std::vector<double>& T_C, const std::vector<double>& v, double T) {
  const std::size_t n = T_C.size();
  if (n == 1) return v[0];
  std::size_t j = 1;  // the segment holding T, or the end one
  while (j + 1 < n && T > T_C[j]) ++j;
  const double t = (T - T_C[j - 1]) / (T_C[j] - T_C[j - 1]);
  return v[j - 1] + t * (v[j] - v[j - 1]);
}

double ExtendedModel::log10_d2_at(double T) const {
  if (!second) return 0.0;
  if (!d2_free()) return d2_slope_per_10C * (T - d2_T0_C) / 10.0;
  return linear_in_T(T_C, log10_d2_free, T);  // groups ascend in temperature (DataPoint::group)
}

std::complex<double> ExtendedModel::shear_compliance(double w_r, double T) const {
  std::complex<double> J = shear.compliance(w_r);
  if (second) J += second->compliance(w_r * std::pow(10.0, log10_d2_at(T)));
  return J;
}

GKModel ExtendedModel::shear_law_at(int group) const {
  if (!second) return shear;
  const double d = std::pow(10.0, log10_d2(group));
  // J*_second(d w): every retardation time and the dashpot's time scale times d, i.e. the
  // second law time_scaled by d (C -> d C at equal E).
  const GKModel s = second->time_scaled(d);
  std::vector<KelvinElement> k = shear.kelvin();
  k.insert(k.end(), s.kelvin().begin(), s.kelvin().end());
  std::optional<double> Cm;
  if (shear.has_free_dashpot() && s.has_free_dashpot())
    Cm = 1.0 / (1.0 / shear.Cm_Pa_s() + 1.0 / s.Cm_Pa_s());
  else if (shear.has_free_dashpot())
    Cm = shear.Cm_Pa_s();
  else if (s.has_free_dashpot())
    Cm = s.Cm_Pa_s();
  return GKModel(shear.free_spring(), Cm, k);
}

int ExtendedModel::parameter_count() const {
  int k = shear.parameter_count();
  if (axial)
    k += axial->parameter_count();
  else if (has_axial_rows)
    k += 1;
  if (inertia) k += 1;
  const int G = static_cast<int>(T_C.size());
  if (G > 1) k += (G - 1) * (vertical ? 2 : 1);
  if (second) k += second->parameter_count() + (d2_free() ? std::max(0, G - 1) : 1);
  k += static_cast<int>(replicate_factor.size());
  return k;
}

std::string ExtendedModel::describe() const {
  char buf[96];
  std::string s = shear.kind() + " N = " + std::to_string(shear.kelvin_count());
  if (axial)
    s += " + separate axial chain (" + axial->kind() +
         " N = " + std::to_string(axial->kelvin_count()) + ")";
  else if (has_axial_rows) {
    std::snprintf(buf, sizeof buf, " (axial = %.3g x shear)", axial_ratio);
    s += buf;
  }
  if (T_C.size() > 1) s += vertical ? " + horizontal and vertical shifts" : " + horizontal shifts";
  if (inertia) {
    std::snprintf(buf, sizeof buf, " + inertia K = %.3g Pa s^2", inertia_Pa_s2);
    s += buf;
  }
  if (second)
    s += " + second mechanism (" + std::to_string(second->kelvin_count()) + " element(s)" +
         (second->has_free_dashpot() ? " and the free dashpot" : "") +
         (d2_free() ? ", own free shifts)" : ", own shifts)");
  if (!replicate_factor.empty())
    s += " + " + std::to_string(replicate_factor.size()) + " replicate factor(s)";
  return s;
}

void ExtendedFitOptions::validate() const {
  if (max_iterations < 1)
    throw Error("max_iterations = " + std::to_string(max_iterations) + " must be at least 1");
  require_non_negative_finite("tau_margin_decades", tau_margin_decades);
  require_positive_finite("relative_tolerance", relative_tolerance);
}

FitQuality evaluate(const std::vector<DataPoint>& pts, const ExtendedModel& m,
                    const NoiseModel& nz) {
  FitQuality q;
  q.n = static_cast<int>(pts.size());
  q.k = m.parameter_count();
  calibrate::ErrorAccumulator acc;
  for (const auto& p : pts) {
    const auto z = m.predict(p);
    const double a = std::abs(z), ph = std::atan2(z.imag(), z.real()) / kRadPerDeg;
    const double dG = std::log(a / p.modulus_Pa), dP = (ph - p.phase_deg) * kRadPerDeg;
    q.rss_lnG += dG * dG;
    q.rss_phase_rad2 += dP * dP;
    acc.add(p.modulus_Pa, a, p.phase_deg, ph);
  }
  q.errors = acc.summary();
  const double n = std::max(1, q.n);
  const double sG2 = nz.sigma_lnG * nz.sigma_lnG, sP2 = nz.sigma_phase_rad * nz.sigma_phase_rad;
  q.chi2_G = sG2 > 0 ? q.rss_lnG / sG2 : q.rss_lnG;
  q.chi2_phase = sP2 > 0 ? q.rss_phase_rad2 / sP2 : q.rss_phase_rad2;
  const double tiny = 1e-300;
  const double s1 = std::max({sG2, q.rss_lnG / n, tiny}),
               s2 = std::max({sP2, q.rss_phase_rad2 / n, tiny});
  q.bic = n * std::log(s1) + q.rss_lnG / s1 + n * std::log(s2) + q.rss_phase_rad2 / s2 +
          q.k * std::log(2.0 * n);
  return q;
}

ExtendedFit fit_extended(const std::vector<DataPoint>& pts, const ExtendedModel& start,
                         const NoiseModel& nz, const ExtendedFitOptions& opt) {
  opt.validate();
  if (pts.empty()) throw Error("fit_extended: no data points");
  const Layout L = bounds(pts, start, opt);
  std::vector<double> p = pack(start);
  clamp(p, L);
  ExtendedModel cur = start;
  Eigen::VectorXd r;
  if (!unpack(start, p, cur) || !residuals(pts, cur, nz, r))
    throw Error("fit_extended: the start model predicts a zero or non-finite modulus");
  double cost = r.squaredNorm();
  const Eigen::Index np = static_cast<Eigen::Index>(p.size()), nr = r.size();
  Eigen::MatrixXd J(nr, np);
  double lambda = 1e-3;
  ExtendedFit out;
  out.how = "iteration limit reached";
  int it = 0;
  bool converged = false;
  for (; it < opt.max_iterations; ++it) {
    // Forward-difference Jacobian for the steps (step 1e-7 on log-parameters: relative error ~1e-7,
    // ample for a search direction; the covariance below uses central differences).
    ExtendedModel tmp = cur;
    Eigen::VectorXd rp;
    for (Eigen::Index j = 0; j < np; ++j) {
      const double h = 1e-7;
      std::vector<double> a = p;
      a[static_cast<std::size_t>(j)] += h;
      if (!unpack(start, a, tmp) || !residuals(pts, tmp, nz, rp)) {
        J.col(j).setZero();
        continue;
      }
      J.col(j) = (rp - r) / h;
    }
    const Eigen::MatrixXd A = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    bool accepted = false;
    for (int tries = 0; tries < 12 && !accepted; ++tries) {
      Eigen::MatrixXd B = A;
      for (Eigen::Index j = 0; j < np; ++j) B(j, j) += lambda * (A(j, j) + 1e-12);
      const Eigen::VectorXd d = B.ldlt().solve(-g);
      std::vector<double> q = p;
      for (Eigen::Index j = 0; j < np; ++j) q[static_cast<std::size_t>(j)] += d[j];
      clamp(q, L);
      ExtendedModel trial = cur;
      Eigen::VectorXd rt;
      if (d.allFinite() && unpack(start, q, trial) && residuals(pts, trial, nz, rt) &&
          rt.squaredNorm() < cost) {
        const double c_new = rt.squaredNorm();
        const double rel = (cost - c_new) / std::max(cost, 1e-300);
        const bool near_gauss_newton =
            lambda <= 1e-2;  // a tiny gain from a damped step is not convergence
        p = q;
        cur = trial;
        r = rt;
        cost = c_new;
        lambda = std::max(lambda / 3.0, 1e-12);
        accepted = true;
        if (rel < opt.relative_tolerance && near_gauss_newton) {
          out.how = "converged (relative chi2 change below tolerance)";
          converged = true;
        }
      } else {
        lambda *= 4.0;
      }
    }
    if (!accepted) {
      out.how = "converged (no step lowers chi2)";
      break;
    }
    if (converged) break;
  }
  out.iterations = std::min(it + 1, opt.max_iterations);
  out.model = cur;
  out.quality = evaluate(pts, cur, nz);
  // Covariance at the solution.
  {
    ExtendedModel tmp = cur;
    Eigen::VectorXd rp, rm;
    for (Eigen::Index j = 0; j < np; ++j) {
      const double h = 1e-6;
      std::vector<double> a = p, b = p;
      a[static_cast<std::size_t>(j)] += h;
      b[static_cast<std::size_t>(j)] -= h;
      if (!unpack(start, a, tmp) || !residuals(pts, tmp, nz, rp) || !unpack(start, b, tmp) ||
          !residuals(pts, tmp, nz, rm)) {
        J.col(j).setZero();
        continue;
      }
      J.col(j) = (rp - rm) / (2.0 * h);
    }
    const Eigen::MatrixXd A = J.transpose() * J;
    const Eigen::MatrixXd C = A.completeOrthogonalDecomposition().pseudoInverse();
    const double dof = std::max(1.0, static_cast<double>(nr - np));
    const double scale = std::max(1.0, cost / dof);
    std::vector<double> se(static_cast<std::size_t>(np));
    for (Eigen::Index j = 0; j < np; ++j)
      se[static_cast<std::size_t>(j)] = std::sqrt(std::max(0.0, C(j, j) * scale));
    // positions: law(s), axial ratio, K, aT (G - 1), bT (G - 1)
    std::size_t i = static_cast<std::size_t>(cur.shear.parameter_count());
    if (cur.axial)
      i += static_cast<std::size_t>(cur.axial->parameter_count());
    else if (cur.has_axial_rows)
      i += 1;
    if (cur.inertia) out.inertia_relative_se = se[i++];  // of ln K
    const int G = static_cast<int>(cur.T_C.size());
    i += static_cast<std::size_t>(std::max(0, G - 1));
    out.log10_bT_se.assign(static_cast<std::size_t>(G), 0.0);
    if (cur.vertical)
      for (int g = 0; g < G; ++g)
        if (g != cur.ref_group) out.log10_bT_se[static_cast<std::size_t>(g)] = se[i++];
    if (cur.second && !cur.d2_free()) out.d2_slope_se = se.back();  // the last parameter (pack)
    if (cur.d2_free()) {                                            // the last G - 1 parameters
      out.log10_d2_se.assign(static_cast<std::size_t>(G), 0.0);
      std::size_t j = se.size() - static_cast<std::size_t>(G - 1);
      for (int g = 0; g < G; ++g)
        if (g != cur.ref_group) out.log10_d2_se[static_cast<std::size_t>(g)] = se[j++];
    }
  }
  return out;
}

}  // namespace vedem::diagnose
