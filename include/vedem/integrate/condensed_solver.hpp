// vedem::CondensedSolver: solves the Newton systems (I - gamma J) x = b of the DemSystem ODE by
// condensing the velocities and every contact's internal states onto the particle DOFs.
//
// With y = [q | v | z], J_qv = I, J_vq = -M^-1 sum_c B_c^T k_m B_c, J_vz = M^-1 sum_c B_c^T k_m 1^T,
// and per contact direction the chain's rate blocks dz/du = a, dz/dz = A (GKChain::rate_jacobian):
//   x_z = D^-1 b_z + gamma D^-1 a (B x_q),           D = I - gamma A   (per chain, n x n)
//   x_v = (x_q - b_q) / gamma
//   S x_q = M (b_v + b_q / gamma) + gamma sum_c B_c^T g_c,   g = k_m 1^T D^-1 b_z
//   S = M / gamma + gamma sum_c B_c^T kappa B_c,  kappa = k_m (1 - gamma 1^T D^-1 a) [N/m]
// S (6 per free particle, plus the loaded plate's coordinate) is symmetric positive definite: it
// is factored by CHOLMOD (supernodal Cholesky, its default fill-reducing ordering), analysed once
// per contact graph and refactored when gamma changes. kappa is the stiffness of each chain over
// one implicit step; a non-positive one is an error naming the law.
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

 private:
  struct Chain;  // per law and direction: D^-1, D^-1 a gamma, w, kappa
  struct Cholmod;
  const DemSystem& sys_;
  std::int64_t n_ = 0;
  double gamma_ = 0.0;
  long factorizations_ = 0;
  std::vector<Chain> chains_;  // 2 per law: normal, tangential
  std::vector<std::vector<double>> mass_;  // mass block of every node (DemSystem::mass_block)
  std::unique_ptr<Cholmod> chol_;
};

}  // namespace vedem
