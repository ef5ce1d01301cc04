// vedem::FrequencySolver: the exact steady-state response of a bonded small-strain assembly to a
// harmonic plate motion s(t) = Re(s0 e^{i w t}):
//   (-w^2 M + K*(w)) Q = -sum_c B_c^T K*_c(w) b_c s0,     K*_c = diag(k*_n, k*_t, k*_t)
// one complex sparse LU solve per frequency, with k*(w) the contact chains' complex stiffnesses.
// inertia = false drops M (the quasi-static response). The result is the plate's complex dynamic
// stiffness R*(w) = reaction / s0: torque per radian [N m/rad] (torsion) or force per metre [N/m].
// Needs a prescribed plate.
#pragma once

#include <complex>
#include <memory>
#include <vector>

#include "vedem/system/dem_system.hpp"

namespace vedem {

struct FrequencyResult {
  double omega_rad_s = 0.0;
  std::complex<double> plate_stiffness;  // reaction per unit s0
  double wall_s = 0.0;
};

class FrequencySolver {
 public:
  FrequencySolver(const DemSystem& system, bool inertia);
  ~FrequencySolver();
  FrequencySolver(const FrequencySolver&) = delete;
  FrequencySolver& operator=(const FrequencySolver&) = delete;

  FrequencyResult solve(double omega_rad_s);
  // Complex amplitudes of the free DOFs of the last solve, per unit s0 (layout of q).
  const std::vector<std::complex<double>>& displacement() const { return q_; }

 private:
  struct Impl;
  const DemSystem& sys_;
  bool inertia_;
  std::unique_ptr<Impl> impl_;
  std::vector<std::complex<double>> q_;
};

}  // namespace vedem
