// Assembly of the Jacobian of DemSystem in CSC, column by column with a sparse accumulator.
// Columns: q (particle and plate DOFs), v, z (contact internal states).
//   d(dq/dt)/dv = I
//   d(dv/dt)/dq = -M^-1 sum_c B_c^T diag(k_m) B_c          d(dv/dt)/dz = M^-1 B_c^T k_m (per chain)
//   d(dz/dt)/dq = (dz/du) B_c                              d(dz/dt)/dz = per-chain dense blocks
// The diagonal is always present (explicit zeros where structurally empty), as CVODE adds I there.
// A nonlinear contact (friction or flow memory: DemSystem::ChainPair::contact_law()) uses its
// ContactLaw's blocks at the current state instead (df/du, df/dz, dz/du, dz/dz over all its
// internal states, slips and permanent offsets included): d(dv/dt)/dq = -M^-1 B^T (df/du) B,
// d(dv/dt)/dz = -M^-1 B^T df/dz, d(dz/dt)/dq = (dz/du) B; every entry of its fixed pattern
// (ContactLaw::jacobian_pattern) is stored, zero or not, so the pattern never changes.
#include <algorithm>
#include <array>
#include <vector>

#include "vedem/system/dem_system.hpp"

namespace vedem {

const CscMatrix& DemSystem::jacobian() const {
  std::lock_guard<std::mutex> lock(jacobian_lock_.mutex);
  if (!jacobian_built_) {
    require_memory_for(size_.jacobian_bytes, "the assembled Jacobian (linear_solver = \"klu\")");
    assemble_jacobian(jacobian_);
    jacobian_built_ = true;
  }
  return jacobian_;
}

bool DemSystem::jacobian_assembled() const {
  std::lock_guard<std::mutex> lock(jacobian_lock_.mutex);
  return jacobian_built_;
}

void DemSystem::assemble_jacobian(CscMatrix& J) const { assemble_jacobian(nullptr, 0.0, J); }

void DemSystem::assemble_jacobian(const double* y, double plate_input, CscMatrix& J) const {
  const std::int64_t nd = layout_.dof, n = layout_.state;
  const int nodes = layout_.free_particles + (plate_node_ >= 0 ? 1 : 0);
  // Contacts incident to each node, with the entry index.
  std::vector<std::vector<std::pair<int, int>>> incident(nodes);
  for (std::size_t ci = 0; ci < contacts_.size(); ++ci)
    for (int e = 0; e < contacts_[ci].entries; ++e)
      incident[contacts_[ci].entry[e].node].emplace_back(static_cast<int>(ci), e);

  J.rows = J.cols = n;
  J.col_ptr.assign(1, 0);
  J.row_ind.clear();
  J.values.clear();
  std::vector<double> acc(n, 0.0);
  std::vector<char> used(n, 0);
  std::vector<std::int64_t> touched;
  auto add = [&](std::int64_t r, double v) {
    if (!used[r]) {
      used[r] = 1;
      touched.push_back(r);
    }
    acc[r] += v;
  };
  auto emit_column = [&]() {
    std::sort(touched.begin(), touched.end());
    for (const auto r : touched) {
      J.row_ind.push_back(r);
      J.values.push_back(acc[r]);
      acc[r] = 0.0;
      used[r] = 0;
    }
    touched.clear();
    J.col_ptr.push_back(static_cast<std::int64_t>(J.row_ind.size()));
  };
  // Adds M_node^-1 g (g has node_dof(node) entries) to the v rows of node.
  auto add_v = [&](int node, double* g) {
    apply_inverse_mass(node, g);
    const std::int64_t base = nd + node_offset(node);
    for (int k = 0; k < node_dof(node); ++k) add(base + k, g[k]);
  };
  auto chain = [&](const Contact& c, int d) -> const GKChain& {
    return d == 0 ? laws_[c.law].normal : laws_[c.law].tangential;
  };
  auto dir_offset = [&](const Contact& c, int d) -> std::int64_t {
    const int nn = laws_[c.law].normal.internal_count(),
              nt = laws_[c.law].tangential.internal_count();
    return c.z_offset + (d == 0 ? 0 : nn + (d - 1) * nt);
  };
  // Rate blocks of every law and direction, computed once: [law][0 normal, 1 tangential].
  struct RateBlocks {
    std::vector<double> dzdu, dzdz;
  };
  std::vector<std::array<RateBlocks, 2>> rates(laws_.size());
  for (std::size_t l = 0; l < laws_.size(); ++l)
    for (int t = 0; t < 2; ++t) {
      if (laws_[l].contact_law()) continue;  // blocks at the state, below
      const GKChain& ch = t == 0 ? laws_[l].normal : laws_[l].tangential;
      const int m = ch.internal_count();
      rates[l][t].dzdu.resize(m);
      rates[l][t].dzdz.resize(static_cast<std::size_t>(m) * m);
      if (m) ch.rate_jacobian(rates[l][t].dzdu.data(), rates[l][t].dzdz.data());
    }
  // Blocks of the nonlinear contacts at the state (y == nullptr: the reference state, all zero),
  // and their fixed patterns.
  std::vector<int> fric(contacts_.size(), -1);
  std::vector<ContactJacobian> fj, fp;
  if (!is_linear()) {
    std::vector<double> zero;
    for (std::size_t ci = 0; ci < contacts_.size(); ++ci) {
      const ContactLaw* cl = laws_[contacts_[ci].law].contact_law();
      if (!cl) continue;
      fric[ci] = static_cast<int>(fj.size());
      fj.emplace_back();
      fp.emplace_back();
      Vec3 u{0.0, 0.0, 0.0};
      const double* z = nullptr;
      if (y) {
        u = contact_displacement(static_cast<int>(ci), y, plate_input);
        z = y + 2 * nd + contacts_[ci].z_offset;
      } else {
        zero.assign(static_cast<std::size_t>(cl->internal_count()), 0.0);
        z = zero.data();
      }
      cl->jacobian(u, z, false, fj.back());
      cl->jacobian_pattern(fp.back());
    }
  }
  // Reserve an upper bound of the nonzeros (growing the arrays by doubling costs more than the
  // assembly itself for the 3642-particle specimen). Per contact: its q columns touch the v rows
  // of both ends and its z rows; its z columns touch the v rows of both ends, the diagonal and
  // the chain block.
  std::int64_t bound = 2 * nd;
  for (const Contact& c : contacts_) {
    std::int64_t mz = 0;
    if (const ContactLaw* cl = laws_[c.law].contact_law()) {
      mz = cl->internal_count();
      bound += mz * (mz + 1 + 6 * c.entries);
    } else {
      for (int d = 0; d < 3; ++d) {
        const int m = chain(c, d).internal_count();
        mz += m;
        bound += static_cast<std::int64_t>(m) * (m + 1 + 6 * c.entries);
      }
    }
    bound += static_cast<std::int64_t>(c.entries) * 6 * (6 * c.entries + mz);
  }
  J.row_ind.reserve(static_cast<std::size_t>(bound));
  J.values.reserve(static_cast<std::size_t>(bound));
  J.col_ptr.reserve(static_cast<std::size_t>(n) + 1);

  // q columns.
  for (int node = 0; node < nodes; ++node) {
    for (int k = 0; k < node_dof(node); ++k) {
      const std::int64_t col = node_offset(node) + k;
      add(col, 0.0);  // diagonal
      for (const auto& [ci, e] : incident[node]) {
        const Contact& c = contacts_[ci];
        const double a[3] = {c.entry[e].blk[0][k], c.entry[e].blk[1][k], c.entry[e].blk[2][k]};
        if (fric[ci] >= 0) {
          const ContactJacobian& F = fj[fric[ci]];
          const ContactJacobian& P = fp[fric[ci]];
          double dfa[3] = {0, 0, 0};  // (df/du) a
          for (int d = 0; d < 3; ++d)
            for (int col = 0; col < 3; ++col) dfa[d] += F.df_du[3 * d + col] * a[col];
          for (int e2 = 0; e2 < c.entries; ++e2) {
            const NodeEntry& ne = c.entry[e2];
            double g[6] = {0, 0, 0, 0, 0, 0};
            for (int d = 0; d < 3; ++d)
              for (int k2 = 0; k2 < node_dof(ne.node); ++k2) g[k2] -= ne.blk[d][k2] * dfa[d];
            add_v(ne.node, g);
          }
          const std::int64_t base = 2 * nd + c.z_offset;
          for (int i = 0; i < F.m; ++i) {
            bool present = false;
            double v = 0.0;
            for (int col = 0; col < 3; ++col) {
              if (P.dz_du[static_cast<std::size_t>(i) * 3 + col] == 0.0 || a[col] == 0.0) continue;
              present = true;
              v += F.dz_du[static_cast<std::size_t>(i) * 3 + col] * a[col];
            }
            if (present) add(base + i, v);
          }
          continue;
        }
        for (int e2 = 0; e2 < c.entries; ++e2) {
          const NodeEntry& ne = c.entry[e2];
          double g[6] = {0, 0, 0, 0, 0, 0};
          for (int d = 0; d < 3; ++d) {
            const double w = chain(c, d).k_m() * a[d];
            for (int k2 = 0; k2 < node_dof(ne.node); ++k2) g[k2] -= ne.blk[d][k2] * w;
          }
          add_v(ne.node, g);
        }
        for (int d = 0; d < 3; ++d) {
          const GKChain& ch = chain(c, d);
          const int m = ch.internal_count();
          if (m == 0 || a[d] == 0.0) continue;
          const std::vector<double>& dzdu = rates[c.law][d == 0 ? 0 : 1].dzdu;
          const std::int64_t base = 2 * nd + dir_offset(c, d);
          for (int i = 0; i < m; ++i) add(base + i, dzdu[i] * a[d]);
        }
      }
      emit_column();
    }
  }
  // v columns: d(dq/dt)/dv = I, and the diagonal.
  for (std::int64_t k = 0; k < nd; ++k) {
    add(k, 1.0);
    add(nd + k, 0.0);
    emit_column();
  }
  // z columns, contact by contact, chain by chain.
  for (std::size_t ci = 0; ci < contacts_.size(); ++ci) {
    const Contact& c = contacts_[ci];
    if (fric[ci] >= 0) {  // all internal columns of a nonlinear contact, slips included
      const ContactJacobian& F = fj[fric[ci]];
      const ContactJacobian& P = fp[fric[ci]];
      const int m = F.m;
      const std::int64_t base = 2 * nd + c.z_offset;
      for (int j = 0; j < m; ++j) {
        bool force_depends = false;
        for (int d = 0; d < 3; ++d)
          force_depends |= P.df_dz[static_cast<std::size_t>(d) * m + j] != 0.0;
        if (force_depends) {  // dQ/dz_j = -B^T df/dz_j
          for (int e = 0; e < c.entries; ++e) {
            const NodeEntry& ne = c.entry[e];
            double g[6] = {0, 0, 0, 0, 0, 0};
            for (int d = 0; d < 3; ++d)
              for (int k2 = 0; k2 < node_dof(ne.node); ++k2)
                g[k2] -= ne.blk[d][k2] * F.df_dz[static_cast<std::size_t>(d) * m + j];
            add_v(ne.node, g);
          }
        }
        add(base + j, 0.0);  // diagonal
        for (int i = 0; i < m; ++i)
          if (P.dz_dz[static_cast<std::size_t>(i) * m + j] != 0.0)
            add(base + i, F.dz_dz[static_cast<std::size_t>(i) * m + j]);
        emit_column();
      }
      continue;
    }
    for (int d = 0; d < 3; ++d) {
      const GKChain& ch = chain(c, d);
      const int m = ch.internal_count();
      if (m == 0) continue;
      const std::vector<double>& dzdz = rates[c.law][d == 0 ? 0 : 1].dzdz;
      const std::int64_t base = 2 * nd + dir_offset(c, d);
      for (int j = 0; j < m; ++j) {
        // df_d/dz_j = -k_m  =>  dQ/dz_j = -blk^T (-k_m) = k_m blk^T.
        for (int e = 0; e < c.entries; ++e) {
          const NodeEntry& ne = c.entry[e];
          double g[6] = {0, 0, 0, 0, 0, 0};
          for (int k2 = 0; k2 < node_dof(ne.node); ++k2) g[k2] = ch.k_m() * ne.blk[d][k2];
          add_v(ne.node, g);
        }
        add(base + j, 0.0);  // diagonal
        for (int i = 0; i < m; ++i) add(base + i, dzdz[static_cast<std::size_t>(i) * m + j]);
        emit_column();
      }
    }
  }
}

}  // namespace vedem
