// vedem::FrequencySolver: the exact steady-state response of a bonded small-strain assembly to a
// harmonic plate motion s(t) = Re(s0 e^{i w t}):
//   A(w) Q = rhs,  A(w) = -w^2 M + K*(w),  K*(w) = sum_c B_c^T K*_c(w) B_c,
//   rhs = -sum_c B_c^T K*_c(w) b_c s0,      K*_c = diag(k*_n, k*_t, k*_t)
// with k*(w) the contact chains' complex stiffnesses [N/m]; inertia = false drops M (the
// quasi-static response). The result is the plate's complex dynamic stiffness R*(w) = reaction /
// s0: torque per radian [N m/rad] (torsion) or force per metre [N/m]. Needs a prescribed plate.
//
// Two methods (FrequencySolverOptions::method):
//  krylov (default): restarted GMRES on the complex symmetric system, right-preconditioned by the
//    real symmetric positive definite matrix
//      P(w) = sum_c B_c^T diag(|k*_n|, |k*_t|, |k*_t|) B_c + w^2 M
//    factored once per frequency by CHOLMOD (supernodal Cholesky; pattern analysed once). When
//    every contact carries the same law, K*(w) = k*(w) K_1 with K_1 real SPD, so P^-1 K* is the
//    scalar k*/|k*| and GMRES converges in one iteration without inertia and in a few with it (w^2
//    M is
//    ~(w / w_inertial)^2 of K). With several laws, x^H K* x / x^H P x is a weighted mean of the
//    contacts' e^{i phase}, so without inertia the preconditioned spectrum lies in their convex
//    hull, at least cos((max phase - min phase) / 2) away from zero. When the assembly has
//    zero-energy modes (B x = 0, as in a cubic array, whose counter-rotating neighbours no contact
//    resists) P and A are singular, A consistently (rhs is orthogonal to null(B)); P is then
//    shifted by eps diag(P) (eps = 1e-14, 1e-12, ... until CHOLMOD accepts it) and GMRES converges
//    on the range; those modes carry no reaction. The system is solved in Jacobi-scaled form (D A
//    D) (D^-1 Q) = D rhs, D = diag(P)^-1/2, so that translation rows [N/m] and rotation rows [N
//    m/rad] weigh alike; it stops when the scaled relative residual ||D (A Q - rhs)|| / ||D rhs||
//    (recomputed from Q, not GMRES's estimate) is below rtol. If that is not reached within
//    max_iterations the solve falls back to the LU (and says so in FrequencyResult::method) or,
//    with lu_fallback = false, throws. A is never stored: GMRES applies it contact by contact
//    (B_c^T K*_c B_c x, then -w^2 M x). Of P only the lower triangle is assembled for CHOLMOD;
//    with the multigrid, the whole of P is written straight into the multigrid's own matrix at
//    each set-up (AmgSolver::assign), and only P's diagonal is kept here.
//    With preconditioner = amg, P^-1 is replaced by one V-cycle of smoothed-aggregation multigrid
//    on P (amg_solver.hpp; the shift above is tried when its set-up fails): a fixed linear
//    operator, so plain right-preconditioned GMRES still applies. With one law it takes ~20
//    iterations at every frequency (1e-4..1e4 Hz on a 441-particle block, against 1-5 with the
//    factor); strongly contrasting phases (an aggregate 1e5 times stiffer than the mastic) are
//    beyond it.
//  lu: sparse LU of the complex matrix, assembled on its full pattern for this method only (Eigen
//    SparseLU, COLAMD ordering), with iterative refinement
//    until the scaled residual is below rtol: the former default, kept as the reference the tests
//    compare against (13-22 s per frequency on seed 002's 3642-particle specimen, 85 % of it in the
//    numerical factorization).
#pragma once

#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "vedem/system/dem_system.hpp"

namespace vedem {

enum class FrequencyMethod { krylov, lu };
// krylov's preconditioner P^-1: CHOLMOD's factor of P (direct), or one V-cycle of PETSc's
// smoothed-aggregation multigrid on P (amg: amg_solver.hpp, with the particles' rigid-body modes,
// particle_near_null_space.hpp), for specimens whose factor no longer fits; GMRES then needs more
// iterations, each one cheap.
enum class FrequencyPreconditioner { direct, amg };

struct FrequencySolverOptions {
  FrequencyMethod method = FrequencyMethod::krylov;
  FrequencyPreconditioner preconditioner = FrequencyPreconditioner::direct;
  // Scaled relative residual both methods must reach (Krylov: its stopping test; LU: iterative
  // refinement until it is met). The solver is the exact reference of the time-domain runs (phase
  // errors of 1e-4 deg and more are read against it), so its own error is kept many orders below:
  // 1e-12 is ~1e4 x double round-off on these systems.
  double rtol = 1e-12;
  int max_iterations = 300;      // GMRES iterations in all (matrix-vector products)
  int restart = 60;              // GMRES restart length (Krylov vectors kept)
  bool lu_fallback = true;       // rtol not reached by GMRES: solve by LU (true) or throw (false)
  int max_refinement_steps = 5;  // LU: iterative refinement corrections at most
  // Krylov, for sweeps: precondition with the factor of P from the last factored frequency as long
  // as GMRES converges with it within reuse_max_iterations (P(w) changes with w only by the
  // relative weights of the laws and of w^2 M; for one law without inertia not at all, up to
  // scale); otherwise P is factored at this frequency and GMRES starts again.
  bool reuse_factor = false;
  int reuse_max_iterations = 20;
  void validate() const;
};

struct FrequencyResult {
  double omega_rad_s = 0.0;
  std::complex<double> plate_stiffness;  // reaction per unit s0
  std::string method;                    // "krylov" or "lu" (also after a Krylov fallback)
  int iterations = 0;                    // GMRES iterations (0 for lu)
  int refinement_steps = 0;              // LU iterative refinement corrections
  bool factor_reused = false;  // Krylov: preconditioned with an earlier frequency's factor
  bool krylov_converged = false;
  // ||D (A Q - rhs)|| / ||D rhs||, D = diag(P)^-1/2, recomputed from the returned Q (both methods).
  double relative_residual = 0.0;
  double assemble_s = 0.0;  // k* per contact, rhs, P's lower triangle
  double factor_s =
      0.0;  // CHOLMOD Cholesky of P, or the complex LU (with its analysis the first time)
  double solve_s = 0.0;          // GMRES, or the LU triangular solves
  double wall_s = 0.0;           // the whole solve()
  double factor_nonzeros = 0.0;  // of the Cholesky factor of P, or of L + U
  // Relative diagonal shift eps of the preconditioner P + eps diag(P), 0 unless P is singular
  // (zero-energy modes of the assembly, B x = 0: A is then singular but consistent).
  double preconditioner_shift = 0.0;
};

class FrequencySolver {
 public:
  FrequencySolver(const DemSystem& system, bool inertia,
                  const FrequencySolverOptions& options = {});
  ~FrequencySolver();
  FrequencySolver(const FrequencySolver&) = delete;
  FrequencySolver& operator=(const FrequencySolver&) = delete;

  FrequencyResult solve(double omega_rad_s);
  // Multiplies M in A(w) and P(w) from the next solve on (> 0, finite; default 1): the response of
  // the same assembly with every mass and inertia times `scale`, as explicit mass scaling makes it
  // (experiment/mass_scale_choice.hpp), without building another system.
  void set_inertia_scale(double scale);
  double inertia_scale() const { return inertia_scale_; }
  // Complex amplitudes of the free DOFs of the last solve, per unit s0 (layout of q).
  const std::vector<std::complex<double>>& displacement() const { return q_; }
  const FrequencySolverOptions& options() const { return options_; }
  std::int64_t matrix_nonzeros() const;                    // of A (full pattern, both triangles)
  long factorizations() const { return factorizations_; }  // CHOLMOD factorizations of P so far

 private:
  struct Impl;
  void assemble(double omega_rad_s);
  void build_lower_pattern();
  void build_full_pattern();
  void write_full_preconditioner(double* values) const;
  void build_complex_matrix();
  void assemble_complex_matrix();
  void solve_lu(FrequencyResult& out);
  bool solve_krylov(FrequencyResult& out);
  void factor_preconditioner(FrequencyResult& out);
  void factor_multigrid(FrequencyResult& out);
  bool gmres(FrequencyResult& out, int max_iterations);
  double scaled_residual() const;
  const DemSystem& sys_;
  bool inertia_;
  FrequencySolverOptions options_;
  std::unique_ptr<Impl> impl_;
  std::vector<std::complex<double>> q_;
  long factorizations_ = 0;
  double inertia_scale_ = 1.0;
};

}  // namespace vedem
