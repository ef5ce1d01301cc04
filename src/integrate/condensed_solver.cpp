#include "vedem/integrate/condensed_solver.hpp"

#include <cholmod.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <algorithm>
#include <string>

#include "vedem/core/error.hpp"

namespace vedem {

struct CondensedSolver::Chain {
  int n = 0;
  double k_m = 0.0;
  Eigen::VectorXd a;   // dz/du
  Eigen::MatrixXd A;   // dz/dz
  // For the current gamma:
  Eigen::MatrixXd Dinv;  // (I - gamma A)^-1
  Eigen::VectorXd h;     // gamma D^-1 a
  Eigen::RowVectorXd w;  // k_m 1^T D^-1
  double kappa = 0.0;    // k_m (1 - 1^T h)
};

struct CondensedSolver::Cholmod {
  cholmod_common common;
  cholmod_sparse* S = nullptr;  // lower triangle, pattern fixed after the first assembly
  cholmod_factor* L = nullptr;
  // Position in S->x of every term the assembly emits, in emission order (found at the first
  // assembly): a refactorization adds the terms in place instead of rebuilding S from triplets.
  std::vector<std::int64_t> position;
  Cholmod() { cholmod_l_start(&common); }
  ~Cholmod() {
    if (L) cholmod_l_free_factor(&L, &common);
    if (S) cholmod_l_free_sparse(&S, &common);
    cholmod_l_finish(&common);
  }
};

CondensedSolver::CondensedSolver(const DemSystem& system) : sys_(system), chol_(std::make_unique<Cholmod>()) {
  system.require_linear("the condensed linear solver");
  n_ = system.dof();
  if (n_ < 1) throw Error("condensed solver: the system has no degrees of freedom");
  const int nodes = system.free_particles() + (system.plate_node() >= 0 ? 1 : 0);
  for (int node = 0; node < nodes; ++node) mass_.push_back(system.mass_block(node));
  for (const auto& law : system.laws()) {
    for (const GKChain* g : {&law.normal, &law.tangential}) {
      Chain c;
      c.n = g->internal_count();
      c.k_m = g->k_m();
      c.a.resize(c.n);
      c.A.resize(c.n, c.n);
      std::vector<double> du(c.n), dz(static_cast<std::size_t>(c.n) * c.n);
      g->rate_jacobian(du.data(), dz.data());
      for (int i = 0; i < c.n; ++i) {
        c.a[i] = du[i];
        for (int j = 0; j < c.n; ++j) c.A(i, j) = dz[static_cast<std::size_t>(i) * c.n + j];
      }
      chains_.push_back(std::move(c));
    }
  }
}

CondensedSolver::~CondensedSolver() = default;

std::int64_t CondensedSolver::condensed_nonzeros() const {
  return chol_->S ? static_cast<std::int64_t>(static_cast<const std::int64_t*>(chol_->S->p)[n_]) : 0;
}

double CondensedSolver::factor_nonzeros() const {
  return chol_->common.lnz;
}

void CondensedSolver::factor(double gamma) {
  require_positive_finite("gamma", gamma);
  gamma_ = gamma;
  for (std::size_t k = 0; k < chains_.size(); ++k) {
    Chain& c = chains_[k];
    if (c.n == 0) {
      c.kappa = c.k_m;
      continue;
    }
    const Eigen::MatrixXd D = Eigen::MatrixXd::Identity(c.n, c.n) - gamma * c.A;
    c.Dinv = D.partialPivLu().inverse();
    c.h = gamma * (c.Dinv * c.a);
    c.w = c.k_m * c.Dinv.colwise().sum();
    c.kappa = c.k_m * (1.0 - c.h.sum());
    if (!(c.kappa > 0.0))
      throw Error("condensed solver: law " + std::to_string(k / 2) + (k % 2 ? " tangential" : " normal") +
                  " has step stiffness " + format_value(c.kappa) + " N/m at gamma " + format_value(gamma) +
                  " s; it must be positive");
  }
  // S = M / gamma + gamma sum_c B_c^T kappa B_c, lower triangle; emit(row, col, value) gets every
  // term, always in the same order.
  auto assemble = [&](auto&& emit) {
    for (int node = 0; node < static_cast<int>(mass_.size()); ++node) {
      const std::vector<double>& M = mass_[node];
      const int d = sys_.node_dof(node);
      const std::int64_t o = sys_.node_offset(node);
      for (int r = 0; r < d; ++r)
        for (int cc = 0; cc <= r; ++cc) emit(o + r, o + cc, M[static_cast<std::size_t>(r) * d + cc] / gamma);
    }
    for (const auto& ct : sys_.contacts()) {
      const double kap[3] = {chains_[2 * ct.law].kappa, chains_[2 * ct.law + 1].kappa, chains_[2 * ct.law + 1].kappa};
      for (int ea = 0; ea < ct.entries; ++ea) {
        const auto& A = ct.entry[ea];
        const int da = sys_.node_dof(A.node);
        const std::int64_t oa = sys_.node_offset(A.node);
        for (int eb = 0; eb < ct.entries; ++eb) {
          const auto& B = ct.entry[eb];
          const int db = sys_.node_dof(B.node);
          const std::int64_t ob = sys_.node_offset(B.node);
          for (int r = 0; r < da; ++r)
            for (int cc = 0; cc < db; ++cc) {
              if (oa + r < ob + cc) continue;  // lower triangle only
              double v = 0.0;
              for (int k = 0; k < 3; ++k) v += A.blk[k][r] * kap[k] * B.blk[k][cc];
              emit(oa + r, ob + cc, gamma * v);
            }
        }
      }
    }
  };
  cholmod_common* cm = &chol_->common;
  if (!chol_->S) {
    std::vector<Eigen::Triplet<double, std::int64_t>> t;
    t.reserve(21 * mass_.size() + 78 * sys_.contacts().size());  // lower triangles of the blocks
    assemble([&](std::int64_t r, std::int64_t c, double v) { t.emplace_back(r, c, v); });
    Eigen::SparseMatrix<double, Eigen::ColMajor, std::int64_t> S(n_, n_);
    S.setFromTriplets(t.begin(), t.end());  // sorted row indices in every column
    S.makeCompressed();
    chol_->S = cholmod_l_allocate_sparse(n_, n_, S.nonZeros(), 1, 1, -1, CHOLMOD_REAL, cm);
    if (!chol_->S) throw Error("condensed solver: CHOLMOD could not allocate S");
    std::copy(S.outerIndexPtr(), S.outerIndexPtr() + n_ + 1, static_cast<std::int64_t*>(chol_->S->p));
    std::copy(S.innerIndexPtr(), S.innerIndexPtr() + S.nonZeros(), static_cast<std::int64_t*>(chol_->S->i));
    std::copy(S.valuePtr(), S.valuePtr() + S.nonZeros(), static_cast<double*>(chol_->S->x));
    const std::int64_t* cp = S.outerIndexPtr();
    const std::int64_t* ri = S.innerIndexPtr();
    chol_->position.resize(t.size());
    for (std::size_t k = 0; k < t.size(); ++k) {
      const std::int64_t c = t[k].col();
      chol_->position[k] = std::lower_bound(ri + cp[c], ri + cp[c + 1], t[k].row()) - ri;
    }
  } else {
    double* x = static_cast<double*>(chol_->S->x);
    std::fill(x, x + static_cast<const std::int64_t*>(chol_->S->p)[n_], 0.0);
    const std::int64_t* pos = chol_->position.data();
    std::size_t k = 0;
    assemble([&](std::int64_t, std::int64_t, double v) { x[pos[k++]] += v; });
  }
  if (!chol_->L) {
    chol_->L = cholmod_l_analyze(chol_->S, cm);
    if (!chol_->L) throw Error("condensed solver: CHOLMOD analysis failed (status " + std::to_string(cm->status) + ")");
  }
  cholmod_l_factorize(chol_->S, chol_->L, cm);
  if (cm->status == CHOLMOD_NOT_POSDEF)
    throw Error("condensed solver: S is not positive definite at gamma " + format_value(gamma) + " s (column " +
                std::to_string(chol_->L->minor) + ")");
  if (cm->status < 0) throw Error("condensed solver: CHOLMOD factorization failed (status " + std::to_string(cm->status) + ")");
  ++factorizations_;
}

void CondensedSolver::solve(const double* b, double* x) const {
  if (!chol_->L) throw Error("condensed solver: solve before factor");
  const double g = gamma_;
  const std::int64_t nd = n_;
  const double* bq = b;
  const double* bv = b + nd;
  const double* bz = b + 2 * nd;
  cholmod_common* cm = &chol_->common;
  cholmod_dense* rhs = cholmod_l_zeros(nd, 1, CHOLMOD_REAL, cm);
  double* r = static_cast<double*>(rhs->x);
  // r = M (b_v + b_q / gamma) + gamma sum_c B_c^T g_c.
  for (int node = 0; node < static_cast<int>(mass_.size()); ++node) {
    const std::vector<double>& M = mass_[node];
    const int d = sys_.node_dof(node);
    const std::int64_t o = sys_.node_offset(node);
    for (int i = 0; i < d; ++i)
      for (int j = 0; j < d; ++j) r[o + i] += M[static_cast<std::size_t>(i) * d + j] * (bv[o + j] + bq[o + j] / g);
  }
  const auto& contacts = sys_.contacts();
  for (const auto& ct : contacts) {
    const Chain* ch[3] = {&chains_[2 * ct.law], &chains_[2 * ct.law + 1], &chains_[2 * ct.law + 1]};
    std::int64_t o = ct.z_offset;
    double gc[3];
    for (int k = 0; k < 3; ++k) {
      double gk = 0.0;
      const double* w = ch[k]->w.data();
      for (int j = 0; j < ch[k]->n; ++j) gk += w[j] * bz[o + j];
      gc[k] = gk;
      o += ch[k]->n;
    }
    for (int e = 0; e < ct.entries; ++e) {
      const auto& E = ct.entry[e];
      const std::int64_t on = sys_.node_offset(E.node);
      for (int i = 0; i < sys_.node_dof(E.node); ++i)
        r[on + i] += g * (E.blk[0][i] * gc[0] + E.blk[1][i] * gc[1] + E.blk[2][i] * gc[2]);
    }
  }
  cholmod_dense* xq = cholmod_l_solve(CHOLMOD_A, chol_->L, rhs, cm);
  cholmod_l_free_dense(&rhs, cm);
  if (!xq) throw Error("condensed solver: CHOLMOD solve failed (status " + std::to_string(cm->status) + ")");
  const double* q = static_cast<const double*>(xq->x);
  // Internal states first (they read b_z, which x may alias), then velocities, then q.
  std::size_t longest = 0;
  for (const Chain& c : chains_) longest = std::max(longest, static_cast<std::size_t>(c.n));
  std::vector<double> scratch(longest);
  for (const auto& ct : contacts) {
    const Chain* ch[3] = {&chains_[2 * ct.law], &chains_[2 * ct.law + 1], &chains_[2 * ct.law + 1]};
    double u[3] = {0.0, 0.0, 0.0};
    for (int e = 0; e < ct.entries; ++e) {
      const auto& E = ct.entry[e];
      const std::int64_t on = sys_.node_offset(E.node);
      for (int i = 0; i < sys_.node_dof(E.node); ++i)
        for (int k = 0; k < 3; ++k) u[k] += E.blk[k][i] * q[on + i];
    }
    std::int64_t o = 2 * nd + ct.z_offset;
    for (int k = 0; k < 3; ++k) {
      const int n = ch[k]->n;
      if (n) {
        // x_z = D^-1 b_z + h u, written straight into x (no temporary); b_z is copied first
        // because x may alias b.
        std::copy(b + o, b + o + n, scratch.data());
        Eigen::Map<Eigen::VectorXd> xz(x + o, n);
        xz.noalias() = ch[k]->Dinv * Eigen::Map<const Eigen::VectorXd>(scratch.data(), n);
        xz += ch[k]->h * u[k];
      }
      o += n;
    }
  }
  for (std::int64_t i = 0; i < nd; ++i) {
    const double xqi = q[i];
    x[nd + i] = (xqi - bq[i]) / g;
    x[i] = xqi;
  }
  cholmod_dense* xq_mut = xq;
  cholmod_l_free_dense(&xq_mut, cm);
}

}  // namespace vedem
