// RAII owners for the SuiteSparse handles vedem uses directly (64-bit index versions): KLU's
// symbolic and numeric factorizations, and CHOLMOD's common block, factors and dense vectors.
// Each owner frees its handle when it goes out of scope, also when an exception leaves it; the
// common blocks are neither copyable nor movable (the handles made with one keep its address).
// Factors and vectors are movable, not copyable; get() hands the raw handle to SuiteSparse calls.
// (CondensedSolver keeps its own CHOLMOD state in an owner of the same kind.)
#pragma once

#include <cholmod.h>
#include <klu.h>

#include <string>
#include <utility>

#include "vedem/core/error.hpp"

namespace vedem::suitesparse {

// klu_l_common with klu_l_defaults applied (KLU allocates nothing in it: nothing to free).
class KluCommon {
 public:
  KluCommon() { klu_l_defaults(&c_); }
  KluCommon(const KluCommon&) = delete;
  KluCommon& operator=(const KluCommon&) = delete;
  klu_l_common* get() { return &c_; }
  klu_l_common* operator->() { return &c_; }

 private:
  klu_l_common c_{};
};

// klu_l_analyze of a CSC pattern; throws vedem::Error naming `what` and KLU's status on failure.
class KluSymbolic {
 public:
  KluSymbolic(std::int64_t n, const std::int64_t* Ap, const std::int64_t* Ai, KluCommon& common,
              const std::string& what)
      : common_(&common),
        s_(klu_l_analyze(n, const_cast<std::int64_t*>(Ap), const_cast<std::int64_t*>(Ai),
                         common.get())) {
    if (!s_)
      throw Error(what + ": KLU analysis failed (status " + std::to_string(common->status) + ")");
  }
  ~KluSymbolic() {
    if (s_) klu_l_free_symbolic(&s_, common_->get());
  }
  KluSymbolic(const KluSymbolic&) = delete;
  KluSymbolic& operator=(const KluSymbolic&) = delete;
  klu_l_symbolic* get() const { return s_; }

 private:
  KluCommon* common_;
  klu_l_symbolic* s_ = nullptr;
};

// klu_l_factor of a CSC matrix with a symbolic analysis; throws vedem::Error on failure.
class KluNumeric {
 public:
  KluNumeric(const std::int64_t* Ap, const std::int64_t* Ai, const double* Ax,
             const KluSymbolic& symbolic, KluCommon& common, const std::string& what)
      : common_(&common),
        n_(klu_l_factor(const_cast<std::int64_t*>(Ap), const_cast<std::int64_t*>(Ai),
                        const_cast<double*>(Ax), symbolic.get(), common.get())) {
    if (!n_)
      throw Error(what + ": KLU factorization failed (status " + std::to_string(common->status) +
                  ")");
  }
  ~KluNumeric() {
    if (n_) klu_l_free_numeric(&n_, common_->get());
  }
  KluNumeric(const KluNumeric&) = delete;
  KluNumeric& operator=(const KluNumeric&) = delete;
  klu_l_numeric* get() const { return n_; }

 private:
  KluCommon* common_;
  klu_l_numeric* n_ = nullptr;
};

// cholmod_common between cholmod_l_start and cholmod_l_finish.
class CholmodCommon {
 public:
  CholmodCommon() { cholmod_l_start(&c_); }
  ~CholmodCommon() { cholmod_l_finish(&c_); }
  CholmodCommon(const CholmodCommon&) = delete;
  CholmodCommon& operator=(const CholmodCommon&) = delete;
  cholmod_common* get() { return &c_; }
  cholmod_common* operator->() { return &c_; }

 private:
  cholmod_common c_{};
};

// Takes ownership of a cholmod_factor (from cholmod_l_analyze; nullptr is allowed).
class CholmodFactor {
 public:
  CholmodFactor(cholmod_factor* L, CholmodCommon& common) : common_(&common), L_(L) {}
  ~CholmodFactor() {
    if (L_) cholmod_l_free_factor(&L_, common_->get());
  }
  CholmodFactor(CholmodFactor&& o) noexcept
      : common_(o.common_), L_(std::exchange(o.L_, nullptr)) {}
  CholmodFactor(const CholmodFactor&) = delete;
  CholmodFactor& operator=(const CholmodFactor&) = delete;
  cholmod_factor* get() const { return L_; }
  cholmod_factor* operator->() const { return L_; }

 private:
  CholmodCommon* common_;
  cholmod_factor* L_ = nullptr;
};

// Takes ownership of a cholmod_dense (from cholmod_l_ones, cholmod_l_solve, ...; nullptr allowed).
class CholmodDense {
 public:
  CholmodDense(cholmod_dense* X, CholmodCommon& common) : common_(&common), X_(X) {}
  ~CholmodDense() {
    if (X_) cholmod_l_free_dense(&X_, common_->get());
  }
  CholmodDense(CholmodDense&& o) noexcept : common_(o.common_), X_(std::exchange(o.X_, nullptr)) {}
  CholmodDense(const CholmodDense&) = delete;
  CholmodDense& operator=(const CholmodDense&) = delete;
  cholmod_dense* get() const { return X_; }

 private:
  CholmodCommon* common_;
  cholmod_dense* X_ = nullptr;
};

}  // namespace vedem::suitesparse
