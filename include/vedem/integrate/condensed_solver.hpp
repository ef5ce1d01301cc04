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
// Chains of one material differ only in scale: a = k_m / c_i and A = -(k_m + k_i delta_ij) / c_i do
// not depend on the contact's size, only k_m does. The chains are grouped by shape (a, A), equal
// to 1e-12 relative; D^-1 and h are formed once per shape and gamma, and the internal-state
// back-substitution is one matrix product per shape over all its chains.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "vedem/system/dem_system.hpp"

namespace vedem {

class CondensedSolver {
 public:
  explicit CondensedSolver(const DemSystem& system);
  ~CondensedSolver();
  CondensedSolver(const CondensedSolver&) = delete;
  CondensedSolver& operator=(const CondensedSolver&) = delete;

  // Assembles S for this gamma [s] and factors it.
  void factor(double gamma_s);
  // x = (I - gamma J)^-1 b with the gamma of the last factor(); b and x have state_size() entries
  // and may alias.
  void solve(const double* b, double* x) const;

  double gamma() const { return gamma_; }
  std::int64_t condensed_size() const { return n_; }
  std::int64_t condensed_nonzeros() const;  // of the lower triangle of S
  double factor_nonzeros() const;           // of the Cholesky factor L
  long factorizations() const { return factorizations_; }
  int chain_shapes() const;  // distinct chain shapes (about one per material and direction)
  // The lower triangle of S as the last factor() assembled it (CSC, condensed_size() square,
  // sorted row indices; empty before the first factor()): the matrix itself, for comparing
  // linear solvers on it (vedem bench).
  CscMatrix condensed_lower() const;

 private:
  struct Shape;   // chains equal up to k_m: D^-1, gamma D^-1 a, 1^T D^-1 for the current gamma
  struct Block {  // one chain (contact and direction): its states and its shape
    std::int64_t z = 0;  // offset of its first internal state in z
    double k_m = 0.0;    // its free spring [N/m]
    int shape = -1;      // -1: no internal states
  };
  struct Cholmod;
  const DemSystem& sys_;
  std::int64_t n_ = 0;
  double gamma_ = 0.0;
  long factorizations_ = 0;
  std::vector<Shape> shapes_;
  std::vector<int> law_shape_[2];   // shape of every law's normal [0] and tangential [1] chain
  std::vector<double> law_k_m_[2];  // k_m of every law's normal and tangential chain [N/m]
  std::vector<Block> blocks_;       // 3 per contact: normal, t1, t2
  mutable std::vector<double> g_block_, u_block_;  // scratch of solve(): g and u of every block
  std::vector<std::vector<double>> mass_;  // mass block of every node (DemSystem::mass_block)
  std::unique_ptr<Cholmod> chol_;
};

}  // namespace vedem
