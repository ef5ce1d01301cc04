// RAII owners for every SUNDIALS handle vedem uses: the context, serial vectors, sparse (CSC)
// matrices, linear solvers and CVODE memory. No SUNDIALS *Destroy / *Free call appears anywhere
// else in vedem. Each owner is movable, not copyable; get() hands the raw handle to SUNDIALS calls.
// check_flag() turns a negative SUNDIALS return flag into a vedem::Error naming the call.
#pragma once

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <memory>
#include <string>

#include "vedem/core/error.hpp"

namespace vedem::sundials {

inline void check_flag(int flag, const char* call) {
  if (flag < 0)
    throw Error(std::string(call) + " failed with SUNDIALS flag " + std::to_string(flag));
}

class Context {
 public:
  Context() { check_flag(SUNContext_Create(nullptr, &ctx_), "SUNContext_Create"); }
  ~Context() {
    if (ctx_) SUNContext_Free(&ctx_);
  }
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  Context(Context&& o) noexcept : ctx_(o.ctx_) { o.ctx_ = nullptr; }
  SUNContext get() const { return ctx_; }

 private:
  SUNContext ctx_ = nullptr;
};

namespace detail {
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix A) const { SUNMatDestroy(A); }
};
struct LinearSolverDeleter {
  void operator()(SUNLinearSolver S) const { SUNLinSolFree(S); }
};
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
}  // namespace detail

// A serial N_Vector of length n, zero-initialised.
class Vector {
 public:
  Vector() = default;
  Vector(sunindextype n, const Context& ctx) : v_(N_VNew_Serial(n, ctx.get())) {
    if (!v_) throw Error("N_VNew_Serial failed for length " + std::to_string(n));
    N_VConst(0.0, v_.get());
  }
  N_Vector get() const { return v_.get(); }
  realtype* data() const { return N_VGetArrayPointer(v_.get()); }
  sunindextype size() const { return N_VGetLength(v_.get()); }

 private:
  std::unique_ptr<std::remove_pointer_t<N_Vector>, detail::VectorDeleter> v_;
};

// A compressed-sparse-column SUNMatrix n x n with room for nnz entries.
class SparseMatrix {
 public:
  SparseMatrix() = default;
  SparseMatrix(sunindextype n, sunindextype nnz, const Context& ctx)
      : A_(SUNSparseMatrix(n, n, nnz, CSC_MAT, ctx.get())) {
    if (!A_)
      throw Error("SUNSparseMatrix failed for n = " + std::to_string(n) +
                  ", nnz = " + std::to_string(nnz));
  }
  SUNMatrix get() const { return A_.get(); }

 private:
  std::unique_ptr<std::remove_pointer_t<SUNMatrix>, detail::MatrixDeleter> A_;
};

// Takes ownership of a linear solver made by a SUNLinSol_* constructor (or vedem's own).
class LinearSolver {
 public:
  LinearSolver() = default;
  explicit LinearSolver(SUNLinearSolver S) : S_(S) {
    if (!S_) throw Error("creating a SUNDIALS linear solver failed");
  }
  SUNLinearSolver get() const { return S_.get(); }

 private:
  std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, detail::LinearSolverDeleter> S_;
};

// CVODE memory for a BDF (or Adams) integrator.
class CvodeMemory {
 public:
  CvodeMemory() = default;
  CvodeMemory(int lmm, const Context& ctx) : mem_(CVodeCreate(lmm, ctx.get())) {
    if (!mem_) throw Error("CVodeCreate failed");
  }
  void* get() const { return mem_.get(); }

 private:
  std::unique_ptr<void, detail::CvodeDeleter> mem_;
};

}  // namespace vedem::sundials
