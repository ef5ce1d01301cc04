#include "vedem/integrate/frequency_solver.hpp"

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <chrono>

#include "vedem/core/error.hpp"

namespace vedem {

using cd = std::complex<double>;
using SpMat = Eigen::SparseMatrix<cd, Eigen::ColMajor, int>;

struct FrequencySolver::Impl {
  SpMat K;
  // For each contact: the positions in K.valuePtr() of its block entries, in the order
  // (entry a, entry b, dof ka, dof kb).
  std::vector<std::vector<int>> slots;
  Eigen::SparseLU<SpMat, Eigen::COLAMDOrdering<int>> lu;
  bool analysed = false;
};

FrequencySolver::FrequencySolver(const DemSystem& system, bool inertia)
    : sys_(system), inertia_(inertia), impl_(std::make_unique<Impl>()) {
  if (system.plate_node() >= 0)
    throw Error("the frequency-domain solver needs a prescribed plate (the test drives its motion)");
  const int n = static_cast<int>(system.dof());
  // Pattern: the 6x6 blocks of every pair of nodes sharing a contact, and the mass blocks.
  std::vector<Eigen::Triplet<cd, int>> trip;
  for (const auto& c : system.contacts())
    for (int a = 0; a < c.entries; ++a)
      for (int b = 0; b < c.entries; ++b)
        for (int ka = 0; ka < 6; ++ka)
          for (int kb = 0; kb < 6; ++kb)
            trip.emplace_back(static_cast<int>(system.node_offset(c.entry[a].node)) + ka,
                              static_cast<int>(system.node_offset(c.entry[b].node)) + kb, cd(0.0));
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 6; ++k) trip.emplace_back(i, (i / 6) * 6 + k, cd(0.0));
  impl_->K.resize(n, n);
  impl_->K.setFromTriplets(trip.begin(), trip.end());
  impl_->K.makeCompressed();
  // Slot lookup for fast refills.
  impl_->slots.resize(system.contacts().size());
  for (std::size_t ci = 0; ci < system.contacts().size(); ++ci) {
    const auto& c = system.contacts()[ci];
    auto& sl = impl_->slots[ci];
    for (int a = 0; a < c.entries; ++a)
      for (int b = 0; b < c.entries; ++b)
        for (int ka = 0; ka < 6; ++ka)
          for (int kb = 0; kb < 6; ++kb) {
            const int r = static_cast<int>(system.node_offset(c.entry[a].node)) + ka;
            const int col = static_cast<int>(system.node_offset(c.entry[b].node)) + kb;
            const int* begin = impl_->K.innerIndexPtr() + impl_->K.outerIndexPtr()[col];
            const int* end = impl_->K.innerIndexPtr() + impl_->K.outerIndexPtr()[col + 1];
            sl.push_back(static_cast<int>(std::lower_bound(begin, end, r) - impl_->K.innerIndexPtr()));
          }
  }
}

FrequencySolver::~FrequencySolver() = default;

FrequencyResult FrequencySolver::solve(double omega) {
  const auto t0 = std::chrono::steady_clock::now();
  require_non_negative_finite("omega_rad_s", omega);
  const int n = static_cast<int>(sys_.dof());
  SpMat& K = impl_->K;
  std::fill(K.valuePtr(), K.valuePtr() + K.nonZeros(), cd(0.0));
  Eigen::VectorXcd rhs = Eigen::VectorXcd::Zero(n);
  std::vector<std::array<cd, 3>> kstar(sys_.contacts().size());
  for (std::size_t ci = 0; ci < sys_.contacts().size(); ++ci) {
    const auto& c = sys_.contacts()[ci];
    const auto& law = sys_.laws()[c.law];
    const cd kn = law.normal.stiffness(omega), kt = law.tangential.stiffness(omega);
    kstar[ci] = {kn, kt, kt};
    const auto& sl = impl_->slots[ci];
    int idx = 0;
    for (int a = 0; a < c.entries; ++a)
      for (int b = 0; b < c.entries; ++b)
        for (int ka = 0; ka < 6; ++ka)
          for (int kb = 0; kb < 6; ++kb) {
            cd v = 0.0;
            for (int d = 0; d < 3; ++d) v += c.entry[a].blk[d][ka] * kstar[ci][d] * c.entry[b].blk[d][kb];
            K.valuePtr()[sl[idx++]] += v;
          }
    for (int a = 0; a < c.entries; ++a)
      for (int ka = 0; ka < 6; ++ka) {
        cd v = 0.0;
        for (int d = 0; d < 3; ++d) v += c.entry[a].blk[d][ka] * kstar[ci][d] * c.b[d];
        rhs[sys_.node_offset(c.entry[a].node) + ka] -= v;
      }
  }
  if (inertia_) {
    for (int node = 0; node < sys_.free_particles(); ++node) {
      const auto M = sys_.mass_block(node);
      const int o = static_cast<int>(sys_.node_offset(node));
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c)
          if (M[r * 6 + c] != 0.0) K.coeffRef(o + r, o + c) -= omega * omega * M[r * 6 + c];
    }
  }
  if (!impl_->analysed) {
    impl_->lu.analyzePattern(K);
    impl_->analysed = true;
  }
  impl_->lu.factorize(K);
  if (impl_->lu.info() != Eigen::Success)
    throw Error("frequency-domain LU failed at omega = " + format_value(omega) + " rad/s: " + impl_->lu.lastErrorMessage());
  Eigen::VectorXcd Q = impl_->lu.solve(rhs);
  q_.assign(Q.data(), Q.data() + n);
  cd R = 0.0;
  for (std::size_t ci = 0; ci < sys_.contacts().size(); ++ci) {
    const auto& c = sys_.contacts()[ci];
    if (c.b[0] == 0.0 && c.b[1] == 0.0 && c.b[2] == 0.0) continue;
    for (int d = 0; d < 3; ++d) {
      cd u = c.b[d];
      for (int a = 0; a < c.entries; ++a)
        for (int ka = 0; ka < 6; ++ka) u += c.entry[a].blk[d][ka] * Q[sys_.node_offset(c.entry[a].node) + ka];
      R += c.b[d] * kstar[ci][d] * u;
    }
  }
  FrequencyResult out;
  out.omega_rad_s = omega;
  out.plate_stiffness = R;
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace vedem
