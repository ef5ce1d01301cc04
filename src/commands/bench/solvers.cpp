// The solvers section of `vedem bench` (commands/bench.hpp): the Newton matrix I - gamma J at one
// gamma, by KLU on the full Jacobian and by KLU and CHOLMOD on the condensed matrix S that the
// library's condensed solver assembles (integrate/condensed_solver.hpp). Every SuiteSparse handle
// is owned by an RAII owner (integrate/suitesparse_handles.hpp).
#include <cstdint>
#include <vector>

#include "commands/bench/context.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/integrate/condensed_solver.hpp"
#include "vedem/integrate/suitesparse_handles.hpp"

namespace vedem::bench {

namespace {

namespace ss = suitesparse;

// KLU (64-bit) on a CSC matrix: analyse, factor, refactor, one solve; ordering 0 = AMD,
// 1 = COLAMD.
json klu_run(std::int64_t n, const std::int64_t* Ap, const std::int64_t* Ai, const double* Ax,
             int ordering) {
  ss::KluCommon c;
  c->ordering = ordering;
  json j;
  j["ordering"] = ordering == 0 ? "AMD" : "COLAMD";
  auto t0 = Clock::now();
  const ss::KluSymbolic sym(n, Ap, Ai, c, "bench");
  j["analyse_s"] = seconds_since(t0);
  t0 = Clock::now();
  const ss::KluNumeric num(Ap, Ai, Ax, sym, c, "bench");
  j["factor_s"] = seconds_since(t0);
  j["factor_nonzeros"] = static_cast<double>(num.get()->lnz + num.get()->unz);
  t0 = Clock::now();
  klu_l_refactor(const_cast<std::int64_t*>(Ap), const_cast<std::int64_t*>(Ai),
                 const_cast<double*>(Ax), sym.get(), num.get(), c.get());
  j["refactor_s"] = seconds_since(t0);
  std::vector<double> b(n, 1.0);
  t0 = Clock::now();
  klu_l_solve(sym.get(), num.get(), n, 1, b.data(), c.get());
  j["solve_s"] = seconds_since(t0);
  j["load_1min"] = load1();
  return j;
}

std::string cholmod_ordering_name(int ordering) {
  return ordering == CHOLMOD_AMD     ? "AMD"
         : ordering == CHOLMOD_METIS ? "METIS"
                                     : std::to_string(ordering);
}

// CHOLMOD supernodal Cholesky of S given by its lower triangle, with one ordering (-1: CHOLMOD's
// default strategy, AMD then METIS if AMD fills much).
json cholmod_run(const CscMatrix& S_lower, int ordering) {
  ss::CholmodCommon cm;
  cm->print = 0;
  if (ordering >= 0) {
    cm->nmethods = 1;
    cm->method[0].ordering = ordering;
  }
  cm->supernodal = CHOLMOD_SUPERNODAL;
  cholmod_sparse A{};  // a view of S_lower (CHOLMOD does not write to it)
  A.nrow = A.ncol = static_cast<std::size_t>(S_lower.rows);
  A.nzmax = static_cast<std::size_t>(S_lower.nnz());
  A.p = const_cast<std::int64_t*>(S_lower.col_ptr.data());
  A.i = const_cast<std::int64_t*>(S_lower.row_ind.data());
  A.x = const_cast<double*>(S_lower.values.data());
  A.stype = -1;
  A.itype = CHOLMOD_LONG;
  A.xtype = CHOLMOD_REAL;
  A.dtype = CHOLMOD_DOUBLE;
  A.sorted = 1;
  A.packed = 1;
  json j;
  j["ordering"] = ordering == CHOLMOD_AMD     ? "AMD"
                  : ordering == CHOLMOD_METIS ? "METIS (nested dissection)"
                                              : "default";
  auto t0 = Clock::now();
  const ss::CholmodFactor L(cholmod_l_analyze(&A, cm.get()), cm);
  if (!L.get())
    throw Error("bench: CHOLMOD analysis failed (status " + std::to_string(cm->status) + ")");
  j["analyse_s"] = seconds_since(t0);
  t0 = Clock::now();
  cholmod_l_factorize(&A, L.get(), cm.get());
  j["factor_s"] = seconds_since(t0);
  if (cm->status != CHOLMOD_OK)
    throw Error("bench: CHOLMOD factorization failed (status " + std::to_string(cm->status) + ")");
  j["factor_nonzeros"] = cm->lnz;
  j["factor_flops"] = cm->fl;
  j["ordering_used"] = cholmod_ordering_name(cm->method[cm->selected].ordering);
  const ss::CholmodDense b(cholmod_l_ones(S_lower.rows, 1, CHOLMOD_REAL, cm.get()), cm);
  t0 = Clock::now();
  const ss::CholmodDense x(cholmod_l_solve(CHOLMOD_A, L.get(), b.get(), cm.get()), cm);
  j["solve_s"] = seconds_since(t0);
  j["load_1min"] = load1();
  return j;
}

// The full symmetric matrix (both triangles, sorted row indices) of a lower triangle.
CscMatrix symmetric_full(const CscMatrix& L) {
  const std::int64_t n = L.cols;
  std::vector<std::int64_t> count(static_cast<std::size_t>(n), 0);
  for (std::int64_t c = 0; c < n; ++c)
    for (std::int64_t k = L.col_ptr[c]; k < L.col_ptr[c + 1]; ++k) {
      ++count[c];
      if (L.row_ind[k] != c) ++count[L.row_ind[k]];  // the mirror (c, r) lies in column r
    }
  CscMatrix F;
  F.rows = F.cols = n;
  F.col_ptr.assign(static_cast<std::size_t>(n) + 1, 0);
  for (std::int64_t c = 0; c < n; ++c) F.col_ptr[c + 1] = F.col_ptr[c] + count[c];
  F.row_ind.resize(static_cast<std::size_t>(F.col_ptr[n]));
  F.values.resize(F.row_ind.size());
  std::vector<std::int64_t> next(F.col_ptr.begin(), F.col_ptr.end() - 1);
  // Column by column in increasing c: the mirrored entries of row c (from columns c' < c, with
  // row indices c' < c) arrive first and in order, then column c's own (rows >= c): sorted.
  for (std::int64_t c = 0; c < n; ++c)
    for (std::int64_t k = L.col_ptr[c]; k < L.col_ptr[c + 1]; ++k) {
      const std::int64_t r = L.row_ind[k];
      F.row_ind[next[c]] = r;
      F.values[next[c]++] = L.values[k];
      if (r != c) {
        F.row_ind[next[r]] = c;
        F.values[next[r]++] = L.values[k];
      }
    }
  return F;
}

}  // namespace

json section_solvers(Context& c) {
  json s;
  const double gamma = 1e-3;
  s["gamma_s"] = gamma;
  s["blas_libraries"] = linked_blas();
  // Full Newton matrix I - gamma J.
  const CscMatrix& J = c.sys->jacobian();
  std::vector<double> Nx(J.values.size());
  for (std::int64_t col = 0; col < J.cols; ++col)
    for (auto k = J.col_ptr[col]; k < J.col_ptr[col + 1]; ++k)
      Nx[k] = (J.row_ind[k] == col ? 1.0 : 0.0) - gamma * J.values[k];
  s["full"] = {{"size", J.rows}, {"nonzeros", J.nnz()}};
  reset_peak_rss();
  json kf = klu_run(J.rows, J.col_ptr.data(), J.row_ind.data(), Nx.data(), 0);
  kf["peak_rss_bytes"] = peak_rss_bytes();
  c.klu_full_factor_s = kf["factor_s"];
  s["full"]["klu"] = json::array({kf});
  s["full"]["klu_colamd"] =
      "not run: COLAMD filled 6x more than AMD on this graph (docs/DESIGN.md section 2.4), "
      "beyond this machine's memory at the seed 002 size";
  c.say("  solvers: KLU (AMD) on the full Newton matrix (" + std::to_string(J.rows) +
        " states): factor " + fmt("%.2f", kf["factor_s"].get<double>()) + " s, fill " +
        fmt("%.3g", kf["factor_nonzeros"].get<double>()) + load_tag());
  Nx.clear();
  Nx.shrink_to_fit();
  // Condensed S, as the condensed solver assembles it (its lower triangle; both for KLU).
  CscMatrix S_lower;
  {
    CondensedSolver cs(*c.sys);
    cs.factor(gamma);
    S_lower = cs.condensed_lower();
  }
  const CscMatrix S = symmetric_full(S_lower);
  s["condensed"] = {{"size", S.rows}, {"nonzeros", S.nnz()}};
  json runs = json::array();
  for (int ord : {0, 1}) {
    json r = klu_run(S.rows, S.col_ptr.data(), S.row_ind.data(), S.values.data(), ord);
    r["solver"] = "KLU";
    c.say("  solvers: KLU (" + r["ordering"].get<std::string>() + ") on S: factor " +
          fmt("%.2f", r["factor_s"].get<double>()) + " s, fill " +
          fmt("%.3g", r["factor_nonzeros"].get<double>()) + load_tag());
    runs.push_back(r);
  }
  for (int ord : {CHOLMOD_AMD, CHOLMOD_METIS, -1}) {
    json r = cholmod_run(S_lower, ord);
    r["solver"] = "CHOLMOD supernodal";
    if (ord == -1) c.cholmod_factor_s = r["factor_s"];
    c.say("  solvers: CHOLMOD (" + r["ordering"].get<std::string>() + ") on S: factor " +
          fmt("%.3f", r["factor_s"].get<double>()) + " s, fill " +
          fmt("%.3g", r["factor_nonzeros"].get<double>()) + load_tag());
    runs.push_back(r);
  }
  s["condensed"]["runs"] = runs;
  s["note"] =
      "factor nonzeros: L + U for KLU, L for CHOLMOD (lower triangle of S stored); S holds both "
      "triangles for KLU; S is the condensed solver's own assembly (integrate/condensed_solver); "
      "the CVODE condensed solver uses CHOLMOD's default strategy";
  return s;
}

}  // namespace vedem::bench
