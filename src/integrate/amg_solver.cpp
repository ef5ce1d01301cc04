#include "vedem/integrate/amg_solver.hpp"

#include <petscksp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <mutex>
#include <string>
#include <type_traits>

#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/timing.hpp"

// In the sanitizer build, what Open MPI allocates in MPI_Init (called by PetscInitialize) and keeps
// past MPI_Finalize (its component registry, hwloc topology, parameter strings; ~120 kB in 3,300
// blocks, from dlopen'ed components whose frames LeakSanitizer cannot name) is not reported as a
// leak: allocations made between __lsan_disable() and __lsan_enable() in this thread are ignored.
// Everything vedem allocates elsewhere, PETSc's objects included, is still checked.
#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#define VEDEM_LSAN_IGNORE_BEGIN() __lsan_disable()
#define VEDEM_LSAN_IGNORE_END() __lsan_enable()
#else
#define VEDEM_LSAN_IGNORE_BEGIN()
#define VEDEM_LSAN_IGNORE_END()
#endif

namespace vedem {

namespace {

std::mutex& petsc_lock() {
  static std::mutex m;
  return m;
}

void check(PetscErrorCode e, const char* what) {
  if (e == 0) return;
  const char* text = nullptr;
  PetscErrorMessage(e, &text, nullptr);
  throw Error(std::string("AMG solver: PETSc ") + what + " failed (" +
              (text ? text : "error " + std::to_string(static_cast<int>(e))) + ")");
}

void finalize_petsc() {
  PetscBool done = PETSC_FALSE;
  PetscFinalized(&done);
  VEDEM_LSAN_IGNORE_BEGIN();
  if (!done) PetscFinalize();
  VEDEM_LSAN_IGNORE_END();
}

// PETSc once per process, without its signal handlers (they would take over the sanitizers' and
// the program's own) and with errors returned to us instead of printed.
void initialize_petsc() {
  static std::once_flag once;
  std::call_once(once, [] {
    PetscBool started = PETSC_FALSE;
    PetscInitialized(&started);
    if (started) return;
    static char name[] = "vedem", no_signals[] = "-no_signal_handler";
    static char* args[] = {name, no_signals, nullptr};
    int argc = 2;
    char** argv = args;
    VEDEM_LSAN_IGNORE_BEGIN();
    const PetscErrorCode e = PetscInitialize(&argc, &argv, nullptr, nullptr);
    VEDEM_LSAN_IGNORE_END();
    check(e, "initialization");
    check(PetscPushErrorHandler(PetscReturnErrorHandler, nullptr), "error handler");
    std::atexit(&finalize_petsc);
  });
}

PetscInt to_petsc(std::int64_t v, const char* what) {
  if (v > std::numeric_limits<PetscInt>::max())
    throw Error(std::string("AMG solver: ") + what + " = " + std::to_string(v) +
                " exceeds PETSc's 32-bit index range");
  return static_cast<PetscInt>(v);
}

// D (n positive entries) and the near null space (mode_count vectors of n entries).
void check_scale_and_modes(std::int64_t n, const std::vector<double>& scale,
                           const std::vector<double>& modes, int mode_count) {
  if (static_cast<std::int64_t>(scale.size()) != n)
    throw Error("AMG solver: " + std::to_string(scale.size()) + " scale entries for " +
                std::to_string(n) + " unknowns");
  for (double s : scale)
    if (!(s > 0.0 && std::isfinite(s))) throw Error("AMG solver: scale entries must be positive");
  if (mode_count < 0 || modes.size() != static_cast<std::size_t>(mode_count) * n)
    throw Error("AMG solver: modes must hold mode_count x unknowns entries");
}

}  // namespace

void AmgOptions::validate() const {
  if (!(rtol > 0.0 && rtol < 1.0))
    throw Error("amg rtol = " + format_value(rtol) + " must be in (0, 1)");
  if (max_iterations < 1)
    throw Error("amg max_iterations = " + std::to_string(max_iterations) + " must be >= 1");
}

const char* amg_preconditioner_name(AmgPreconditioner p) {
  return p == AmgPreconditioner::gamg ? "gamg" : "boomeramg";
}

struct AmgSolver::Impl {
  std::int64_t n = 0;     // unknowns of S
  PetscInt n_pad = 0;     // rows of the PETSc matrix (n padded to a multiple of the block)
  std::vector<double> d;  // D, n entries
  // Where every lower-triangle entry of S lands in the values of the full CSR matrix D S D (the
  // symmetric, padded pattern PETSc holds): `upper_at` is -1 on the diagonal. The lower pattern's
  // columns and rows, for the scaling (32-bit rows: 4 bytes a nonzero).
  std::vector<PetscInt> lower_at, upper_at;
  std::vector<std::int64_t> lower_colptr;
  std::vector<PetscInt> lower_rows;
  Mat A = nullptr;
  KSP ksp = nullptr;
  Vec b = nullptr, x = nullptr;
  AmgSummary summary;
  bool needs_setup = true;    // the next solve builds (or refreshes) the hierarchy
  bool from_pattern = false;  // built from a full pattern: values by assign(), no lower maps

  ~Impl() {
    std::lock_guard<std::mutex> g(petsc_lock());
    if (ksp) KSPDestroy(&ksp);
    if (A) MatDestroy(&A);
    if (b) VecDestroy(&b);
    if (x) VecDestroy(&x);
  }

  // b = D r (padded rows 0), and out = D x: the scaled system's right-hand side and solution.
  void load(const double* r) {
    PetscScalar* bb = nullptr;
    check(VecGetArray(b, &bb), "VecGetArray");
    for (std::int64_t i = 0; i < n; ++i) bb[i] = d[static_cast<std::size_t>(i)] * r[i];
    for (std::int64_t i = n; i < n_pad; ++i) bb[i] = 0.0;
    check(VecRestoreArray(b, &bb), "VecRestoreArray");
  }
  void store(double* out) const {
    const PetscScalar* xx = nullptr;
    check(VecGetArrayRead(x, &xx), "VecGetArrayRead");
    for (std::int64_t i = 0; i < n; ++i) out[i] = d[static_cast<std::size_t>(i)] * xx[i];
    check(VecRestoreArrayRead(x, &xx), "VecRestoreArrayRead");
  }

  void create(std::vector<PetscInt>& row_ptr, std::vector<PetscInt>& col,
              const std::vector<PetscInt>& pad_at, int block_size, const std::vector<double>& modes,
              int mode_count, const std::vector<double>* lower_values, const AmgOptions& options);
  void fill(const std::vector<double>& lower) {
    PetscScalar* v = nullptr;
    check(MatSeqAIJGetArray(A, &v), "MatSeqAIJGetArray");
    for (std::int64_t c = 0; c < n; ++c) {
      const double dc = d[static_cast<std::size_t>(c)];
      for (std::int64_t k = lower_colptr[static_cast<std::size_t>(c)];
           k < lower_colptr[static_cast<std::size_t>(c) + 1]; ++k) {
        const auto ks = static_cast<std::size_t>(k);
        const double s = d[static_cast<std::size_t>(lower_rows[ks])] * lower[ks] * dc;
        v[lower_at[ks]] = s;
        if (upper_at[ks] >= 0) v[upper_at[ks]] = s;
      }
    }
    check(MatSeqAIJRestoreArray(A, &v), "MatSeqAIJRestoreArray");
  }
};

AmgSolver::AmgSolver(const CscMatrix& lower, int block_size, std::vector<double> scale,
                     const std::vector<double>& modes, int mode_count, const AmgOptions& options)
    : impl_(std::make_unique<Impl>()), options_(options) {
  options.validate();
  Impl& m = *impl_;
  m.n = lower.rows;
  if (lower.rows != lower.cols || lower.rows < 1)
    throw Error("AMG solver: S must be square and non-empty, is " + std::to_string(lower.rows) +
                " x " + std::to_string(lower.cols));
  if (block_size < 1) throw Error("AMG solver: block_size must be >= 1");
  check_scale_and_modes(m.n, scale, modes, mode_count);
  m.d = std::move(scale);
  const std::int64_t bs = block_size;
  const std::int64_t n_pad = (m.n + bs - 1) / bs * bs;
  m.n_pad = to_petsc(n_pad, "rows");
  // The full pattern from the lower triangle: row i gets (i, c) for every lower entry (i, c) of
  // column c < i first (columns visited in order), then column i's own entries (i, r), r >= i.
  const std::int64_t nnz = lower.nnz();
  std::vector<std::int64_t> count(static_cast<std::size_t>(n_pad), 0);
  for (std::int64_t c = 0; c < m.n; ++c)
    for (std::int64_t k = lower.col_ptr[c]; k < lower.col_ptr[c + 1]; ++k) {
      const std::int64_t r = lower.row_ind[k];
      if (r < c || r >= m.n) throw Error("AMG solver: S is not a sorted lower triangle");
      ++count[static_cast<std::size_t>(r)];
      if (r != c) ++count[static_cast<std::size_t>(c)];
    }
  for (std::int64_t i = m.n; i < n_pad; ++i) count[static_cast<std::size_t>(i)] = 1;
  // The full pattern (PETSc copies it; ours is freed once the matrix exists).
  std::vector<PetscInt> row_ptr(static_cast<std::size_t>(n_pad) + 1, 0);
  for (std::int64_t i = 0; i < n_pad; ++i)
    row_ptr[static_cast<std::size_t>(i) + 1] = to_petsc(
        row_ptr[static_cast<std::size_t>(i)] + count[static_cast<std::size_t>(i)], "nonzeros");
  count = {};
  std::vector<PetscInt> col(static_cast<std::size_t>(row_ptr.back()), 0);
  std::vector<PetscInt> next(row_ptr.begin(), row_ptr.end() - 1);
  m.lower_at.resize(static_cast<std::size_t>(nnz));
  m.upper_at.resize(static_cast<std::size_t>(nnz));
  m.lower_rows.resize(static_cast<std::size_t>(nnz));
  m.lower_colptr.assign(lower.col_ptr.begin(), lower.col_ptr.end());
  for (std::int64_t c = 0; c < m.n; ++c)
    for (std::int64_t k = lower.col_ptr[c]; k < lower.col_ptr[c + 1]; ++k) {
      const std::int64_t r = lower.row_ind[k];
      const auto ks = static_cast<std::size_t>(k);
      m.lower_rows[ks] = static_cast<PetscInt>(r);
      // (r, c) in row r, and (c, r) in row c for r > c.
      PetscInt& pr = next[static_cast<std::size_t>(r)];
      col[static_cast<std::size_t>(pr)] = static_cast<PetscInt>(c);
      m.lower_at[ks] = pr++;
      if (r != c) {
        PetscInt& pc = next[static_cast<std::size_t>(c)];
        col[static_cast<std::size_t>(pc)] = static_cast<PetscInt>(r);
        m.upper_at[ks] = pc++;
      } else {
        m.upper_at[ks] = -1;
      }
    }
  std::vector<PetscInt> pad_at;  // the padded rows' diagonal entries
  for (std::int64_t i = m.n; i < n_pad; ++i) {
    PetscInt& p = next[static_cast<std::size_t>(i)];
    col[static_cast<std::size_t>(p)] = static_cast<PetscInt>(i);
    pad_at.push_back(p++);
  }
  next = {};
  // Rows sorted: the lower entries of row r from columns c < r arrive in column order, then the
  // row's own column r onwards in row order; assert it (PETSc's CSR preallocation needs it).
  for (std::int64_t i = 0; i < n_pad; ++i)
    for (PetscInt p = row_ptr[static_cast<std::size_t>(i)] + 1;
         p < row_ptr[static_cast<std::size_t>(i) + 1]; ++p)
      if (col[static_cast<std::size_t>(p)] <= col[static_cast<std::size_t>(p) - 1])
        throw Error("AMG solver: internal error, unsorted row " + std::to_string(i));
  m.create(row_ptr, col, pad_at, block_size, modes, mode_count, &lower.values, options);
}

// The PETSc matrix on the full pattern (row_ptr, col: released once PETSc holds its copy), its
// values (the lower triangle's, or zero for assign()), the padded rows' unit diagonal, the near
// null space and the Krylov solver with its multigrid.
void AmgSolver::Impl::create(std::vector<PetscInt>& row_ptr, std::vector<PetscInt>& col,
                             const std::vector<PetscInt>& pad_at, int block_size,
                             const std::vector<double>& modes, int mode_count,
                             const std::vector<double>* lower_values, const AmgOptions& options) {
  Impl& m = *this;
  // Near null space in the scaled unknowns x~ = D^-1 x, orthonormalized (modified Gram-Schmidt;
  // a mode that is dependent on the earlier ones to 1e-10 is dropped).
  std::vector<std::vector<double>> basis;
  for (int k = 0; k < mode_count; ++k) {
    std::vector<double> v(static_cast<std::size_t>(n_pad), 0.0);
    for (std::int64_t i = 0; i < m.n; ++i)
      v[static_cast<std::size_t>(i)] =
          modes[static_cast<std::size_t>(k) * m.n + i] / m.d[static_cast<std::size_t>(i)];
    double norm0 = 0.0;
    for (double e : v) norm0 += e * e;
    norm0 = std::sqrt(norm0);
    for (const auto& q : basis) {
      double dot = 0.0;
      for (std::size_t i = 0; i < v.size(); ++i) dot += q[i] * v[i];
      for (std::size_t i = 0; i < v.size(); ++i) v[i] -= dot * q[i];
    }
    double norm = 0.0;
    for (double e : v) norm += e * e;
    norm = std::sqrt(norm);
    if (!(norm > 1e-10 * norm0)) continue;
    for (double& e : v) e /= norm;
    basis.push_back(std::move(v));
  }

  initialize_petsc();
  std::lock_guard<std::mutex> g(petsc_lock());
  check(MatCreate(PETSC_COMM_SELF, &m.A), "MatCreate");
  check(MatSetSizes(m.A, m.n_pad, m.n_pad, m.n_pad, m.n_pad), "MatSetSizes");
  check(MatSetType(m.A, MATSEQAIJ), "MatSetType");
  check(MatSetBlockSize(m.A, static_cast<PetscInt>(block_size)), "MatSetBlockSize");
  // Pattern only (values zero), then the values in place: no second full-size array.
  check(MatSeqAIJSetPreallocationCSR(m.A, row_ptr.data(), col.data(), nullptr),
        "MatSeqAIJSetPreallocationCSR");
  row_ptr = {};
  col = {};
  if (lower_values) m.fill(*lower_values);
  {
    PetscScalar* v = nullptr;
    check(MatSeqAIJGetArray(m.A, &v), "MatSeqAIJGetArray");
    for (PetscInt p : pad_at) v[p] = 1.0;
    check(MatSeqAIJRestoreArray(m.A, &v), "MatSeqAIJRestoreArray");
  }
  check(MatSetOption(m.A, MAT_SYMMETRIC, PETSC_TRUE), "MatSetOption");
  check(MatSetOption(m.A, MAT_SPD, PETSC_TRUE), "MatSetOption");
  if (!basis.empty()) {
    std::vector<Vec> vecs(basis.size(), nullptr);
    for (std::size_t k = 0; k < basis.size(); ++k) {
      check(VecCreateSeq(PETSC_COMM_SELF, m.n_pad, &vecs[k]), "VecCreateSeq");
      PetscScalar* a = nullptr;
      check(VecGetArray(vecs[k], &a), "VecGetArray");
      std::copy(basis[k].begin(), basis[k].end(), a);
      check(VecRestoreArray(vecs[k], &a), "VecRestoreArray");
    }
    MatNullSpace nsp = nullptr;
    check(MatNullSpaceCreate(PETSC_COMM_SELF, PETSC_FALSE, static_cast<PetscInt>(vecs.size()),
                             vecs.data(), &nsp),
          "MatNullSpaceCreate");
    check(MatSetNearNullSpace(m.A, nsp), "MatSetNearNullSpace");
    MatNullSpaceDestroy(&nsp);
    for (Vec& v : vecs) VecDestroy(&v);
  }
  check(MatCreateVecs(m.A, &m.x, &m.b), "MatCreateVecs");
  check(KSPCreate(PETSC_COMM_SELF, &m.ksp), "KSPCreate");
  check(KSPSetOptionsPrefix(m.ksp, "vedem_amg_"), "KSPSetOptionsPrefix");
  check(KSPSetOperators(m.ksp, m.A, m.A), "KSPSetOperators");
  check(KSPSetType(m.ksp, KSPCG), "KSPSetType");
  check(KSPSetNormType(m.ksp, KSP_NORM_UNPRECONDITIONED), "KSPSetNormType");
  check(KSPSetInitialGuessNonzero(m.ksp, PETSC_FALSE), "KSPSetInitialGuessNonzero");
  PC pc = nullptr;
  check(KSPGetPC(m.ksp, &pc), "KSPGetPC");
  if (options.preconditioner == AmgPreconditioner::gamg) {
    check(PCSetType(pc, PCGAMG), "PCSetType(gamg)");
    check(PCGAMGSetType(pc, PCGAMGAGG), "PCGAMGSetType");
    check(PCGAMGSetReuseInterpolation(pc, PETSC_TRUE), "PCGAMGSetReuseInterpolation");
    // The Chebyshev smoothers estimate their own eigenvalue bounds: reusing the estimate made for
    // smoothing the prolongator (PETSc's default) made the preconditioner indefinite on these
    // matrices (CG stopped with DIVERGED_INDEFINITE_PC after 2 iterations on a 288-particle block).
    check(PCGAMGSetUseSAEstEig(pc, PETSC_FALSE), "PCGAMGSetUseSAEstEig");
  } else {
    // Nodal coarsening over the blocks and interpolation of the near null space vectors: the
    // systems form of BoomerAMG for elasticity-like operators.
    check(PetscOptionsSetValue(nullptr, "-vedem_amg_pc_hypre_boomeramg_nodal_coarsen", "6"),
          "PetscOptionsSetValue");
    check(PetscOptionsSetValue(nullptr, "-vedem_amg_pc_hypre_boomeramg_vec_interp_variant", "2"),
          "PetscOptionsSetValue");
    check(PCSetType(pc, PCHYPRE), "PCSetType(hypre)");
    check(PCHYPRESetType(pc, "boomeramg"), "PCHYPRESetType");
  }
  // Experts may tune the solver through PETSc's options with the prefix vedem_amg_ (for example
  // PETSC_OPTIONS="-vedem_amg_pc_gamg_threshold 0.02").
  check(KSPSetFromOptions(m.ksp), "KSPSetFromOptions");
}

AmgSolver::AmgSolver(CsrPattern pattern, int block_size, std::vector<double> scale,
                     const std::vector<double>& modes, int mode_count, const AmgOptions& options)
    : impl_(std::make_unique<Impl>()), options_(options) {
  options.validate();
  Impl& m = *impl_;
  m.n = pattern.rows;
  m.from_pattern = true;
  if (m.n < 1 || block_size < 1 || m.n % block_size != 0)
    throw Error("AMG solver: a full pattern needs rows (" + std::to_string(m.n) +
                ") a positive multiple of block_size (" + std::to_string(block_size) + ")");
  if (static_cast<std::int64_t>(pattern.row_ptr.size()) != m.n + 1 ||
      pattern.row_ptr.front() != 0 ||
      pattern.row_ptr.back() != static_cast<std::int64_t>(pattern.col.size()))
    throw Error("AMG solver: the pattern's row pointers do not match its " +
                std::to_string(pattern.col.size()) + " columns");
  check_scale_and_modes(m.n, scale, modes, mode_count);
  m.d = std::move(scale);
  m.n_pad = to_petsc(m.n, "rows");
  std::vector<PetscInt> row_ptr(pattern.row_ptr.size());
  for (std::size_t i = 0; i < row_ptr.size(); ++i)
    row_ptr[i] = to_petsc(pattern.row_ptr[i], "nonzeros");
  pattern.row_ptr = {};
  for (std::int64_t i = 0; i < m.n; ++i)
    for (std::int64_t k = row_ptr[static_cast<std::size_t>(i)] + 1;
         k < row_ptr[static_cast<std::size_t>(i) + 1]; ++k)
      if (pattern.col[static_cast<std::size_t>(k)] <=
              pattern.col[static_cast<std::size_t>(k) - 1] ||
          pattern.col[static_cast<std::size_t>(k)] >= m.n)
        throw Error("AMG solver: row " + std::to_string(i) +
                    " of the pattern is not sorted or leaves the matrix");
  // With 32-bit PetscInt (Debian's build) the columns are taken over, not copied: at 1e6
  // particles a copy would hold another 2.2 GB while PETSc makes its own.
  std::vector<PetscInt> col;
  if constexpr (std::is_same_v<PetscInt, std::int32_t>)
    col = std::move(pattern.col);
  else
    col.assign(pattern.col.begin(), pattern.col.end());
  pattern.col = {};
  m.create(row_ptr, col, {}, block_size, modes, mode_count, nullptr, options);
}

void AmgSolver::assign(const std::function<void(double* values)>& write) {
  Impl& m = *impl_;
  if (!m.from_pattern)
    throw Error("AMG solver: assign() needs a solver built from a full pattern (use update())");
  std::lock_guard<std::mutex> g(petsc_lock());
  PetscInt rows = 0;
  const PetscInt *ia = nullptr, *ja = nullptr;
  PetscBool done = PETSC_FALSE;
  check(MatGetRowIJ(m.A, 0, PETSC_FALSE, PETSC_FALSE, &rows, &ia, &ja, &done), "MatGetRowIJ");
  if (!done) throw Error("AMG solver: PETSc gave no row structure of the matrix");
  PetscScalar* v = nullptr;
  check(MatSeqAIJGetArray(m.A, &v), "MatSeqAIJGetArray");
  std::fill(v, v + ia[rows], 0.0);
  try {
    write(v);
  } catch (...) {
    MatSeqAIJRestoreArray(m.A, &v);
    MatRestoreRowIJ(m.A, 0, PETSC_FALSE, PETSC_FALSE, &rows, &ia, &ja, &done);
    throw;
  }
  // The scaled matrix D S D, in place.
  for (PetscInt i = 0; i < rows; ++i) {
    const double di = m.d[static_cast<std::size_t>(i)];
    for (PetscInt k = ia[i]; k < ia[i + 1]; ++k) v[k] *= di * m.d[static_cast<std::size_t>(ja[k])];
  }
  check(MatSeqAIJRestoreArray(m.A, &v), "MatSeqAIJRestoreArray");
  check(MatRestoreRowIJ(m.A, 0, PETSC_FALSE, PETSC_FALSE, &rows, &ia, &ja, &done),
        "MatRestoreRowIJ");
  check(KSPSetOperators(m.ksp, m.A, m.A), "KSPSetOperators");
  m.needs_setup = true;
}

AmgSolver::~AmgSolver() = default;

void AmgSolver::update(const std::vector<double>& lower_values) {
  Impl& m = *impl_;
  if (m.from_pattern)
    throw Error("AMG solver: a solver built from a full pattern takes its values by assign()");
  if (lower_values.size() != m.lower_at.size())
    throw Error("AMG solver: update with " + std::to_string(lower_values.size()) +
                " values, the pattern has " + std::to_string(m.lower_at.size()));
  std::lock_guard<std::mutex> g(petsc_lock());
  m.fill(lower_values);
  check(KSPSetOperators(m.ksp, m.A, m.A), "KSPSetOperators");
  m.needs_setup = true;
}

int AmgSolver::solve(const double* r, double* x, double abs_tol) {
  Impl& m = *impl_;
  std::lock_guard<std::mutex> g(petsc_lock());
  m.load(r);
  double rtol = options_.rtol, atol = 0.0;
  if (abs_tol > 0.0) {
    rtol = 1e-14;  // the absolute test decides (PETSc stops at the first of the two)
    atol = abs_tol;
  }
  check(KSPSetTolerances(m.ksp, rtol, atol, PETSC_DEFAULT, options_.max_iterations),
        "KSPSetTolerances");
  AmgSummary& s = m.summary;
  const auto t0 = std::chrono::steady_clock::now();
  set_up();  // timed in setup_s
  const double setup = seconds_since(t0);
  check(KSPSolve(m.ksp, m.b, m.x), "KSPSolve");
  KSPConvergedReason reason;
  check(KSPGetConvergedReason(m.ksp, &reason), "KSPGetConvergedReason");
  PetscInt its = 0;
  check(KSPGetIterationNumber(m.ksp, &its), "KSPGetIterationNumber");
  if (reason < 0) {
    PetscReal res = 0.0;
    KSPGetResidualNorm(m.ksp, &res);
    throw Error("AMG solver: CG did not converge (" + std::string(KSPConvergedReasons[reason]) +
                ") after " + std::to_string(its) + " iterations: residual " + format_value(res) +
                ", asked " + format_value(atol > 0.0 ? atol : rtol) +
                (atol > 0.0 ? " absolute" : " relative"));
  }
  m.store(x);
  const double total = seconds_since(t0);
  s.solve_s += total - setup;
  ++s.solves;
  s.iterations += its;
  s.last_iterations = static_cast<int>(its);
  s.max_iterations = std::max(s.max_iterations, static_cast<int>(its));
  return static_cast<int>(its);
}

void AmgSolver::set_up() {
  Impl& m = *impl_;
  if (!m.needs_setup) return;
  const auto t0 = std::chrono::steady_clock::now();
  PC pc = nullptr;
  check(KSPGetPC(m.ksp, &pc), "KSPGetPC");
  check(KSPSetUp(m.ksp), "KSPSetUp");
  check(PCSetUp(pc), "PCSetUp");
  AmgSummary& s = m.summary;
  ++s.setups;
  PetscInt levels = 0;
  if (options_.preconditioner == AmgPreconditioner::gamg) PCMGGetLevels(pc, &levels);
  s.levels = static_cast<int>(levels);
  m.needs_setup = false;
  s.setup_s += seconds_since(t0);
}

void AmgSolver::prepare() {
  std::lock_guard<std::mutex> g(petsc_lock());
  set_up();
}

void AmgSolver::precondition(const double* r, double* z) {
  Impl& m = *impl_;
  std::lock_guard<std::mutex> g(petsc_lock());
  set_up();
  const auto t0 = std::chrono::steady_clock::now();
  m.load(r);
  PC pc = nullptr;
  check(KSPGetPC(m.ksp, &pc), "KSPGetPC");
  check(PCApply(pc, m.b, m.x), "PCApply");
  m.store(z);
  ++m.summary.applications;
  m.summary.solve_s += seconds_since(t0);
}

AmgSummary AmgSolver::summary() const { return impl_->summary; }

}  // namespace vedem
