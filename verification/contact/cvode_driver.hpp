// A small CVODE driver for the contact verification cases: BDF, Newton, the analytic Jacobian
// handed to KLU as a full n x n CSC matrix (n is the few tens of states of one contact), vector
// absolute tolerances, stability limit detection on. All SUNDIALS handles go through
// vedem/integrate/sundials_handles.hpp; exceptions never cross a CVODE callback (a throwing
// callback returns -1, CVODE stops, and advance() rethrows).
#pragma once

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <sunlinsol/sunlinsol_klu.h>

#include <exception>
#include <functional>
#include <string>
#include <vector>

#include "vedem/integrate/sundials_handles.hpp"

namespace vedem::verification {

struct OdeProblem {
  int n = 0;
  std::function<void(double t, const double* y, double* ydot)> rhs;
  std::function<void(double t, const double* y, double* J)> jacobian;  // dense, row-major n x n
};

struct CvodeCounters {
  long steps = 0, rhs_evals = 0, jac_evals = 0, lin_setups = 0, newton_iters = 0, newton_fails = 0,
       error_test_fails = 0;
  std::string line() const {
    return "steps " + std::to_string(steps) + ", rhs " + std::to_string(rhs_evals) + ", jac " +
           std::to_string(jac_evals) + ", factorizations " + std::to_string(lin_setups) +
           ", newton " + std::to_string(newton_iters) + " (" + std::to_string(newton_fails) +
           " conv. fails), err. test fails " + std::to_string(error_test_fails);
  }
};

class CvodeRun {
 public:
  CvodeRun(const OdeProblem& p, const std::vector<double>& y0, double t0, double rtol,
           const std::vector<double>& abstol)
      : p_(p),
        y_(p.n, ctx_),
        atol_(p.n, ctx_),
        A_(p.n, static_cast<sunindextype>(p.n) * p.n, ctx_),
        LS_(SUNLinSol_KLU(y_.get(), A_.get(), ctx_.get())),
        mem_(CV_BDF, ctx_) {
    for (int i = 0; i < p.n; ++i) {
      y_.data()[i] = y0[i];
      atol_.data()[i] = abstol[i];
    }
    dense_.resize(static_cast<std::size_t>(p.n) * p.n);
    using sundials::check_flag;
    check_flag(CVodeInit(mem_.get(), &CvodeRun::rhs_cb, t0, y_.get()), "CVodeInit");
    check_flag(CVodeSetUserData(mem_.get(), this), "CVodeSetUserData");
    check_flag(CVodeSVtolerances(mem_.get(), rtol, atol_.get()), "CVodeSVtolerances");
    check_flag(CVodeSetLinearSolver(mem_.get(), LS_.get(), A_.get()), "CVodeSetLinearSolver");
    check_flag(CVodeSetJacFn(mem_.get(), &CvodeRun::jac_cb), "CVodeSetJacFn");
    check_flag(CVodeSetStabLimDet(mem_.get(), SUNTRUE), "CVodeSetStabLimDet");
    check_flag(CVodeSetMaxNumSteps(mem_.get(), 1000000), "CVodeSetMaxNumSteps");
  }

  // Integrate to tout (CVODE's interpolated output, CV_NORMAL); returns the state there.
  const double* advance(double tout) {
    double t = 0.0;
    const int flag = CVode(mem_.get(), tout, y_.get(), &t, CV_NORMAL);
    if (error_) std::rethrow_exception(error_);
    sundials::check_flag(flag, "CVode");
    return y_.data();
  }

  CvodeCounters counters() const {
    CvodeCounters c;
    void* m = mem_.get();
    CVodeGetNumSteps(m, &c.steps);
    CVodeGetNumRhsEvals(m, &c.rhs_evals);
    CVodeGetNumJacEvals(m, &c.jac_evals);
    CVodeGetNumLinSolvSetups(m, &c.lin_setups);
    CVodeGetNumNonlinSolvIters(m, &c.newton_iters);
    CVodeGetNumNonlinSolvConvFails(m, &c.newton_fails);
    CVodeGetNumErrTestFails(m, &c.error_test_fails);
    return c;
  }

 private:
  static int rhs_cb(realtype t, N_Vector y, N_Vector ydot, void* user) {
    auto* self = static_cast<CvodeRun*>(user);
    try {
      self->p_.rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
      return 0;
    } catch (...) {
      self->error_ = std::current_exception();
      return -1;
    }
  }
  static int jac_cb(realtype t, N_Vector y, N_Vector, SUNMatrix J, void* user, N_Vector, N_Vector,
                    N_Vector) {
    auto* self = static_cast<CvodeRun*>(user);
    try {
      const int n = self->p_.n;
      self->p_.jacobian(t, N_VGetArrayPointer(y), self->dense_.data());
      sunindextype* colptr = SUNSparseMatrix_IndexPointers(J);
      sunindextype* rows = SUNSparseMatrix_IndexValues(J);
      realtype* data = SUNSparseMatrix_Data(J);
      for (int j = 0; j < n; ++j) {  // full pattern, so the diagonal is always present
        colptr[j] = static_cast<sunindextype>(j) * n;
        for (int i = 0; i < n; ++i) {
          rows[static_cast<std::size_t>(j) * n + i] = i;
          data[static_cast<std::size_t>(j) * n + i] =
              self->dense_[static_cast<std::size_t>(i) * n + j];
        }
      }
      colptr[n] = static_cast<sunindextype>(n) * n;
      return 0;
    } catch (...) {
      self->error_ = std::current_exception();
      return -1;
    }
  }

  OdeProblem p_;
  // Declaration order = construction order; destruction runs backwards, CVODE memory first.
  sundials::Context ctx_;
  sundials::Vector y_, atol_;
  sundials::SparseMatrix A_;
  sundials::LinearSolver LS_;
  sundials::CvodeMemory mem_;
  std::vector<double> dense_;
  std::exception_ptr error_;
};

}  // namespace vedem::verification
