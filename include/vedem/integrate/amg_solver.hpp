// vedem::AmgSolver: approximate solutions x of S x = r for a large sparse symmetric positive
// definite matrix S made of particle blocks, by conjugate gradients (PETSc KSPCG) preconditioned
// with algebraic multigrid: PETSc's smoothed aggregation (PCGAMG, the default) or hypre's
// BoomerAMG (PCHYPRE). It is the iterative alternative to a Cholesky factor when the factor's fill
// no longer fits (CondensedSolver, linear_solver = "amg").
//
// The matrix is solved in scaled form: x = D x~, (D S D) x~ = D r, with D = diag(scale) (the
// caller balances units, e.g. rotations times the particle radius, so that translation [m] and
// rotation [rad] unknowns weigh alike in the aggregation). The near null space handed to the
// multigrid is the caller's `modes` (in the unscaled unknowns; for particles the six rigid-body
// modes: translations, and rotations with their lever arms), orthonormalized after scaling. Rows
// are padded to a multiple of block_size with decoupled unit rows (a loaded plate's one
// coordinate joins a block of its own).
//
// Stopping rule: ||D (r - S x)||_2 <= abs_tol when solve() is given abs_tol > 0 (the caller maps
// its own accuracy target onto it, e.g. CVODE's linear tolerance), else <= rtol ||D r||_2. CG's
// unpreconditioned residual norm is the one tested. A solve that does not reach it within
// max_iterations throws, naming the iterations and the residual reached.
//
// update() takes new values on the same pattern (a new gamma): the aggregates and interpolation
// are kept (PCGAMGSetReuseInterpolation) and the coarse operators and smoothers recomputed.
// PETSc is initialized on first use (PETSC_COMM_SELF; MPI is initialized by PETSc if nobody has)
// and finalized at exit; every PETSc call is serialized by one process-wide lock, so solvers in
// several threads are correct but do not run concurrently.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vedem/system/dem_system.hpp"

namespace vedem {

enum class AmgPreconditioner { gamg, boomeramg };

struct AmgOptions {
  AmgPreconditioner preconditioner = AmgPreconditioner::gamg;
  double rtol = 1e-10;        // relative residual when solve() gets no absolute tolerance
  int max_iterations = 2000;  // CG iterations per solve
  void validate() const;
};

// The full symmetric pattern of S in compressed rows (every row's columns sorted), for a caller
// that writes S's values itself (AmgSolver::assign): no lower-triangle copy and no map from it.
struct CsrPattern {
  std::int64_t rows = 0;
  std::vector<std::int64_t> row_ptr;  // rows + 1, from 0
  std::vector<std::int32_t> col;      // row_ptr.back() entries
};

struct AmgSummary {
  long setups = 0;          // hierarchies built (first matrix) or refreshed (update())
  long solves = 0;          // solve() calls that ran CG
  long iterations = 0;      // CG iterations over all solves
  long applications = 0;    // precondition() calls
  int max_iterations = 0;   // of one solve
  int last_iterations = 0;  // of the last solve
  int levels = 0;           // multigrid levels of the last setup
  double setup_s = 0.0;     // wall time in setups (hierarchy, coarse operators, smoothers)
  double solve_s = 0.0;     // wall time in CG
};

class AmgSolver {
 public:
  // lower: the lower triangle of S (CSC, sorted rows; its pattern is kept); scale: D (lower.rows
  // entries, positive); modes: mode_count vectors of lower.rows entries, one after the other.
  AmgSolver(const CscMatrix& lower, int block_size, std::vector<double> scale,
            const std::vector<double>& modes, int mode_count, const AmgOptions& options);
  // pattern: S's full pattern, consumed (PETSc keeps the only copy), rows a multiple of
  // block_size; the values come from assign() before the first solve.
  AmgSolver(CsrPattern pattern, int block_size, std::vector<double> scale,
            const std::vector<double>& modes, int mode_count, const AmgOptions& options);
  ~AmgSolver();
  AmgSolver(const AmgSolver&) = delete;
  AmgSolver& operator=(const AmgSolver&) = delete;

  // New values of S on the pattern given to the constructor (same nonzeros, same order).
  void update(const std::vector<double>& lower_values);
  // For a solver built from a CsrPattern: `write` gets S's values in the pattern's order, zeroed,
  // and adds S's (unscaled) entries; they are then scaled and the hierarchy refreshed as by
  // update(). Throws for a solver built from a lower triangle.
  void assign(const std::function<void(double* values)>& write);
  // x = S^-1 r to the stopping rule above; returns the CG iterations. r and x have lower.rows
  // entries and may alias.
  int solve(const double* r, double* x, double abs_tol = 0.0);
  // z = B r with B ~ S^-1 one application of the multigrid preconditioner (one V-cycle, a fixed
  // linear operator), for a Krylov method of the caller's (FrequencySolver's GMRES). r and z may
  // alias.
  void precondition(const double* r, double* z);
  // Builds or refreshes the hierarchy now (solve() and precondition() do it when needed): a
  // matrix that multigrid cannot take (a zero pivot on the coarsest level) fails here.
  void prepare();
  AmgSummary summary() const;
  const AmgOptions& options() const { return options_; }

 private:
  struct Impl;
  void set_up();  // builds or refreshes the hierarchy if the matrix changed (lock held)
  std::unique_ptr<Impl> impl_;
  AmgOptions options_;
};

const char* amg_preconditioner_name(AmgPreconditioner p);  // "gamg" | "boomeramg"

}  // namespace vedem
