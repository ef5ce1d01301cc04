#include "vedem/calibrate/fit_model.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <limits>
#include <nlopt.hpp>
#include <sstream>

#include "vedem/calibrate/nnls.hpp"
#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/timing.hpp"

namespace vedem::calibrate {

using cplx = std::complex<double>;

const char* objective_name(Objective o) { return o == Objective::seed002 ? "seed002" : "log"; }

Objective parse_objective(const std::string& name) {
  if (name == "seed002" || name == "eq35") return Objective::seed002;
  if (name == "log") return Objective::log;
  throw Error("objective = '" + name + "' must be 'seed002' (seed 002 eq 35) or 'log'");
}

void ModelFitOptions::validate() const {
  if (max_evaluations < 1)
    throw Error("max_evaluations = " + std::to_string(max_evaluations) + " must be at least 1");
  require_non_negative_finite("tau_margin_decades", tau_margin_decades);
  require_positive_finite("relative_tolerance", relative_tolerance);
}

namespace {

struct Prepared {
  const std::vector<MasterPoint>* pts = nullptr;
  std::vector<double> w;            // reduced angular frequency (joint refinement: measured)
  std::vector<int> aT_par, bT_par;  // joint refinement: index of the point's ln aT / ln bT, or -1
  std::size_t shift_params = 0;  // joint refinement: how many shift parameters follow the GK ones
  std::vector<cplx> G0, lnG0;
  std::vector<double> Gp0, Gpp0;
  double wmin = 0, wmax = 0;
  double Jmin = 0, Jmax = 0, Fmin = 0, Fmax = 0;  // |J0| and w |J0| ranges
};

Prepared prepare(const std::vector<MasterPoint>& pts) {
  if (pts.size() < 3)
    throw Error("model fit: needs at least 3 points, has " + std::to_string(pts.size()));
  Prepared P;
  P.pts = &pts;
  P.wmin = std::numeric_limits<double>::infinity();
  P.wmax = 0;
  P.Jmin = P.Fmin = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const MasterPoint& p = pts[i];
    const std::string at = "model fit point " + std::to_string(i) + ": ";
    require_positive_finite(at + "omega_r_rad_s", p.omega_r_rad_s);
    require_positive_finite(at + "modulus_Pa", p.modulus_Pa);
    if (!(p.phase_deg > 0.0 && p.phase_deg <= 90.0))
      throw Error(at + "phase_deg = " + format_value(p.phase_deg) + " must be in (0, 90]");
    const double phi = p.phase_deg * kRadPerDeg;
    const cplx G = std::polar(p.modulus_Pa, phi);
    P.w.push_back(p.omega_r_rad_s);
    P.G0.push_back(G);
    P.lnG0.push_back(cplx(std::log(p.modulus_Pa), phi));
    // At exactly 90 deg G' is 0; eq 35 then has no finite value, so it is held at a tiny fraction.
    P.Gp0.push_back(std::max(G.real(), 1e-12 * p.modulus_Pa));
    P.Gpp0.push_back(G.imag());
    P.wmin = std::min(P.wmin, p.omega_r_rad_s);
    P.wmax = std::max(P.wmax, p.omega_r_rad_s);
    const double J = 1.0 / p.modulus_Pa;
    P.Jmin = std::min(P.Jmin, J);
    P.Jmax = std::max(P.Jmax, J);
    P.Fmin = std::min(P.Fmin, p.omega_r_rad_s * J);
    P.Fmax = std::max(P.Fmax, p.omega_r_rad_s * J);
  }
  return P;
}

// Mean objective at log-parameters p (layout ln[J_m, F_m, J_1, tau_1, ..., J_N, tau_N], then, in
// a joint refinement, the shift parameters ln aT and ln bT that points refer to).
double objective(const Prepared& P, const double* p, std::size_t dim, Objective obj, double* grad) {
  const std::size_t gk = dim - P.shift_params, N = (gk - 2) / 2;
  const double Jm = std::exp(p[0]), Fm = std::exp(p[1]);
  std::vector<double> Jk(N), tk(N);
  for (std::size_t k = 0; k < N; ++k) {
    Jk[k] = std::exp(p[2 + 2 * k]);
    tk[k] = std::exp(p[3 + 2 * k]);
  }
  if (grad) std::fill(grad, grad + dim, 0.0);
  std::vector<cplx> dJ(gk);
  double f = 0.0;
  const std::size_t n = P.w.size();
  const bool joint = P.shift_params > 0;
  for (std::size_t i = 0; i < n; ++i) {
    const int ia = joint ? P.aT_par[i] : -1, ib = joint ? P.bT_par[i] : -1;
    const double w = ia >= 0 ? P.w[i] * std::exp(p[ia]) : P.w[i];
    const double lnb = ib >= 0 ? p[ib] : 0.0;
    const cplx iw(0.0, w);
    cplx J = Jm + Fm / iw;
    dJ[0] = Jm;
    dJ[1] = Fm / iw;
    cplx dJ_dlnw = -dJ[1];  // dJ / d ln w = dJ / d ln aT
    for (std::size_t k = 0; k < N; ++k) {
      const cplx a = 1.0 / (1.0 + iw * tk[k]);
      J += Jk[k] * a;
      dJ[2 + 2 * k] = Jk[k] * a;
      dJ[3 + 2 * k] = -Jk[k] * iw * tk[k] * a * a;
      dJ_dlnw += dJ[3 + 2 * k];
    }
    if (obj == Objective::log) {
      const cplx r = lnb - std::log(J) - P.lnG0[i];
      f += std::norm(r);
      if (grad) {
        const cplx c = std::conj(r) / J;
        for (std::size_t j = 0; j < gk; ++j) grad[j] += -2.0 * (c * dJ[j]).real();
        if (ia >= 0) grad[ia] += -2.0 * (c * dJ_dlnw).real();
        if (ib >= 0) grad[ib] += 2.0 * r.real();
      }
    } else {
      const cplx G = std::exp(lnb) / J;
      const double r1 = G.real() / P.Gp0[i] - 1.0, r2 = G.imag() / P.Gpp0[i] - 1.0;
      f += r1 * r1 + r2 * r2;
      if (grad) {
        const cplx mGJ = -G / J;  // dG/dJ
        auto add = [&](std::size_t j, cplx dG) {
          grad[j] += 2.0 * (r1 * dG.real() / P.Gp0[i] + r2 * dG.imag() / P.Gpp0[i]);
        };
        for (std::size_t j = 0; j < gk; ++j) add(j, mGJ * dJ[j]);
        if (ia >= 0) add(static_cast<std::size_t>(ia), mGJ * dJ_dlnw);
        if (ib >= 0) add(static_cast<std::size_t>(ib), G);
      }
    }
  }
  f /= static_cast<double>(n);
  if (grad)
    for (std::size_t j = 0; j < dim; ++j) grad[j] /= static_cast<double>(n);
  return f;
}

// NNLS on the linearised objective for fixed taus; returns [J_m, F_m, J_1..J_N] (>= 0).
Eigen::VectorXd linear_solve(const Prepared& P, const std::vector<double>& tau, Objective obj) {
  const Eigen::Index n = static_cast<Eigen::Index>(P.w.size());
  const Eigen::Index m = 2 + static_cast<Eigen::Index>(tau.size());
  Eigen::MatrixXd A(2 * n, m);
  Eigen::VectorXd b(2 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const cplx iw(0.0, P.w[static_cast<std::size_t>(i)]);
    const cplx G0 = P.G0[static_cast<std::size_t>(i)];
    for (Eigen::Index j = 0; j < m; ++j) {
      const cplx a = j == 0   ? cplx(1.0)
                     : j == 1 ? 1.0 / iw
                              : 1.0 / (1.0 + iw * tau[static_cast<std::size_t>(j - 2)]);
      if (obj == Objective::log) {
        const cplx q = a * G0;  // a / J0
        A(2 * i, j) = q.real();
        A(2 * i + 1, j) = q.imag();
      } else {
        const cplx q = G0 * G0 * a;
        A(2 * i, j) = q.real() / P.Gp0[static_cast<std::size_t>(i)];
        A(2 * i + 1, j) = q.imag() / P.Gpp0[static_cast<std::size_t>(i)];
      }
    }
    b[2 * i] = 1.0;
    b[2 * i + 1] = obj == Objective::log ? 0.0 : 1.0;
  }
  Eigen::VectorXd scale = A.colwise().norm().transpose();
  for (Eigen::Index j = 0; j < m; ++j) {
    if (!(scale[j] > 0)) scale[j] = 1.0;
    A.col(j) /= scale[j];
  }
  Eigen::VectorXd x = nnls(A, b).x;
  return x.cwiseQuotient(scale);
}

// Log-parameters from compliances; zero free spring/dashpot get a start far below the data's
// compliance (the refinement may raise them); zero Kelvin elements are dropped.
std::vector<double> to_params(const Prepared& P, const Eigen::VectorXd& x,
                              const std::vector<double>& tau) {
  std::vector<double> p;
  p.push_back(std::log(x[0] > 0 ? x[0] : 1e-3 * P.Jmin));
  p.push_back(std::log(x[1] > 0 ? x[1] : 1e-3 * P.Fmin));
  for (std::size_t k = 0; k < tau.size(); ++k)
    if (x[static_cast<Eigen::Index>(k + 2)] > 0) {
      p.push_back(std::log(x[static_cast<Eigen::Index>(k + 2)]));
      p.push_back(std::log(tau[k]));
    }
  return p;
}

struct NloptData {
  const Prepared* P;
  Objective obj;
  int evals = 0;
};

double nlopt_fn(unsigned n, const double* x, double* grad, void* data) {
  auto* d = static_cast<NloptData*>(data);
  ++d->evals;
  return objective(*d->P, x, n, d->obj, grad);
}

// Bounds of the GK log-parameters: compliances from 1e-6 of the smallest to 1e3 times the largest
// of the data's (these only keep L-BFGS finite; a parameter at such a bound has no effect on the
// fit), retardation times within tau_margin_decades of the data's range.
void gk_bounds(const Prepared& P, std::size_t gk, const ModelFitOptions& opt,
               std::vector<double>& lo, std::vector<double>& hi) {
  const double big = std::log(1e3), small = std::log(1e-6);
  lo[0] = std::log(P.Jmin) + small;
  hi[0] = std::log(P.Jmax) + big;
  lo[1] = std::log(P.Fmin) + small;
  hi[1] = std::log(P.Fmax) + big;
  const double m = opt.tau_margin_decades * std::log(10.0);
  for (std::size_t k = 2; k < gk; k += 2) {
    lo[k] = lo[0];
    hi[k] = hi[0];
    lo[k + 1] = std::log(1.0 / P.wmax) - m;
    hi[k + 1] = std::log(1.0 / P.wmin) + m;
  }
}

// L-BFGS from p within [lo, hi]; p becomes the best point found (never worse than the start).
double run_lbfgs(const Prepared& P, std::vector<double>& p, const std::vector<double>& lo,
                 const std::vector<double>& hi, const ModelFitOptions& opt, int* evals,
                 std::string* how) {
  const std::size_t dim = p.size();
  for (std::size_t j = 0; j < dim; ++j) p[j] = std::min(hi[j], std::max(lo[j], p[j]));
  const std::vector<double> start = p;
  const double f_start = objective(P, p.data(), dim, opt.objective, nullptr);
  nlopt::opt o(nlopt::LD_LBFGS, static_cast<unsigned>(dim));
  NloptData data{&P, opt.objective, 0};
  o.set_min_objective(nlopt_fn, &data);
  o.set_lower_bounds(lo);
  o.set_upper_bounds(hi);
  o.set_ftol_rel(opt.relative_tolerance);
  o.set_maxeval(opt.max_evaluations);
  double f = f_start;
  try {
    const nlopt::result r = o.optimize(p, f);
    switch (r) {
      case nlopt::FTOL_REACHED:
        *how = "converged (relative objective change below tolerance)";
        break;
      case nlopt::XTOL_REACHED:
        *how = "converged (parameter change below tolerance)";
        break;
      case nlopt::MAXEVAL_REACHED:
        *how = "stopped at the evaluation limit";
        break;
      case nlopt::SUCCESS:
        *how = "converged";
        break;
      default:
        *how = "stopped (nlopt result " + std::to_string(static_cast<int>(r)) + ")";
    }
  } catch (const nlopt::roundoff_limited&) {
    *how = "converged to round-off";
  } catch (const std::exception& e) {
    *how = std::string("L-BFGS failed (") + e.what() + "); kept the best point";
  }
  f = objective(P, p.data(), dim, opt.objective, nullptr);
  if (!(f <= f_start)) {
    p = start;
    f = f_start;
  }
  *evals = data.evals;
  return f;
}

GKModel model_from_params(const std::vector<double>& p, std::size_t gk) {
  std::vector<KelvinElement> kel;
  for (std::size_t k = 2; k < gk; k += 2) {
    const double J = std::exp(p[k]), tau = std::exp(p[k + 1]);
    kel.push_back(KelvinElement{1.0 / J, tau / J});
  }
  std::sort(kel.begin(), kel.end(),
            [](const KelvinElement& a, const KelvinElement& b) { return a.tau_s() < b.tau_s(); });
  return GKModel(1.0 / std::exp(p[0]), 1.0 / std::exp(p[1]), std::move(kel));
}

void score(ModelFit& fit, const std::vector<MasterPoint>& pts) {
  ErrorAccumulator acc;
  fit.rss_log = 0.0;
  for (const auto& pt : pts) {
    const cplx J = fit.model.compliance(pt.omega_r_rad_s);
    const double Gf = 1.0 / std::abs(J), pf = std::atan2(-J.imag(), J.real()) / kRadPerDeg;
    acc.add(pt.modulus_Pa, Gf, pt.phase_deg, pf);
    const double dl = std::log(Gf / pt.modulus_Pa), dp = (pf - pt.phase_deg) * kRadPerDeg;
    fit.rss_log += dl * dl + dp * dp;
  }
  fit.errors = acc.summary();
}

ModelFit refine(const Prepared& P, std::vector<double> p, int grid, const ModelFitOptions& opt) {
  const std::size_t dim = p.size();
  ModelFit fit;
  fit.grid_size = grid;
  fit.nnls_nonzero = static_cast<int>((dim - 2) / 2);
  fit.objective_linear = objective(P, p.data(), dim, opt.objective, nullptr);
  std::vector<double> lo(dim), hi(dim);
  gk_bounds(P, dim, opt, lo, hi);
  fit.objective = run_lbfgs(P, p, lo, hi, opt, &fit.evaluations, &fit.optimizer);
  fit.model = model_from_params(p, dim);
  score(fit, *P.pts);
  return fit;
}

std::vector<double> grid(double wmin, double wmax, int N) {
  std::vector<double> tau(static_cast<std::size_t>(N));
  const double a = std::log(1.0 / wmax), b = std::log(1.0 / wmin);
  for (int k = 0; k < N; ++k)
    tau[static_cast<std::size_t>(k)] = std::exp(N == 1 ? 0.5 * (a + b) : a + (b - a) * k / (N - 1));
  return tau;
}

}  // namespace

double gk_objective(const std::vector<MasterPoint>& points, const std::vector<double>& p,
                    Objective obj, std::vector<double>* gradient) {
  if (p.size() < 2 || p.size() % 2 != 0)
    throw Error("gk_objective: " + std::to_string(p.size()) + " parameters; needs 2 + 2 N");
  const Prepared P = prepare(points);
  if (gradient) gradient->assign(p.size(), 0.0);
  return objective(P, p.data(), p.size(), obj, gradient ? gradient->data() : nullptr);
}

ModelFit fit_gk(const std::vector<MasterPoint>& points, int N, const ModelFitOptions& opt) {
  opt.validate();
  const auto t0 = std::chrono::steady_clock::now();
  if (N < 1)
    throw Error("GK fit: N = " + std::to_string(N) + " Kelvin elements must be at least 1");
  if (N == 1) return fit_burgers(points, opt);
  const Prepared P = prepare(points);
  if (2 * points.size() < static_cast<std::size_t>(2 + 2 * N))
    throw Error("GK fit: " + std::to_string(points.size()) + " points (" +
                std::to_string(2 * points.size()) + " values) cannot determine " +
                std::to_string(2 + 2 * N) + " parameters");
  const auto tau = grid(P.wmin, P.wmax, N);
  const Eigen::VectorXd x = linear_solve(P, tau, opt.objective);
  ModelFit fit = refine(P, to_params(P, x, tau), N, opt);
  fit.seconds = seconds_since(t0);
  return fit;
}

ModelFit fit_burgers(const std::vector<MasterPoint>& points, const ModelFitOptions& opt) {
  opt.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const Prepared P = prepare(points);
  const double a = std::log10(1.0 / P.wmax), b = std::log10(1.0 / P.wmin);
  const int steps = std::max(1, static_cast<int>(std::ceil(8.0 * (b - a))));
  std::vector<double> best;
  double best_f = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= steps; ++i) {
    const std::vector<double> tau{std::pow(10.0, a + (b - a) * i / steps)};
    Eigen::VectorXd x = linear_solve(P, tau, opt.objective);
    if (!(x[2] > 0)) x[2] = 1e-3 * P.Jmin;  // a Burgers keeps its Kelvin element
    const auto p = to_params(P, x, tau);
    const double f = objective(P, p.data(), p.size(), opt.objective, nullptr);
    if (f < best_f) {
      best_f = f;
      best = p;
    }
  }
  ModelFit fit = refine(P, best, 1, opt);
  fit.seconds = seconds_since(t0);
  return fit;
}

SelectionCandidate selection_candidate(const ModelFit& f, int grid_size) {
  SelectionCandidate c;
  c.grid_size = grid_size;
  c.N = static_cast<int>(f.model.kelvin_count());
  c.k = f.model.parameter_count();
  c.objective = f.objective;
  c.rss_log = f.rss_log;
  c.errors = f.errors;
  c.seconds = f.seconds;
  return c;
}

int selection_grid_limit(const std::vector<MasterPoint>& points, int N_max) {
  const Prepared P = prepare(points);
  if (N_max <= 0) N_max = static_cast<int>(std::ceil(2.0 * std::log10(P.wmax / P.wmin))) + 2;
  return std::max(1, std::min(N_max, static_cast<int>(points.size()) - 1));
}

BicValue selection_bic(double rss_lnG, double rss_phase_rad2, std::size_t n_points, int k,
                       double sigma_lnG, double sigma_phi_rad) {
  const double n = static_cast<double>(n_points);
  const double sG2 = std::max({sigma_lnG * sigma_lnG, rss_lnG / n, 1e-300});
  const double sP2 = std::max({sigma_phi_rad * sigma_phi_rad, rss_phase_rad2 / n, 1e-300});
  BicValue b;
  b.chi2 = rss_lnG / sG2 + rss_phase_rad2 / sP2;
  b.bic = n * std::log(sG2) + rss_lnG / sG2 + n * std::log(sP2) + rss_phase_rad2 / sP2 +
          k * std::log(2.0 * n);
  return b;
}

ModelSelection select_gk(const std::vector<MasterPoint>& points, int N_max, double sigma_lnG,
                         double sigma_phi_rad, const ModelFitOptions& opt) {
  opt.validate();
  require_non_negative_finite("sigma_lnG", sigma_lnG);
  require_non_negative_finite("sigma_phi_rad", sigma_phi_rad);
  N_max = selection_grid_limit(points, N_max);  // also checks the points
  const int patience = 3;

  ModelSelection sel;
  SelectionReport& rep = sel.report;
  rep.sigma_lnG = sigma_lnG;
  rep.sigma_phi_rad = sigma_phi_rad;
  std::ostringstream c;
  c << "BIC = sum over ln|G*| and phase of [n ln s^2 + RSS / s^2] + k ln(2n), s^2 = max(replicate "
       "scatter^2, RSS/n) (the replicate scatter is the noise floor; misfit beyond it counts as "
       "noise "
       "of unknown size); replicate scatter "
    << format_value(sigma_lnG) << " in ln|G*| and " << format_value(sigma_phi_rad / kRadPerDeg)
    << " deg; n = " << points.size() << " points; grid sizes N = 1.." << N_max
    << ", stopping after " << patience << " sizes without improvement";
  rep.criterion = c.str();

  std::vector<ModelFit> fits;
  int best = -1, since_best = 0;
  for (int N = 1; N <= N_max; ++N) {
    ModelFit f = N == 1 ? fit_burgers(points, opt) : fit_gk(points, N, opt);
    SelectionCandidate cand = selection_candidate(f, N);
    double rssG = 0.0, rssP = 0.0;
    for (const auto& pt : points) {
      const cplx J = f.model.compliance(pt.omega_r_rad_s);
      const double dl = std::log(1.0 / std::abs(J) / pt.modulus_Pa);
      const double dp = std::atan2(-J.imag(), J.real()) - pt.phase_deg * kRadPerDeg;
      rssG += dl * dl;
      rssP += dp * dp;
    }
    const BicValue b = selection_bic(rssG, rssP, points.size(), cand.k, sigma_lnG, sigma_phi_rad);
    cand.chi2 = b.chi2;
    cand.bic = b.bic;
    rep.candidates.push_back(cand);
    fits.push_back(std::move(f));
    const int i = static_cast<int>(rep.candidates.size()) - 1;
    if (best < 0 || cand.bic < rep.candidates[static_cast<std::size_t>(best)].bic) {
      best = i;
      since_best = 0;
    } else if (++since_best >= patience) {
      break;
    }
  }
  rep.chosen = best;
  sel.best = std::move(fits[static_cast<std::size_t>(best)]);
  return sel;
}

}  // namespace vedem::calibrate

namespace vedem::calibrate {

JointFit refine_with_shifts(const std::vector<ShiftedPoint>& points, const GKModel& start,
                            std::vector<double> log10_aT, std::vector<double> log10_bT,
                            int ref_group, bool vertical, const ModelFitOptions& opt) {
  opt.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t G = log10_aT.size();
  if (log10_bT.size() != G)
    throw Error("joint refinement: " + std::to_string(G) + " horizontal but " +
                std::to_string(log10_bT.size()) + " vertical shifts");
  if (ref_group < 0 || static_cast<std::size_t>(ref_group) >= G)
    throw Error("joint refinement: reference group " + std::to_string(ref_group) +
                " is not one of the " + std::to_string(G) + " groups");
  if (!start.has_free_spring() || !start.has_free_dashpot())
    throw Error("joint refinement: the start model needs a free spring and a free dashpot");
  // The start model's parameters and the free shift parameters.
  std::vector<double> p{std::log(1.0 / start.Em_Pa()), std::log(1.0 / start.Cm_Pa_s())};
  for (const auto& k : start.kelvin()) {
    p.push_back(std::log(1.0 / k.E_Pa));
    p.push_back(std::log(k.tau_s()));
  }
  const std::size_t gk = p.size();
  std::vector<int> a_par(G, -1), b_par(G, -1);
  for (std::size_t g = 0; g < G; ++g) {
    require_finite("joint refinement log10_aT[" + std::to_string(g) + "]", log10_aT[g]);
    require_finite("joint refinement log10_bT[" + std::to_string(g) + "]", log10_bT[g]);
    if (static_cast<int>(g) == ref_group) continue;
    a_par[g] = static_cast<int>(p.size());
    p.push_back(log10_aT[g] * std::log(10.0));
  }
  if (vertical)
    for (std::size_t g = 0; g < G; ++g) {
      if (static_cast<int>(g) == ref_group) continue;
      b_par[g] = static_cast<int>(p.size());
      p.push_back(log10_bT[g] * std::log(10.0));
    }

  // Reduced points at the start shifts (for the bounds and the final errors).
  std::vector<MasterPoint> reduced;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const ShiftedPoint& q = points[i];
    if (q.group < 0 || static_cast<std::size_t>(q.group) >= G)
      throw Error("joint refinement point " + std::to_string(i) + ": group " +
                  std::to_string(q.group) + " is not one of the " + std::to_string(G) + " groups");
    const auto g = static_cast<std::size_t>(q.group);
    reduced.push_back(MasterPoint{q.omega_rad_s * std::pow(10.0, log10_aT[g]),
                                  q.modulus_Pa / std::pow(10.0, vertical ? log10_bT[g] : 0.0),
                                  q.phase_deg});
  }
  Prepared P = prepare(reduced);
  // The data at their own frequencies and moduli; the shifts are parameters now.
  P.shift_params = p.size() - gk;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const ShiftedPoint& q = points[i];
    const auto g = static_cast<std::size_t>(q.group);
    P.w[i] = q.omega_rad_s * (a_par[g] < 0 ? std::pow(10.0, log10_aT[g]) : 1.0);
    const double lnG =
        std::log(q.modulus_Pa) - (vertical && b_par[g] < 0 ? log10_bT[g] * std::log(10.0) : 0.0);
    const cplx G0 = std::polar(std::exp(lnG), q.phase_deg * kRadPerDeg);
    P.G0[i] = G0;
    P.lnG0[i] = cplx(lnG, q.phase_deg * kRadPerDeg);
    P.Gp0[i] = std::max(G0.real(), 1e-12 * std::abs(G0));
    P.Gpp0[i] = G0.imag();
    P.aT_par.push_back(a_par[g]);
    P.bT_par.push_back(b_par[g]);
  }
  std::vector<double> lo(p.size()), hi(p.size());
  gk_bounds(P, gk, opt, lo, hi);
  for (std::size_t j = gk; j < p.size(); ++j) {
    // Guard rails only: a shift that moves this far from the model-free one is reported as such.
    lo[j] = p[j] - 3.0 * std::log(10.0);
    hi[j] = p[j] + 3.0 * std::log(10.0);
  }
  JointFit out;
  ModelFit& fit = out.fit;
  fit.grid_size = static_cast<int>(start.kelvin_count());
  fit.nnls_nonzero = fit.grid_size;
  fit.objective_linear = objective(P, p.data(), p.size(), opt.objective, nullptr);
  fit.objective = run_lbfgs(P, p, lo, hi, opt, &fit.evaluations, &fit.optimizer);
  fit.model = model_from_params(p, gk);
  out.log10_aT = log10_aT;
  out.log10_bT = log10_bT;
  for (std::size_t g = 0; g < G; ++g) {
    if (a_par[g] >= 0) out.log10_aT[g] = p[static_cast<std::size_t>(a_par[g])] / std::log(10.0);
    if (b_par[g] >= 0) out.log10_bT[g] = p[static_cast<std::size_t>(b_par[g])] / std::log(10.0);
    if (!vertical) out.log10_bT[g] = 0.0;
  }
  std::vector<MasterPoint> final_pts;
  for (const auto& q : points) {
    const auto g = static_cast<std::size_t>(q.group);
    final_pts.push_back(MasterPoint{q.omega_rad_s * std::pow(10.0, out.log10_aT[g]),
                                    q.modulus_Pa / std::pow(10.0, out.log10_bT[g]), q.phase_deg});
  }
  score(fit, final_pts);
  fit.seconds = seconds_since(t0);
  return out;
}

}  // namespace vedem::calibrate
