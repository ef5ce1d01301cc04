#include "vedem/integrate/cvode_integrator.hpp"

#include <cvode/cvode_ls.h>
#include <sunlinsol/sunlinsol_klu.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "vedem/core/error.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/integrate/condensed_solver.hpp"
#include "vedem/integrate/serial_vector_ops.hpp"
#include "vedem/integrate/sundials_handles.hpp"

namespace vedem {

void CvodeOptions::validate() const {
  require_positive_finite("rtol", rtol);
  if (rtol >= 1.0) throw Error("rtol = " + format_value(rtol) + " must be below 1");
  require_positive_finite("displacement_scale_m", displacement_scale_m);
  require_positive_finite("velocity_scale_m_s", velocity_scale_m_s);
  require_positive_finite("rotation_scale_rad", rotation_scale_rad);
  require_positive_finite("plate_scale", plate_scale);
  require_positive_finite("atol_ratio", atol_ratio);
  if (max_order < 1 || max_order > 5)
    throw Error("max_order = " + std::to_string(max_order) + " must be in 1..5 (BDF)");
  if (max_steps < 1) throw Error("max_steps = " + std::to_string(max_steps) + " must be positive");
  require_non_negative_finite("max_step_s", max_step_s);
  require_non_negative_finite("initial_step_s", initial_step_s);
  if (lsetup_frequency < 0)
    throw Error("lsetup_frequency = " + std::to_string(lsetup_frequency) + " must be >= 0");
  require_non_negative_finite("delta_gamma_max_lsetup", delta_gamma_max_lsetup);
  require_non_negative_finite("linear_tolerance_factor", linear_tolerance_factor);
  condensed.validate();
}

struct CvodeIntegrator::Impl {
  const DemSystem& sys;
  PlateInput input;
  CvodeOptions opt;
  sundials::Context ctx;
  sundials::Vector y, atol;
  sundials::SparseMatrix A;
  sundials::LinearSolver ls;
  sundials::CvodeMemory mem;
  std::unique_ptr<CondensedSolver> condensed;  // linear_solver == condensed
  N_Vector weights = nullptr;                  // CVODE's error weights of the current solve
  CscMatrix jac_at_y;                          // a nonlinear system's Jacobian at the state
  std::string callback_error;                  // an exception caught inside a callback
  std::string cvode_message;                   // the last message of CVODE's error handler
  double wall_s = 0.0;
  // The condensed solver's counters at the last restart() (summary() counts from there, as
  // CVODE's own counters do after CVodeReInit).
  long factorizations0 = 0, reuses0 = 0, linear_iterations0 = 0;

  Impl(const DemSystem& s, PlateInput in, const CvodeOptions& o)
      : sys(s), input(std::move(in)), opt(o) {}

  static int rhs(realtype t, N_Vector y, N_Vector ydot, void* user) {
    auto* self = static_cast<Impl*>(user);
    try {
      self->sys.rhs(N_VGetArrayPointer(y), self->input(t), N_VGetArrayPointer(ydot));
      return 0;
    } catch (const std::exception& e) {
      self->callback_error = e.what();
      return -1;  // unrecoverable
    }
  }
  // The condensed solver as a matrix-embedded SUNLinearSolver. CVODE never calls setup for such a
  // solver (it has no matrix), so solve decides: it reads CVODE's current gamma and, when there is
  // no factorization yet or gamma has moved by more than delta_gamma_max_lsetup (default 0.2,
  // CVODE's own rule for matrix-based solvers) from the factored one, takes a stored factor within
  // half that change (CondensedSolver::use_cached) or factors again; with a stale gamma the
  // correction is scaled by 2 / (1 + gamma / gamma_factored) as CVODE does for matrix-based
  // solvers. Half, because stored factors taken anywhere within the threshold slowed Newton: on
  // the seed 002 DSR point at 1 Hz 614 Newton iterations instead of 502 (6 factorizations instead
  // of 10); within half of it 502 (7), while the MSCR protocol keeps most of the gain (quick
  // protocol on seed 002: 95 factorizations -> 57, factor + solve time 65 s -> 51 s).
  static SUNLinearSolver_Type ls_type(SUNLinearSolver) { return SUNLINEARSOLVER_MATRIX_EMBEDDED; }
  static int ls_solve(SUNLinearSolver S, SUNMatrix, N_Vector x, N_Vector b, realtype tol) {
    auto* self = static_cast<Impl*>(S->content);
    try {
      realtype gamma = 0.0;
      if (CVodeGetCurrentGamma(self->mem.get(), &gamma) < 0)
        throw Error("CVodeGetCurrentGamma failed");
      CondensedSolver& cs = *self->condensed;
      const double dgmax =
          self->opt.delta_gamma_max_lsetup > 0 ? self->opt.delta_gamma_max_lsetup : 0.2;
      if (cs.factorizations() == 0 || std::abs(gamma / cs.gamma() - 1.0) > dgmax)
        if (!cs.use_cached(gamma, 0.5 * dgmax)) cs.factor(gamma);
      // The amg solver stops at CVODE's tolerance on the weighted residual; the direct one
      // ignores both.
      cs.solve(N_VGetArrayPointer(b), N_VGetArrayPointer(x),
               self->weights ? N_VGetArrayPointer(self->weights) : nullptr, tol);
      const double ratio = gamma / cs.gamma();
      if (ratio != 1.0) N_VScale(2.0 / (1.0 + ratio), x, x);
      return SUNLS_SUCCESS;
    } catch (const std::exception& e) {
      self->callback_error = e.what();
      return SUNLS_PACKAGE_FAIL_UNREC;
    }
  }
  // CVODE treats a matrix-embedded solver as iterative: when the solver cannot take scaling vectors
  // it computes the RMS of the error weights (a norm and a fill of the whole state) before every
  // solve to rescale a Krylov tolerance. Taking them skips that work; the direct solve ignores
  // them, the amg solve tests its residual in them (CVODE's weights, valid until the next call).
  static int ls_set_scaling(SUNLinearSolver S, N_Vector, N_Vector s2) {
    static_cast<Impl*>(S->content)->weights = s2;
    return SUNLS_SUCCESS;
  }
  static int ls_free(SUNLinearSolver S) {
    if (!S) return SUNLS_SUCCESS;
    S->content = nullptr;  // owned by Impl
    SUNLinSolFreeEmpty(S);
    return SUNLS_SUCCESS;
  }
  SUNLinearSolver make_condensed_solver() {
    condensed = std::make_unique<CondensedSolver>(sys, opt.condensed);
    SUNLinearSolver S = SUNLinSolNewEmpty(ctx.get());
    if (!S) throw Error("creating the condensed linear solver failed");
    S->content = this;
    S->ops->gettype = &Impl::ls_type;
    S->ops->solve = &Impl::ls_solve;
    S->ops->setscalingvectors = &Impl::ls_set_scaling;
    S->ops->free = &Impl::ls_free;
    return S;
  }

  // Error weights (CVodeWFtolerances): w_i = 1 / (rtol |y_i| + atol_i) for q and v; for the
  // internal states of a chain, |y_i| is replaced by |f| / k_m, the elongation of its free spring.
  // The force is a difference of internal displacements that can be thousands of times larger
  // than it (u_vp and u_i follow u when |k*| << k_m, e.g. a mastic at low frequency), so a
  // relative tolerance on them would leave the force, hence the measured torque, wrong by
  // rtol x k_m / |k*|; weighed this way rtol is a relative tolerance on the contact forces.
  static int ewt(N_Vector yv, N_Vector wv, void* user) {
    auto* self = static_cast<Impl*>(user);
    try {
      const double* y = N_VGetArrayPointer(yv);
      double* w = N_VGetArrayPointer(wv);
      const double* a = self->atol.data();
      const double rtol = self->opt.rtol;
      const DemSystem& sys = self->sys;
      const std::int64_t nd = sys.dof();
      for (std::int64_t i = 0; i < 2 * nd; ++i) w[i] = 1.0 / (rtol * std::abs(y[i]) + a[i]);
      realtype t = 0.0;
      CVodeGetCurrentTime(self->mem.get(), &t);
      const double s = self->input(t);
      const auto& contacts = sys.contacts();
      for (std::size_t ci = 0; ci < contacts.size(); ++ci) {
        const auto& c = contacts[ci];
        const auto& law = sys.laws()[c.law];
        const auto f = sys.contact_force(static_cast<int>(ci), y, s);
        std::int64_t o = 2 * nd + c.z_offset;
        for (int d = 0; d < 3; ++d) {
          const GKChain& chain = d == 0 ? law.normal : law.tangential;
          const double elongation_m = std::abs(f[d]) / chain.k_m();
          for (int j = 0; j < chain.internal_count(); ++j, ++o)
            w[o] = 1.0 / (rtol * elongation_m + a[o]);
        }
        // Slips (frictional contacts) like the tangential chains: relative to |f_t| / k_m,t.
        for (int j = 0; j < law.slip_count(); ++j, ++o)
          w[o] = 1.0 / (rtol * std::abs(f[1 + j]) / law.tangential.k_m() + a[o]);
      }
      return 0;
    } catch (const std::exception& e) {
      self->callback_error = e.what();
      return -1;
    }
  }
  static int jac(realtype t, N_Vector yv, N_Vector, SUNMatrix J, void* user, N_Vector, N_Vector,
                 N_Vector) {
    auto* self = static_cast<Impl*>(user);
    if (!self->sys.is_linear()) {  // friction, memory: re-assembled at y, same pattern
      try {
        self->sys.assemble_jacobian(N_VGetArrayPointer(yv), self->input(t), self->jac_at_y);
      } catch (const std::exception& e) {
        self->callback_error = e.what();
        return -1;
      }
    }
    const CscMatrix& src = self->sys.is_linear() ? self->sys.jacobian() : self->jac_at_y;
    if (SM_NNZ_S(J) < src.nnz()) {
      self->callback_error = "Jacobian storage too small";
      return -1;
    }
    std::copy(src.col_ptr.begin(), src.col_ptr.end(), SM_INDEXPTRS_S(J));
    std::copy(src.row_ind.begin(), src.row_ind.end(), SM_INDEXVALS_S(J));
    std::copy(src.values.begin(), src.values.end(), SM_DATA_S(J));
    return 0;
  }
  static void on_error(int code, const char* module, const char* function, char* msg, void* user) {
    auto* self = static_cast<Impl*>(user);
    self->cvode_message =
        std::string(module) + "." + function + " (" + std::to_string(code) + "): " + msg;
  }

  // The state kind and index with the largest weighted local error estimate.
  std::string worst_component() {
    const std::int64_t n = sys.state_size();
    sundials::Vector w(n, ctx), e(n, ctx);
    if (CVodeGetErrWeights(mem.get(), w.get()) < 0 ||
        CVodeGetEstLocalErrors(mem.get(), e.get()) < 0)
      return "unknown";
    std::int64_t k = 0;
    double best = -1.0;
    for (std::int64_t i = 0; i < n; ++i) {
      const double v = std::abs(w.data()[i] * e.data()[i]);
      if (v > best) {
        best = v;
        k = i;
      }
    }
    const std::int64_t nd = sys.dof();
    std::string kind =
        k < nd ? "displacement q" : (k < 2 * nd ? "velocity v" : "contact internal z");
    return kind + "[" + std::to_string(k < nd ? k : (k < 2 * nd ? k - nd : k - 2 * nd)) +
           "] (weighted error " + format_value(best) + ")";
  }
};

CvodeOptions scales_for_plate_test(const DemSystem& system, double strain, CvodeOptions base) {
  require_positive_finite("strain", strain);
  const SystemLayout& l = system.layout();
  const int particles = l.free_particles + l.fixed_particles + l.plate_particles;
  if (particles < 1) throw Error("scales_for_plate_test: the system has no particles");
  const double r = system.radius_m(), h = system.height_m();
  const double spacing_m = std::cbrt(kPi * r * r * h / particles);
  base.displacement_scale_m = strain * spacing_m;
  base.rotation_scale_rad = strain;
  base.plate_scale = system.options().mode == PlateMode::torsion ? strain * h / r : strain * h;
  base.velocity_scale_m_s = base.displacement_scale_m * system.max_frequency_rad_s();
  base.validate();
  return base;
}

CvodeIntegrator::CvodeIntegrator(const DemSystem& system, PlateInput input,
                                 const CvodeOptions& options)
    : impl_(std::make_unique<Impl>(system, std::move(input), options)) {
  options.validate();
  system.require_memory_for(system.size_estimate().state_bytes, "CVODE's 16 state vectors");
  Impl& m = *impl_;
  const std::int64_t n = system.state_size();
  m.y = sundials::Vector(n, m.ctx);
  m.atol = sundials::Vector(n, m.ctx);
  // CVODE clones its work vectors from y: they all get the compiled vector operations.
  sundials::use_compiled_serial_ops(m.y.get());
  sundials::use_compiled_serial_ops(m.atol.get());
  const std::int64_t nd = system.dof();
  double* a = m.atol.data();
  for (std::int64_t i = 0; i < n; ++i) {
    const double rate_1_s = options.velocity_scale_m_s / options.displacement_scale_m;
    const bool rotation = i < 2 * nd && (i % nd) % 6 >= 3;  // thx, thy, thz or their rates
    double scale = options.displacement_scale_m;
    if (i < nd)
      scale = rotation ? options.rotation_scale_rad : options.displacement_scale_m;
    else if (i < 2 * nd)
      scale = rotation ? options.rotation_scale_rad * rate_1_s : options.velocity_scale_m_s;
    if (system.plate_node() >= 0) {
      const std::int64_t p = system.node_offset(system.plate_node());
      if (i == p) scale = options.plate_scale;
      if (i == nd + p)
        scale = options.plate_scale * options.velocity_scale_m_s / options.displacement_scale_m;
    }
    a[i] = options.rtol * scale * options.atol_ratio;
  }
  if (options.linear_solver == LinearSolver::klu) {
    m.A = sundials::SparseMatrix(n, std::max<std::int64_t>(system.jacobian().nnz(), 1), m.ctx);
    m.ls = sundials::LinearSolver(SUNLinSol_KLU(m.y.get(), m.A.get(), m.ctx.get()));
    // SUNDIALS' KLU wrapper orders with COLAMD by default; on this Jacobian AMD (on A + A^T) gives
    // ~10x less fill: measured on a 21,564-state cubic specimen, L+U 0.83M vs 5.0M nonzeros and a
    // refactorization of 0.025 s vs 1.2 s.
    sundials::check_flag(
        SUNLinSol_KLUSetOrdering(m.ls.get(), options.klu_ordering == KluOrdering::amd ? 0 : 1),
        "SUNLinSol_KLUSetOrdering");
  } else {
    m.ls = sundials::LinearSolver(m.make_condensed_solver());
  }
  m.mem = sundials::CvodeMemory(CV_BDF, m.ctx);
  void* cv = m.mem.get();
  sundials::check_flag(CVodeInit(cv, &Impl::rhs, 0.0, m.y.get()), "CVodeInit");
  sundials::check_flag(CVodeSetUserData(cv, &m), "CVodeSetUserData");
  sundials::check_flag(CVodeSetErrHandlerFn(cv, &Impl::on_error, &m), "CVodeSetErrHandlerFn");
  if (options.force_error_weights)
    sundials::check_flag(CVodeWFtolerances(cv, &Impl::ewt), "CVodeWFtolerances");
  else
    sundials::check_flag(CVodeSVtolerances(cv, options.rtol, m.atol.get()), "CVodeSVtolerances");
  if (options.linear_solver == LinearSolver::klu) {
    sundials::check_flag(CVodeSetLinearSolver(cv, m.ls.get(), m.A.get()), "CVodeSetLinearSolver");
    sundials::check_flag(CVodeSetJacFn(cv, &Impl::jac), "CVodeSetJacFn");
  } else {
    sundials::check_flag(CVodeSetLinearSolver(cv, m.ls.get(), nullptr), "CVodeSetLinearSolver");
  }
  sundials::check_flag(CVodeSetMaxOrd(cv, options.max_order), "CVodeSetMaxOrd");
  sundials::check_flag(
      CVodeSetStabLimDet(cv, options.stability_limit_detection ? SUNTRUE : SUNFALSE),
      "CVodeSetStabLimDet");
  sundials::check_flag(CVodeSetMaxNumSteps(cv, options.max_steps), "CVodeSetMaxNumSteps");
  if (options.max_step_s > 0)
    sundials::check_flag(CVodeSetMaxStep(cv, options.max_step_s), "CVodeSetMaxStep");
  if (options.initial_step_s > 0)
    sundials::check_flag(CVodeSetInitStep(cv, options.initial_step_s), "CVodeSetInitStep");
  if (options.lsetup_frequency > 0)
    sundials::check_flag(CVodeSetLSetupFrequency(cv, options.lsetup_frequency),
                         "CVodeSetLSetupFrequency");
  if (options.linear_tolerance_factor > 0)
    sundials::check_flag(CVodeSetEpsLin(cv, options.linear_tolerance_factor), "CVodeSetEpsLin");
  if (options.delta_gamma_max_lsetup > 0)
    sundials::check_flag(CVodeSetDeltaGammaMaxLSetup(cv, options.delta_gamma_max_lsetup),
                         "CVodeSetDeltaGammaMaxLSetup");
  // The Jacobian is constant: re-evaluating it never improves Newton convergence. (With friction
  // or flow-memory bonds it is not: CVODE's default re-evaluation frequency is kept.)
  if (options.linear_solver == LinearSolver::klu && system.is_linear())
    sundials::check_flag(CVodeSetJacEvalFrequency(cv, 1000000), "CVodeSetJacEvalFrequency");
}

CvodeIntegrator::~CvodeIntegrator() = default;

void CvodeIntegrator::reset(double t0, const std::vector<double>& y0) {
  Impl& m = *impl_;
  if (static_cast<std::int64_t>(y0.size()) != impl_->sys.state_size())
    throw Error("CVODE reset: state has " + std::to_string(y0.size()) + " entries, the system " +
                std::to_string(impl_->sys.state_size()));
  std::copy(y0.begin(), y0.end(), m.y.data());
  sundials::check_flag(CVodeReInit(m.mem.get(), t0, m.y.get()), "CVodeReInit");
  t_ = t0;
}

bool CvodeIntegrator::restart(double t0, const std::vector<double>& y0, PlateInput input) {
  Impl& m = *impl_;
  m.input = std::move(input);
  if (m.condensed) {
    m.factorizations0 = m.condensed->factorizations();
    m.reuses0 = m.condensed->factor_reuses();
    m.linear_iterations0 = m.condensed->amg_summary().iterations;
  }
  m.wall_s = 0.0;
  reset(t0, y0);
  return true;
}

void CvodeIntegrator::advance(double tout, std::vector<double>& y) {
  Impl& m = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  realtype tret = t_;
  const int flag = CVode(m.mem.get(), tout, m.y.get(), &tret, CV_NORMAL);
  m.wall_s += seconds_since(t0);
  if (flag < 0) {
    char* name = CVodeGetReturnFlagName(flag);
    std::string msg = "CVODE failed with " + std::string(name ? name : "?") +
                      " at t = " + format_value(tret) + " s";
    std::free(name);
    if (!m.callback_error.empty())
      msg += ": " + m.callback_error;
    else
      msg += "; largest weighted error in " + m.worst_component();
    if (!m.cvode_message.empty()) msg += " [" + m.cvode_message + "]";
    throw Error(msg);
  }
  t_ = tret;
  y.assign(m.y.data(), m.y.data() + m.sys.state_size());
  for (std::size_t i = 0; i < y.size(); ++i)
    if (!std::isfinite(y[i]))
      throw Error("non-finite state at t = " + format_value(t_) + " s, index " + std::to_string(i));
}

IntegratorSummary CvodeIntegrator::summary() const {
  const Impl& m = *impl_;
  void* cv = m.mem.get();
  IntegratorSummary s;
  s.integrator = "cvode";
  s.linear_solver = m.opt.linear_solver == LinearSolver::klu                 ? "klu"
                    : m.opt.condensed.particle_solver == ParticleSolver::amg ? "amg"
                                                                             : "condensed";
  CVodeGetNumSteps(cv, &s.steps);
  CVodeGetNumRhsEvals(cv, &s.rhs_evals);
  CVodeGetNumJacEvals(cv, &s.jac_evals);
  CVodeGetNumLinSolvSetups(cv, &s.factorizations);
  if (m.condensed) {
    s.factorizations = m.condensed->factorizations() - m.factorizations0;
    s.factor_reuses = m.condensed->factor_reuses() - m.reuses0;
    s.linear_iterations = m.condensed->amg_summary().iterations - m.linear_iterations0;
  }
  CVodeGetNumNonlinSolvIters(cv, &s.newton_iters);
  CVodeGetNumNonlinSolvConvFails(cv, &s.newton_conv_fails);
  CVodeGetNumErrTestFails(cv, &s.error_test_fails);
  CVodeGetLastOrder(cv, &s.last_order);
  realtype h = 0;
  CVodeGetLastStep(cv, &h);
  s.last_step_s = h;
  s.wall_s = m.wall_s;
  return s;
}

}  // namespace vedem
