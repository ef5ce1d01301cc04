#include "vedem/integrate/frequency_solver.hpp"

#include <cholmod.h>

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "vedem/core/error.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/integrate/amg_solver.hpp"
#include "vedem/integrate/particle_near_null_space.hpp"

namespace vedem {

using cd = std::complex<double>;
using SpMat = Eigen::SparseMatrix<cd, Eigen::ColMajor, int>;

void FrequencySolverOptions::validate() const {
  require_positive_finite("rtol", rtol);
  if (rtol >= 1.0) throw Error("rtol = " + format_value(rtol) + " must be below 1");
  if (reuse_max_iterations < 1)
    throw Error("reuse_max_iterations = " + std::to_string(reuse_max_iterations) +
                " must be at least 1");
  if (max_refinement_steps < 0)
    throw Error("max_refinement_steps = " + std::to_string(max_refinement_steps) +
                " must not be negative");
  if (max_iterations < 1)
    throw Error("max_iterations = " + std::to_string(max_iterations) + " must be at least 1");
  if (restart < 1) throw Error("restart = " + std::to_string(restart) + " must be at least 1");
}

namespace {

// Each free node's neighbours through its contacts, sorted and unique: every neighbour and the
// node itself (full), or only the neighbours of a higher index (higher_only).
std::vector<std::vector<int>> node_neighbours(const DemSystem& sys, bool higher_only) {
  const int nodes = static_cast<int>(sys.dof() / 6);
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(nodes));
  if (!higher_only)
    for (int node = 0; node < nodes; ++node) adj[static_cast<std::size_t>(node)].push_back(node);
  for (const auto& c : sys.contacts()) {
    if (c.entries != 2) continue;
    const int a = c.entry[0].node, b = c.entry[1].node;
    if (a == b)
      throw Error("frequency solver: a contact joins node " + std::to_string(a) +
                  " to itself (internal)");
    adj[static_cast<std::size_t>(std::min(a, b))].push_back(std::max(a, b));
    if (!higher_only) adj[static_cast<std::size_t>(std::max(a, b))].push_back(std::min(a, b));
  }
  for (auto& l : adj) {
    std::sort(l.begin(), l.end());
    l.erase(std::unique(l.begin(), l.end()), l.end());
  }
  return adj;
}

}  // namespace

void FrequencySolver::set_inertia_scale(double scale) {
  require_positive_finite("FrequencySolver inertia scale", scale);
  inertia_scale_ = scale;
}

struct FrequencySolver::Impl {
  // Where P(w) is assembled: nowhere (the LU needs only its diagonal, for the scaling), its
  // lower triangle here (CHOLMOD), or the whole of it in the multigrid's matrix (amg).
  enum class PStorage { none, lower, full };
  PStorage p_storage = PStorage::none;
  // A(w) itself is never stored for the Krylov method: it is applied contact by contact
  // (apply_A), 72 multiplications a contact and no matrix (the complex matrix took 20 bytes for
  // each of ~170 entries a contact).
  // lower: P's lower triangle (CSC, 64-bit indices as CHOLMOD takes it). Column j = 6 node + k
  // holds first the rows of the node's own 6x6 block from j down (6 - k entries, the diagonal
  // first), then 6 rows for each neighbouring node of a higher index, in increasing order.
  CscMatrix lower;
  // amg: P's full pattern in compressed rows, handed to the multigrid (which keeps the only
  // copy) and written there in place at each set-up (AmgSolver::assign): row 6 node + k holds 6
  // columns for each node of the node's sorted neighbour list, itself included. Kept here: the row
  // pointers, each node's own place in its list, and per contact each node's place of the other.
  CsrPattern full;
  std::vector<std::int64_t> full_row_ptr;
  std::vector<int> self_rank;
  std::vector<std::array<int, 2>> pair_rank;
  std::vector<double> p_diag;  // diag(P) at the last assembly (every storage)
  // Per contact with two node entries: the rank of the higher node among the lower node's
  // higher neighbours (the block's place in the lower node's columns); -1 for one entry.
  std::vector<int> upper_rank;
  struct MassEntry {
    int row, col;  // free DOF indices, in one node's block
    double m;      // [kg] or [kg m^2]
  };
  std::vector<MassEntry> mass;  // the nonzero entries of M
  Eigen::VectorXcd rhs;
  std::vector<std::array<cd, 3>> kstar;  // per contact (n, t1, t2) at the last assembly
  double w2 = 0.0;                       // w^2 times the inertia scale (0 without inertia)
  Eigen::VectorXd d;                     // Jacobi scaling diag(P)^-1/2
  // LU only (the reference method, built on first use): A(w) on its full pattern, and for each
  // contact the positions in K.valuePtr() of its block entries, in the order (entry a, entry b,
  // dof ka, dof kb); the slot of every mass entry.
  SpMat K;
  bool k_built = false;
  std::vector<std::vector<int>> slots;
  std::vector<int> mass_slot;
  Eigen::SparseLU<SpMat, Eigen::COLAMDOrdering<int>> lu;
  bool lu_analysed = false;
  // CHOLMOD (64-bit indices): a copy of `lower` and its factor
  cholmod_common cm;
  cholmod_sparse* Pl = nullptr;
  cholmod_factor* L = nullptr;
  bool factored = false;  // the preconditioner holds P of the last factored frequency
  double shift = 0.0;     // relative diagonal shift that made P definite (0: none needed)
  cholmod_dense *B = nullptr, *X = nullptr, *Y = nullptr, *E = nullptr;
  // amg: the multigrid on P, and scratch for its applies.
  std::unique_ptr<AmgSolver> amg;
  std::vector<double> amg_r, amg_z;
  Impl() {
    cholmod_l_start(&cm);
    cm.print = 0;  // a non-definite P is handled (shifted), not printed
  }
  ~Impl() {
    if (B) cholmod_l_free_dense(&B, &cm);
    if (X) cholmod_l_free_dense(&X, &cm);
    if (Y) cholmod_l_free_dense(&Y, &cm);
    if (E) cholmod_l_free_dense(&E, &cm);
    if (L) cholmod_l_free_factor(&L, &cm);
    if (Pl) cholmod_l_free_sparse(&Pl, &cm);
    cholmod_l_finish(&cm);
  }
  // Position in lower.values of P's entry (row 6 r_node + kr, column 6 c_node + kc), r_node >=
  // c_node; rank: upper_rank of the pair (unused on the diagonal block, where kr >= kc).
  std::int64_t diagonal_block_pos(std::int64_t c_dof0, int kr, int kc) const {
    return lower.col_ptr[static_cast<std::size_t>(c_dof0 + kc)] + (kr - kc);
  }
  std::int64_t off_block_pos(std::int64_t c_dof0, int rank, int kr, int kc) const {
    return lower.col_ptr[static_cast<std::size_t>(c_dof0 + kc)] + (6 - kc) + 6 * rank + kr;
  }
  // Position in the full pattern of P's entry (row 6 a + ka, column 6 b + kb), rank: b's place
  // in a's neighbour list.
  std::int64_t full_pos(std::int64_t a_dof0, int rank, int ka, int kb) const {
    return full_row_ptr[static_cast<std::size_t>(a_dof0 + ka)] + 6 * rank + kb;
  }
  // y = A(w) x at the last assembly: sum_c B_c^T K*_c B_c x - w^2 M x.
  void apply_A(const DemSystem& sys, const cd* x, cd* y) const {
    const std::int64_t n = rhs.size();
    std::fill(y, y + n, cd(0.0));
    const auto& contacts = sys.contacts();
    for (std::size_t ci = 0; ci < contacts.size(); ++ci) {
      const auto& c = contacts[ci];
      cd u[3] = {0.0, 0.0, 0.0};
      for (int a = 0; a < c.entries; ++a) {
        const cd* xa = x + sys.node_offset(c.entry[a].node);
        for (int dd = 0; dd < 3; ++dd)
          for (int k = 0; k < 6; ++k) u[dd] += c.entry[a].blk[dd][k] * xa[k];
      }
      for (int dd = 0; dd < 3; ++dd) u[dd] *= kstar[ci][dd];
      for (int a = 0; a < c.entries; ++a) {
        cd* ya = y + sys.node_offset(c.entry[a].node);
        for (int k = 0; k < 6; ++k)
          ya[k] += c.entry[a].blk[0][k] * u[0] + c.entry[a].blk[1][k] * u[1] +
                   c.entry[a].blk[2][k] * u[2];
      }
    }
    if (w2 != 0.0)
      for (const auto& e : mass) y[e.row] -= w2 * e.m * x[e.col];
  }
  // z = P^-1 r (complex r, real P: the real and imaginary parts as two right-hand sides).
  void precondition(const Eigen::VectorXcd& r, Eigen::VectorXcd& z) {
    const Eigen::Index n = r.size();
    if (amg) {
      z.resize(n);
      amg_r.resize(static_cast<std::size_t>(n));
      amg_z.resize(static_cast<std::size_t>(n));
      for (int part = 0; part < 2; ++part) {
        for (Eigen::Index i = 0; i < n; ++i) amg_r[i] = part == 0 ? r[i].real() : r[i].imag();
        amg->precondition(amg_r.data(), amg_z.data());
        for (Eigen::Index i = 0; i < n; ++i)
          z[i] = part == 0 ? cd(amg_z[i], 0.0) : cd(z[i].real(), amg_z[i]);
      }
      return;
    }
    double* b = static_cast<double*>(B->x);
    for (Eigen::Index i = 0; i < n; ++i) {
      b[i] = r[i].real();
      b[n + i] = r[i].imag();
    }
    if (!cholmod_l_solve2(CHOLMOD_A, L, B, nullptr, &X, nullptr, &Y, &E, &cm))
      throw Error("frequency solver: CHOLMOD solve failed (status " + std::to_string(cm.status) +
                  ")");
    const double* x = static_cast<const double*>(X->x);
    z.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) z[i] = cd(x[i], x[n + i]);
  }
};

FrequencySolver::FrequencySolver(const DemSystem& system, bool inertia,
                                 const FrequencySolverOptions& options)
    : sys_(system), inertia_(inertia), options_(options), impl_(std::make_unique<Impl>()) {
  options_.validate();
  system.require_linear("the frequency-domain solver");
  if (system.plate_node() >= 0)
    throw Error(
        "the frequency-domain solver needs a prescribed plate (the test drives its motion)");
  Impl& im = *impl_;
  if (options_.method == FrequencyMethod::krylov)
    im.p_storage = options_.preconditioner == FrequencyPreconditioner::amg ? Impl::PStorage::full
                                                                           : Impl::PStorage::lower;
  if (im.p_storage == Impl::PStorage::full) build_full_pattern();
  if (im.p_storage == Impl::PStorage::lower) build_lower_pattern();
  for (int node = 0; node < system.free_particles(); ++node) {
    const auto M = system.mass_block(node);
    const int o = static_cast<int>(system.node_offset(node));
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c)
        if (M[r * 6 + c] != 0.0) im.mass.push_back({o + r, o + c, M[r * 6 + c]});
  }
  im.rhs.resize(system.dof());
}

// P's lower pattern (direct preconditioner) from each node's sorted list of higher neighbours.
void FrequencySolver::build_lower_pattern() {
  Impl& im = *impl_;
  const DemSystem& system = sys_;
  const std::int64_t n = system.dof();
  const int nodes = static_cast<int>(n / 6);
  std::vector<std::vector<int>> higher = node_neighbours(system, /*higher_only=*/true);
  CscMatrix& lower = im.lower;
  lower.rows = lower.cols = n;
  lower.col_ptr.assign(static_cast<std::size_t>(n) + 1, 0);
  std::int64_t nnz = 0;
  for (int node = 0; node < nodes; ++node) {
    const auto& l = higher[static_cast<std::size_t>(node)];
    for (int k = 0; k < 6; ++k) {
      nnz += (6 - k) + 6 * static_cast<std::int64_t>(l.size());
      lower.col_ptr[static_cast<std::size_t>(6 * node + k) + 1] = nnz;
    }
  }
  if (2 * nnz - n > std::numeric_limits<int>::max())
    throw Error("frequency solver: " + std::to_string(2 * nnz - n) +
                " matrix nonzeros exceed the 32-bit index range");
  lower.row_ind.resize(static_cast<std::size_t>(nnz));
  for (int node = 0; node < nodes; ++node)
    for (int k = 0; k < 6; ++k) {
      std::int64_t t = lower.col_ptr[static_cast<std::size_t>(6 * node + k)];
      for (int r = k; r < 6; ++r) lower.row_ind[static_cast<std::size_t>(t++)] = 6 * node + r;
      for (int nb : higher[static_cast<std::size_t>(node)])
        for (int r = 0; r < 6; ++r)
          lower.row_ind[static_cast<std::size_t>(t++)] = 6 * static_cast<std::int64_t>(nb) + r;
    }
  lower.values.assign(static_cast<std::size_t>(nnz), 0.0);
  im.upper_rank.assign(system.contacts().size(), -1);
  for (std::size_t ci = 0; ci < system.contacts().size(); ++ci) {
    const auto& c = system.contacts()[ci];
    if (c.entries != 2) continue;
    const int a = std::min(c.entry[0].node, c.entry[1].node);
    const int b = std::max(c.entry[0].node, c.entry[1].node);
    const auto& l = higher[static_cast<std::size_t>(a)];
    im.upper_rank[ci] = static_cast<int>(std::lower_bound(l.begin(), l.end(), b) - l.begin());
  }
  higher = {};
}

// P's full pattern (amg) from each node's sorted list of neighbours, itself included.
void FrequencySolver::build_full_pattern() {
  Impl& im = *impl_;
  const std::int64_t n = sys_.dof();
  const int nodes = static_cast<int>(n / 6);
  const std::vector<std::vector<int>> adj = node_neighbours(sys_, /*higher_only=*/false);
  CsrPattern& p = im.full;
  p.rows = n;
  p.row_ptr.assign(static_cast<std::size_t>(n) + 1, 0);
  std::int64_t nnz = 0;
  for (int node = 0; node < nodes; ++node) {
    const auto& l = adj[static_cast<std::size_t>(node)];
    for (int k = 0; k < 6; ++k) {
      nnz += 6 * static_cast<std::int64_t>(l.size());
      p.row_ptr[static_cast<std::size_t>(6 * node + k) + 1] = nnz;
    }
  }
  if (nnz > std::numeric_limits<int>::max())
    throw Error("frequency solver: " + std::to_string(nnz) +
                " matrix nonzeros exceed the 32-bit index range");
  p.col.resize(static_cast<std::size_t>(nnz));
  im.self_rank.resize(static_cast<std::size_t>(nodes));
  for (int node = 0; node < nodes; ++node) {
    const auto& l = adj[static_cast<std::size_t>(node)];
    im.self_rank[static_cast<std::size_t>(node)] =
        static_cast<int>(std::lower_bound(l.begin(), l.end(), node) - l.begin());
    for (int k = 0; k < 6; ++k) {
      std::int64_t t = p.row_ptr[static_cast<std::size_t>(6 * node + k)];
      for (int nb : l)
        for (int c = 0; c < 6; ++c) p.col[static_cast<std::size_t>(t++)] = 6 * nb + c;
    }
  }
  im.pair_rank.assign(sys_.contacts().size(), {-1, -1});
  for (std::size_t ci = 0; ci < sys_.contacts().size(); ++ci) {
    const auto& c = sys_.contacts()[ci];
    if (c.entries != 2) continue;
    for (int e = 0; e < 2; ++e) {
      const auto& l = adj[static_cast<std::size_t>(c.entry[e].node)];
      im.pair_rank[ci][e] =
          static_cast<int>(std::lower_bound(l.begin(), l.end(), c.entry[1 - e].node) - l.begin());
    }
  }
  im.full_row_ptr = p.row_ptr;
}

// The complex matrix A(w) on its full pattern, for the LU: the 6x6 blocks of every pair of nodes
// sharing a contact and the mass blocks, built from the nodes' sorted neighbour lists straight
// into the compressed arrays (a list of (row, column) triplets would hold 24 bytes for each of 144
// entries a contact before the matrix exists).
void FrequencySolver::build_complex_matrix() {
  Impl& im = *impl_;
  const int n = static_cast<int>(sys_.dof());
  std::vector<std::vector<int>> adj = node_neighbours(sys_, /*higher_only=*/false);
  std::int64_t nnz = 0;
  for (const auto& l : adj) nnz += 36 * static_cast<std::int64_t>(l.size());
  SpMat& K = im.K;
  K.resize(n, n);
  K.resizeNonZeros(static_cast<Eigen::Index>(nnz));
  {
    int* outer = K.outerIndexPtr();
    int* inner = K.innerIndexPtr();
    int t = 0;
    for (int col = 0; col < n; ++col) {
      outer[col] = t;
      // Column col's rows: every neighbour of its node (symmetric lists), 6 DOFs each, in order.
      for (int nb : adj[static_cast<std::size_t>(col / 6)])
        for (int k = 0; k < 6; ++k) inner[t++] = 6 * nb + k;
    }
    outer[n] = t;
  }
  adj = {};
  auto slot = [&K](int r, int col) {
    const int* begin = K.innerIndexPtr() + K.outerIndexPtr()[col];
    const int* end = K.innerIndexPtr() + K.outerIndexPtr()[col + 1];
    const int* it = std::lower_bound(begin, end, r);
    if (it == end || *it != r)
      throw Error("frequency solver: entry missing from the pattern (internal)");
    return static_cast<int>(it - K.innerIndexPtr());
  };
  im.slots.resize(sys_.contacts().size());
  for (std::size_t ci = 0; ci < sys_.contacts().size(); ++ci) {
    const auto& c = sys_.contacts()[ci];
    auto& sl = im.slots[ci];
    for (int a = 0; a < c.entries; ++a)
      for (int b = 0; b < c.entries; ++b)
        for (int ka = 0; ka < 6; ++ka)
          for (int kb = 0; kb < 6; ++kb)
            sl.push_back(slot(static_cast<int>(sys_.node_offset(c.entry[a].node)) + ka,
                              static_cast<int>(sys_.node_offset(c.entry[b].node)) + kb));
  }
  for (const auto& e : im.mass) im.mass_slot.push_back(slot(e.row, e.col));
  im.k_built = true;
}

// A(w)'s values at the last assembly (kstar, w2) on the full pattern.
void FrequencySolver::assemble_complex_matrix() {
  Impl& im = *impl_;
  if (!im.k_built) build_complex_matrix();
  cd* kv = im.K.valuePtr();
  std::fill(kv, kv + im.K.nonZeros(), cd(0.0));
  for (std::size_t ci = 0; ci < sys_.contacts().size(); ++ci) {
    const auto& c = sys_.contacts()[ci];
    const auto& sl = im.slots[ci];
    int idx = 0;
    for (int a = 0; a < c.entries; ++a)
      for (int b = 0; b < c.entries; ++b)
        for (int ka = 0; ka < 6; ++ka)
          for (int kb = 0; kb < 6; ++kb) {
            cd v = 0.0;
            for (int dd = 0; dd < 3; ++dd)
              v += c.entry[a].blk[dd][ka] * c.entry[b].blk[dd][kb] * im.kstar[ci][dd];
            kv[sl[idx++]] += v;
          }
  }
  for (std::size_t t = 0; t < im.mass.size(); ++t) kv[im.mass_slot[t]] -= im.w2 * im.mass[t].m;
}

FrequencySolver::~FrequencySolver() = default;

std::int64_t FrequencySolver::matrix_nonzeros() const {
  const Impl& im = *impl_;
  if (im.p_storage == Impl::PStorage::full) return im.full_row_ptr.back();
  if (im.p_storage == Impl::PStorage::lower) return 2 * im.lower.col_ptr.back() - im.lower.rows;
  return im.K.nonZeros();  // the LU's matrix (0 before the first solve)
}

// kstar per contact, the right-hand side, diag(P) and the Jacobi scaling from it, and P's lower
// triangle for CHOLMOD (the multigrid's set-up writes the whole of P, the LU needs none of it).
void FrequencySolver::assemble(double omega) {
  Impl& im = *impl_;
  const std::int64_t n = sys_.dof();
  std::vector<double>& pv = im.lower.values;
  std::fill(pv.begin(), pv.end(), 0.0);
  im.p_diag.assign(static_cast<std::size_t>(n), 0.0);
  Eigen::VectorXcd& rhs = im.rhs;
  rhs.setZero(n);
  auto& kstar = im.kstar;
  kstar.resize(sys_.contacts().size());
  // Complex stiffnesses once per law (direction n, t).
  std::vector<std::array<cd, 2>> law_k(sys_.laws().size());
  for (std::size_t l = 0; l < sys_.laws().size(); ++l)
    law_k[l] = {sys_.laws()[l].normal.stiffness(omega), sys_.laws()[l].tangential.stiffness(omega)};
  for (std::size_t ci = 0; ci < sys_.contacts().size(); ++ci) {
    const auto& c = sys_.contacts()[ci];
    const cd kn = law_k[c.law][0], kt = law_k[c.law][1];
    kstar[ci] = {kn, kt, kt};
    const double mag[3] = {std::abs(kn), std::abs(kt), std::abs(kt)};
    for (int a = 0; a < c.entries; ++a) {
      const auto& e = c.entry[a];
      const std::int64_t o = sys_.node_offset(e.node);
      for (int k = 0; k < 6; ++k) {
        double p = 0.0;
        for (int dd = 0; dd < 3; ++dd) p += e.blk[dd][k] * e.blk[dd][k] * mag[dd];
        im.p_diag[static_cast<std::size_t>(o + k)] += p;
      }
    }
    if (im.p_storage == Impl::PStorage::lower) {
      // P's lower triangle: each entry's own diagonal block (rows kr >= kc), and the block of
      // the higher node's rows in the lower node's columns.
      for (int a = 0; a < c.entries; ++a) {
        const auto& e = c.entry[a];
        const std::int64_t o = sys_.node_offset(e.node);
        for (int kc = 0; kc < 6; ++kc)
          for (int kr = kc; kr < 6; ++kr) {
            double p = 0.0;
            for (int dd = 0; dd < 3; ++dd) p += e.blk[dd][kr] * e.blk[dd][kc] * mag[dd];
            pv[static_cast<std::size_t>(im.diagonal_block_pos(o, kr, kc))] += p;
          }
      }
      if (c.entries == 2) {
        const int lo = c.entry[0].node < c.entry[1].node ? 0 : 1;
        const auto& el = c.entry[lo];
        const auto& eh = c.entry[1 - lo];
        const std::int64_t o = sys_.node_offset(el.node);
        for (int kc = 0; kc < 6; ++kc)
          for (int kr = 0; kr < 6; ++kr) {
            double p = 0.0;
            for (int dd = 0; dd < 3; ++dd) p += eh.blk[dd][kr] * el.blk[dd][kc] * mag[dd];
            pv[static_cast<std::size_t>(im.off_block_pos(o, im.upper_rank[ci], kr, kc))] += p;
          }
      }
    }
    for (int a = 0; a < c.entries; ++a)
      for (int ka = 0; ka < 6; ++ka) {
        cd v = 0.0;
        for (int dd = 0; dd < 3; ++dd) v += c.entry[a].blk[dd][ka] * kstar[ci][dd] * c.b[dd];
        rhs[sys_.node_offset(c.entry[a].node) + ka] -= v;
      }
  }
  im.w2 = inertia_ ? omega * omega * inertia_scale_ : 0.0;
  if (im.w2 != 0.0)
    for (const auto& e : im.mass) {
      if (e.row == e.col) im.p_diag[static_cast<std::size_t>(e.row)] += im.w2 * e.m;
      if (im.p_storage == Impl::PStorage::lower && e.row >= e.col) {
        const std::int64_t o = e.col / 6 * 6;
        pv[static_cast<std::size_t>(im.diagonal_block_pos(o, e.row - o, e.col - o))] += im.w2 * e.m;
      }
    }
  im.d.resize(n);
  for (std::int64_t i = 0; i < n; ++i) {
    const double pii = im.p_diag[static_cast<std::size_t>(i)];
    if (!(pii > 0.0))
      throw Error("frequency solver: degree of freedom " + std::to_string(i) +
                  " of free particle " + std::to_string(i / 6) + " has no stiffness (P_ii = " +
                  format_value(pii) + " must be positive: a particle without contacts)");
    im.d[i] = 1.0 / std::sqrt(pii);
  }
}

// The whole of P(w) at the last assembly, both triangles, in the full pattern's order (amg), with
// the diagonal times 1 + shift.
void FrequencySolver::write_full_preconditioner(double* v) const {
  const Impl& im = *impl_;
  for (std::size_t ci = 0; ci < sys_.contacts().size(); ++ci) {
    const auto& c = sys_.contacts()[ci];
    const double mag[3] = {std::abs(im.kstar[ci][0]), std::abs(im.kstar[ci][1]),
                           std::abs(im.kstar[ci][2])};
    for (int a = 0; a < c.entries; ++a)
      for (int b = 0; b < c.entries; ++b) {
        const auto& ea = c.entry[a];
        const auto& eb = c.entry[b];
        const std::int64_t o = sys_.node_offset(ea.node);
        const int rank = a == b ? im.self_rank[static_cast<std::size_t>(ea.node)]
                                : im.pair_rank[ci][static_cast<std::size_t>(a)];
        for (int ka = 0; ka < 6; ++ka)
          for (int kb = 0; kb < 6; ++kb) {
            double p = 0.0;
            for (int dd = 0; dd < 3; ++dd) p += ea.blk[dd][ka] * eb.blk[dd][kb] * mag[dd];
            v[im.full_pos(o, rank, ka, kb)] += p;
          }
      }
  }
  if (im.w2 != 0.0)
    for (const auto& e : im.mass) {
      const std::int64_t o = e.row / 6 * 6;
      v[im.full_pos(o, im.self_rank[static_cast<std::size_t>(e.row / 6)],
                    static_cast<int>(e.row - o), static_cast<int>(e.col - o))] += im.w2 * e.m;
    }
  if (im.shift != 0.0) {
    const std::int64_t n = sys_.dof();
    for (std::int64_t i = 0; i < n; ++i) {
      const std::int64_t node0 = i / 6 * 6;
      v[im.full_pos(node0, im.self_rank[static_cast<std::size_t>(i / 6)],
                    static_cast<int>(i - node0), static_cast<int>(i - node0))] *= 1.0 + im.shift;
    }
  }
}

double FrequencySolver::scaled_residual() const {
  const Eigen::Index n = impl_->rhs.size();
  Eigen::VectorXcd r(n);
  impl_->apply_A(sys_, q_.data(), r.data());
  r = (r - impl_->rhs).cwiseProduct(impl_->d);
  const double bn = impl_->rhs.cwiseProduct(impl_->d).norm();
  return bn > 0.0 ? r.norm() / bn : r.norm();
}

void FrequencySolver::solve_lu(FrequencyResult& out) {
  const auto t0 = std::chrono::steady_clock::now();
  assemble_complex_matrix();
  if (!impl_->lu_analysed) {
    impl_->lu.analyzePattern(impl_->K);
    impl_->lu_analysed = true;
  }
  impl_->lu.factorize(impl_->K);
  if (impl_->lu.info() != Eigen::Success)
    throw Error("frequency-domain LU failed at omega = " + format_value(out.omega_rad_s) +
                " rad/s: " + impl_->lu.lastErrorMessage());
  out.factor_s += seconds_since(t0);
  out.factor_nonzeros = static_cast<double>(impl_->lu.nnzL() + impl_->lu.nnzU());
  const auto t1 = std::chrono::steady_clock::now();
  Eigen::VectorXcd Q = impl_->lu.solve(impl_->rhs);
  q_.assign(Q.data(), Q.data() + Q.size());
  // Iterative refinement: the LU's own backward error grows with the conditioning (measured up to
  // 6e-10 on a mixed-law specimen at 1e-3 Hz), a few corrections bring it to rtol.
  for (out.refinement_steps = 0; out.refinement_steps < options_.max_refinement_steps;
       ++out.refinement_steps) {
    if (scaled_residual() <= options_.rtol) break;
    const Eigen::VectorXcd r = impl_->rhs - impl_->K * Q;
    Q += impl_->lu.solve(r);
    q_.assign(Q.data(), Q.data() + Q.size());
  }
  out.solve_s += seconds_since(t1);
  out.method = "lu";
}

// CHOLMOD Cholesky of P at the frequency of the last assembly (pattern analysed once).
void FrequencySolver::factor_preconditioner(FrequencyResult& out) {
  Impl& im = *impl_;
  const Eigen::Index n = im.rhs.size();
  const auto t0 = std::chrono::steady_clock::now();
  if (options_.preconditioner == FrequencyPreconditioner::amg) {
    factor_multigrid(out);
    return;
  }
  cholmod_common* cm = &im.cm;
  const CscMatrix& lower = im.lower;
  if (!im.Pl) {
    im.Pl = cholmod_l_allocate_sparse(n, n, lower.nnz(), 1, 1, -1, CHOLMOD_REAL, cm);
    if (!im.Pl) throw Error("frequency solver: CHOLMOD could not allocate P");
    std::copy(lower.col_ptr.begin(), lower.col_ptr.end(), static_cast<std::int64_t*>(im.Pl->p));
    std::copy(lower.row_ind.begin(), lower.row_ind.end(), static_cast<std::int64_t*>(im.Pl->i));
  }
  double* px = static_cast<double*>(im.Pl->x);
  const auto* pp = static_cast<const std::int64_t*>(im.Pl->p);
  if (!im.L) {
    std::copy(lower.values.begin(), lower.values.end(), px);
    im.L = cholmod_l_analyze(im.Pl, cm);
    if (!im.L)
      throw Error("frequency solver: CHOLMOD analysis failed (status " +
                  std::to_string(cm->status) + ")");
    im.B = cholmod_l_allocate_dense(n, 2, n, CHOLMOD_REAL, cm);
    if (!im.B) throw Error("frequency solver: CHOLMOD could not allocate the right-hand sides");
  }
  // P is singular when the assembly has zero-energy modes (B x = 0: e.g. the counter-rotating
  // "gear" modes of a cubic array, which no contact resists). A then is singular too, but
  // consistently so (rhs is orthogonal to null(B)); such modes carry no reaction. P is then made
  // definite by a diagonal shift P + eps diag(P), eps from 1e-14 up by 100x until CHOLMOD accepts
  // it (kept for the next frequency); GMRES corrects for it.
  for (;;) {
    std::copy(lower.values.begin(), lower.values.end(), px);
    for (Eigen::Index j = 0; j < n; ++j)
      px[pp[j]] *= 1.0 + im.shift;  // first lower entry = diagonal
    cholmod_l_factorize(im.Pl, im.L, cm);
    if (cm->status != CHOLMOD_NOT_POSDEF) break;
    im.shift = im.shift == 0.0 ? 1e-14 : 100.0 * im.shift;
    if (im.shift > 1e-4)
      throw Error("frequency solver: P is not positive definite at omega = " +
                  format_value(out.omega_rad_s) +
                  " rad/s even with a diagonal shift of 1e-4 (column " +
                  std::to_string(im.L->minor) + ")");
  }
  if (cm->status < 0)
    throw Error("frequency solver: CHOLMOD factorization failed (status " +
                std::to_string(cm->status) + ")");
  out.preconditioner_shift = im.shift;
  out.factor_s += seconds_since(t0);
  out.factor_nonzeros = cm->lnz;
  im.factored = true;
  ++factorizations_;
}

// The multigrid on P at the frequency of the last assembly: built once on P's full pattern (which
// it keeps), P written into its matrix in place at each set-up; shifted like the factor when P is
// singular (a zero pivot on the coarsest level fails the set-up).
void FrequencySolver::factor_multigrid(FrequencyResult& out) {
  Impl& im = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  if (!im.amg) {
    const ParticleNearNullSpace ns = particle_near_null_space(sys_);
    im.amg = std::make_unique<AmgSolver>(std::move(im.full), 6, ns.scale, ns.modes,
                                         ParticleNearNullSpace::kModes, AmgOptions{});
    im.full = {};
  }
  for (;;) {
    try {
      im.amg->assign([this](double* v) { write_full_preconditioner(v); });
      im.amg->prepare();
      break;
    } catch (const Error& e) {
      im.shift = im.shift == 0.0 ? 1e-14 : 100.0 * im.shift;
      if (im.shift > 1e-4)
        throw Error("frequency solver: multigrid cannot precondition P at omega = " +
                    format_value(out.omega_rad_s) + " rad/s even with a diagonal shift of 1e-4 (" +
                    e.what() + ")");
    }
  }
  out.preconditioner_shift = im.shift;
  out.factor_s += seconds_since(t0);
  out.factor_nonzeros = 0.0;
  im.factored = true;
  ++factorizations_;
}

// Restarted GMRES, right-preconditioned, on the scaled system (D A D) x = D rhs, Q = D x, with the
// preconditioner D P D (applied as D^-1 P^-1 D^-1). Complex Givens rotations; classical
// Gram-Schmidt done twice (orthogonal to round-off, which a 1e-12 residual needs).
bool FrequencySolver::gmres(FrequencyResult& out, int max_iterations) {
  Impl& im = *impl_;
  const Eigen::Index n = im.rhs.size();
  const auto t1 = std::chrono::steady_clock::now();
  const Eigen::VectorXd& d = im.d;
  const Eigen::VectorXcd b = im.rhs.cwiseProduct(d);
  const double bnorm = b.norm();
  Eigen::VectorXcd x = Eigen::VectorXcd::Zero(n);  // scaled unknown, Q = D x
  if (bnorm == 0.0) {
    q_.assign(n, cd(0.0));
    out.relative_residual = 0.0;
    out.krylov_converged = true;
    out.solve_s += seconds_since(t1);
    return true;
  }
  // Operators on scaled vectors.
  Eigen::VectorXcd tmp(n), z(n);
  auto apply_A = [&](const Eigen::VectorXcd& v, Eigen::VectorXcd& w) {
    tmp = v.cwiseProduct(d);
    w.resize(n);
    im.apply_A(sys_, tmp.data(), w.data());
    w = w.cwiseProduct(d);
  };
  auto apply_Minv = [&](const Eigen::VectorXcd& v, Eigen::VectorXcd& w) {
    tmp = v.cwiseQuotient(d);
    im.precondition(tmp, w);
    w = w.cwiseQuotient(d);
  };
  const int m = std::min<int>(options_.restart, max_iterations);
  std::vector<Eigen::VectorXcd> V;
  Eigen::MatrixXcd H = Eigen::MatrixXcd::Zero(m + 1, m);
  std::vector<double> cs(m);
  std::vector<cd> sn(m);
  Eigen::VectorXcd g(m + 1);
  Eigen::VectorXcd r = b;  // x = 0
  double rnorm = bnorm;
  int total = 0;
  bool converged = false;
  while (total < max_iterations) {
    V.resize(1);
    V[0] = r / rnorm;
    g.setZero();
    g[0] = rnorm;
    H.setZero();
    int j = 0;
    for (; j < m && total < max_iterations; ++j) {
      ++total;
      Eigen::VectorXcd w(n);
      apply_Minv(V[j], z);
      apply_A(z, w);
      for (int pass = 0; pass < 2; ++pass)
        for (int i = 0; i <= j; ++i) {
          const cd h = V[i].dot(w);  // conj(V_i)^T w
          H(i, j) += h;
          w -= h * V[i];
        }
      const double hn = w.norm();
      H(j + 1, j) = hn;
      for (int i = 0; i < j; ++i) {
        const cd t = cs[i] * H(i, j) + sn[i] * H(i + 1, j);
        H(i + 1, j) = -std::conj(sn[i]) * H(i, j) + cs[i] * H(i + 1, j);
        H(i, j) = t;
      }
      const cd a = H(j, j);
      const double nu = std::hypot(std::abs(a), hn);
      if (std::abs(a) == 0.0) {
        cs[j] = 0.0;
        sn[j] = 1.0;
      } else {
        cs[j] = std::abs(a) / nu;
        sn[j] = (a / std::abs(a)) * hn / nu;
      }
      H(j, j) = cs[j] * a + sn[j] * hn;
      H(j + 1, j) = 0.0;
      g[j + 1] = -std::conj(sn[j]) * g[j];
      g[j] = cs[j] * g[j];
      if (hn > 0.0) V.push_back(w / hn);
      // Stop a little below the tolerance so that the recomputed residual passes too.
      if (std::abs(g[j + 1]) <= 0.5 * options_.rtol * bnorm || hn == 0.0) {
        ++j;
        break;
      }
    }
    // y = H^-1 g (upper triangular j x j), x += M^-1 V y.
    Eigen::VectorXcd y = H.topLeftCorner(j, j).triangularView<Eigen::Upper>().solve(g.head(j));
    Eigen::VectorXcd u = Eigen::VectorXcd::Zero(n);
    for (int i = 0; i < j; ++i) u += y[i] * V[i];
    apply_Minv(u, z);
    x += z;
    apply_A(x, r);
    r = b - r;
    rnorm = r.norm();
    if (rnorm <= options_.rtol * bnorm) {
      converged = true;
      break;
    }
  }
  const Eigen::VectorXcd Q = x.cwiseProduct(d);
  q_.assign(Q.data(), Q.data() + n);
  out.iterations += total;
  out.krylov_converged = converged;
  out.solve_s += seconds_since(t1);
  out.method = "krylov";
  return converged;
}

bool FrequencySolver::solve_krylov(FrequencyResult& out) {
  const bool reuse = options_.reuse_factor && impl_->factored;
  if (!reuse) factor_preconditioner(out);
  out.factor_reused = reuse;
  bool ok = gmres(out, reuse ? std::min(options_.reuse_max_iterations, options_.max_iterations)
                             : options_.max_iterations);
  if (!ok &&
      reuse) {  // the old factor is too far from this frequency's P: factor it and start again
    factor_preconditioner(out);
    out.factor_reused = false;
    ok = gmres(out, options_.max_iterations);
  }
  return ok;
}

FrequencyResult FrequencySolver::solve(double omega) {
  const auto t0 = std::chrono::steady_clock::now();
  require_non_negative_finite("omega_rad_s", omega);
  FrequencyResult out;
  out.omega_rad_s = omega;
  assemble(omega);
  out.assemble_s = seconds_since(t0);
  if (options_.method == FrequencyMethod::lu) {
    solve_lu(out);
  } else if (!solve_krylov(out)) {
    const double reached = scaled_residual();
    if (!options_.lu_fallback)
      throw Error("frequency solver: GMRES did not reach rtol = " + format_value(options_.rtol) +
                  " at omega = " + format_value(omega) +
                  " rad/s within max_iterations = " + std::to_string(options_.max_iterations) +
                  " (scaled residual " + format_value(reached) + ")");
    solve_lu(out);
  }
  out.relative_residual = scaled_residual();
  const Eigen::Map<const Eigen::VectorXcd> Q(q_.data(), static_cast<Eigen::Index>(q_.size()));
  cd R = 0.0;
  for (std::size_t ci = 0; ci < sys_.contacts().size(); ++ci) {
    const auto& c = sys_.contacts()[ci];
    if (c.b[0] == 0.0 && c.b[1] == 0.0 && c.b[2] == 0.0) continue;
    for (int d = 0; d < 3; ++d) {
      cd u = c.b[d];
      for (int a = 0; a < c.entries; ++a)
        for (int ka = 0; ka < 6; ++ka)
          u += c.entry[a].blk[d][ka] * Q[sys_.node_offset(c.entry[a].node) + ka];
      R += c.b[d] * impl_->kstar[ci][d] * u;
    }
  }
  out.plate_stiffness = R;
  out.wall_s = seconds_since(t0);
  return out;
}

}  // namespace vedem
