// vedem::CondensedSolver: solves the Newton systems (I - gamma J) x = b of the DemSystem ODE by
// condensing the velocities and every contact's internal states onto the particle DOFs.
//
// With y = [q | v | z], J_qv = I, J_vq = -M^-1 sum_c B_c^T k_m B_c, J_vz = M^-1 sum_c B_c^T k_m
// 1^T, and per contact direction the chain's rate blocks dz/du = a, dz/dz = A
// (GKChain::rate_jacobian):
//   x_z = D^-1 b_z + gamma D^-1 a (B x_q),           D = I - gamma A   (per chain, n x n)
//   x_v = (x_q - b_q) / gamma
//   S x_q = M (b_v + b_q / gamma) + gamma sum_c B_c^T g_c,   g = k_m 1^T D^-1 b_z
//   S = M / gamma + gamma sum_c B_c^T kappa B_c,  kappa = k_m (1 - gamma 1^T D^-1 a) [N/m]
// S (6 per free particle, plus the loaded plate's coordinate) is symmetric positive definite: it
// is factored by CHOLMOD (supernodal Cholesky, its default fill-reducing ordering), analysed once
// per contact graph and refactored when gamma changes. kappa is the stiffness of each chain over
// one implicit step; a non-positive one is an error naming the law.
// With CondensedOptions::particle_solver = amg, S is not factored: each solve runs conjugate
// gradients preconditioned by algebraic multigrid (AmgSolver, PETSc GAMG) on D S D, D scaling each
// particle's rotations by its radius of gyration rho = sqrt(trace(I) / 3m) (and a torsion plate's
// angle by the specimen radius), with the six rigid-body modes of every particle (translations;
// rotations about the axes through the origin with their lever arms, u = w x X) as near null space.
// Its residual follows the caller's tolerance: solve(b, x, weights, tol) with CVODE's error weights
// w and linear tolerance tol stops when the full system's weighted residual ||w (b - (I - gamma J)
// x)||_2 is at most tol. Only the velocity rows carry a residual after the exact elimination, M^-1
// (r - S x_q); it is bounded by max over nodes of ||diag(w_v) M_node^-1 D_node^-1||_F ||D (r - S
// x_q)||_2, and that bound is the test.
// Factors are kept for reuse (direct solver): every factor() stores its numeric factor with its
// gamma, up to CondensedOptions::factor_cache_bytes (least recently used replaced first), and
// use_cached(gamma, tolerance) makes a stored factor within the tolerance of gamma the current one
// instead of factoring again. A test protocol that restarts the integrator at every load change
// (MSCR: 40 restarts, each growing the step size over five decades) revisits the same gammas;
// CvodeIntegrator keeps its solver across restarts (Integrator::restart) and takes stored factors
// within half its refactor threshold (cvode_integrator.cpp says why and what it measured).
// Chains of one material differ only in scale: a = k_m / c_i and A = -(k_m + k_i delta_ij) / c_i do
// not depend on the contact's size, only k_m does. The chains are grouped by shape (a, A), equal
// to 1e-12 relative; D^-1 and h are formed once per shape and gamma, and the internal-state
// back-substitution is one matrix product per shape over all its chains.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "vedem/integrate/amg_solver.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem {

enum class ParticleSolver { direct, amg };  // CHOLMOD's factor of S | AmgSolver on S

struct CondensedOptions {
  ParticleSolver particle_solver = ParticleSolver::direct;
  AmgOptions amg;  // particle_solver == amg
  // Memory for stored factors (direct only) [bytes], at most an eighth of the physical memory:
  // as many factors as fit, at most 64, at least the one in use. 0: only the one in use (every
  // new gamma factors again). Seed 002 (3642 particles): 50 MB per factor, about 40 kept; 60,000
  // particles: 4.4 GB, only the one in use.
  double factor_cache_bytes = 2.0 * 1024.0 * 1024.0 * 1024.0;
  void validate() const;
};

class CondensedSolver {
 public:
  explicit CondensedSolver(const DemSystem& system, const CondensedOptions& options = {});
  ~CondensedSolver();
  CondensedSolver(const CondensedSolver&) = delete;
  CondensedSolver& operator=(const CondensedSolver&) = delete;

  // Assembles S for this gamma [s] and factors it (direct) or refreshes the multigrid (amg).
  void factor(double gamma_s);
  // Direct: makes the stored factor whose gamma is nearest to gamma_s the current one when
  // |gamma_s / its gamma - 1| <= max_rel_change, and returns true (gamma() is then its gamma);
  // false (nothing changed) when none is that near, or for the amg solver.
  bool use_cached(double gamma_s, double max_rel_change);
  // x = (I - gamma J)^-1 b with the gamma of the last factor(); b and x have state_size() entries
  // and may alias. weights (state_size() entries) and tol: the stopping rule of the amg solver
  // (header comment); without them it stops at CondensedOptions::amg.rtol relative to ||D r||.
  // The direct solver ignores both.
  void solve(const double* b, double* x, const double* weights = nullptr, double tol = 0.0) const;

  double gamma() const { return gamma_; }
  std::int64_t condensed_size() const { return n_; }
  std::int64_t condensed_nonzeros() const;  // of the lower triangle of S
  double factor_nonzeros() const;           // of the Cholesky factor L
  long factorizations() const { return factorizations_; }
  long factor_reuses() const { return reuses_; }  // use_cached() calls that returned true
  int factors_stored() const;                     // factors kept now (0 before the first)
  double factor_bytes() const;  // memory of one stored factor [bytes] (0 before the first)
  int chain_shapes() const;     // distinct chain shapes (about one per material and direction)
  // The lower triangle of S as the last factor() assembled it (CSC, condensed_size() square,
  // sorted row indices; empty before the first factor()): the matrix itself, for comparing
  // linear solvers on it (vedem bench).
  CscMatrix condensed_lower() const;
  const CondensedOptions& options() const { return options_; }
  AmgSummary amg_summary() const;  // zeros for the direct solver

 private:
  struct Shape;   // chains equal up to k_m: D^-1, gamma D^-1 a, 1^T D^-1 for the current gamma
  struct Block {  // one chain (contact and direction): its states and its shape
    std::int64_t z = 0;  // offset of its first internal state in z
    double k_m = 0.0;    // its free spring [N/m]
    int shape = -1;      // -1: no internal states
  };
  struct Cholmod;
  void solve_particles(const double* r, double* q, const double* weights, double tol) const;
  void prepare_amg();
  const DemSystem& sys_;
  CondensedOptions options_;
  std::int64_t n_ = 0;
  double gamma_ = 0.0;
  long factorizations_ = 0;
  long reuses_ = 0;
  std::vector<Shape> shapes_;
  std::vector<int> law_shape_[2];   // shape of every law's normal [0] and tangential [1] chain
  std::vector<double> law_k_m_[2];  // k_m of every law's normal and tangential chain [N/m]
  std::vector<Block> blocks_;       // 3 per contact: normal, t1, t2
  mutable std::vector<double> g_block_, u_block_;      // scratch of solve(): g and u of every block
  mutable std::vector<double> r_scratch_, q_scratch_;  // scratch of solve(): r and x_q
  std::vector<std::vector<double>> mass_;      // mass block of every node (DemSystem::mass_block)
  std::unique_ptr<Cholmod> chol_;              // holds S (both solvers) and its factor (direct)
  std::unique_ptr<AmgSolver> amg_;             // amg: made at the first factor()
  std::vector<double> amg_scale_, amg_modes_;  // D and the six rigid-body modes (amg)
  std::vector<double> amg_row_norm_;           // row norms of M_node^-1 D_node^-1, per DOF
};

}  // namespace vedem
