#include "vedem/integrate/condensed_solver.hpp"

#include <cholmod.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <string>

#include "vedem/core/error.hpp"
#include "vedem/integrate/particle_near_null_space.hpp"
#include "vedem/specimen/size_guard.hpp"

namespace vedem {

// What solve() needs of one shape at one gamma (the current one in Shape::at, stored ones with
// their factors).
struct ShapeAtGamma {
  Eigen::MatrixXd Dinv;        // (I - gamma A)^-1
  Eigen::VectorXd h;           // gamma D^-1 a
  Eigen::RowVectorXd ones;     // 1^T D^-1 (w = k_m ones)
  double kappa_per_k_m = 0.0;  // 1 - 1^T h (kappa = k_m kappa_per_k_m)
};

struct CondensedSolver::Shape {
  int n = 0;
  Eigen::VectorXd a;         // dz/du [1/s]
  Eigen::MatrixXd A;         // dz/dz [1/s]
  std::string law;           // the first law with this shape, for messages ("3 tangential")
  ShapeAtGamma at;           // for the current gamma
  std::vector<int> members;  // indices into blocks_
  // Scratch of solve(): the members' b_z side by side (n x members), then D^-1 times it.
  mutable Eigen::MatrixXd Z, X;
};

struct CondensedSolver::Cholmod {
  cholmod_common common;
  cholmod_sparse* S = nullptr;  // lower triangle, pattern fixed after the first assembly
  cholmod_factor* L = nullptr;  // the factor in use: one of the stored ones
  // Position in S->x of every term the assembly emits, in emission order (found at the first
  // assembly): a refactorization adds the terms in place instead of rebuilding S from triplets.
  std::vector<std::int64_t> position;
  struct Stored {
    double gamma = 0.0;
    cholmod_factor* L = nullptr;
    std::vector<ShapeAtGamma> shapes;
    long used = 0;  // the clock at its last use (least recently used is replaced first)
  };
  std::vector<Stored> stored;
  std::size_t capacity = 0;  // factors to keep: set once, from the first factorization's size
  long clock = 0;
  Cholmod() { cholmod_l_start(&common); }
  ~Cholmod() {
    for (Stored& e : stored)
      if (e.L) cholmod_l_free_factor(&e.L, &common);
    if (S) cholmod_l_free_sparse(&S, &common);
    cholmod_l_finish(&common);
  }
};

void CondensedOptions::validate() const {
  amg.validate();
  require_non_negative_finite("factor_cache_bytes", factor_cache_bytes);
}

CondensedSolver::CondensedSolver(const DemSystem& system, const CondensedOptions& options)
    : sys_(system), options_(options), chol_(std::make_unique<Cholmod>()) {
  options.validate();
  system.require_linear("the condensed linear solver");
  n_ = system.dof();
  if (n_ < 1) throw Error("condensed solver: the system has no degrees of freedom");
  const int nodes = system.free_particles() + (system.plate_node() >= 0 ? 1 : 0);
  for (int node = 0; node < nodes; ++node) mass_.push_back(system.mass_block(node));
  if (options.particle_solver == ParticleSolver::amg) prepare_amg();
  // Shapes: chains equal up to k_m (the entries are ratios k/c of one material, equal across
  // contacts to round-off; 1e-12 relative is far above that and far below any two materials).
  auto shape_of = [&](const GKChain& g, const std::string& name) {
    const int n = g.internal_count();
    if (n == 0) return -1;
    std::vector<double> du(n), dz(static_cast<std::size_t>(n) * n);
    g.rate_jacobian(du.data(), dz.data());
    Eigen::VectorXd a = Eigen::Map<const Eigen::VectorXd>(du.data(), n);
    Eigen::MatrixXd A =
        Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            dz.data(), n, n);
    for (std::size_t s = 0; s < shapes_.size(); ++s) {
      const Shape& sh = shapes_[s];
      if (sh.n != n) continue;
      const double scale = std::max(sh.A.cwiseAbs().maxCoeff(), sh.a.cwiseAbs().maxCoeff());
      if ((sh.A - A).cwiseAbs().maxCoeff() <= 1e-12 * scale &&
          (sh.a - a).cwiseAbs().maxCoeff() <= 1e-12 * scale)
        return static_cast<int>(s);
    }
    Shape sh;
    sh.n = n;
    sh.a = std::move(a);
    sh.A = std::move(A);
    sh.law = name;
    shapes_.push_back(std::move(sh));
    return static_cast<int>(shapes_.size() - 1);
  };
  const auto& laws = system.laws();
  for (int d = 0; d < 2; ++d) {
    law_shape_[d].reserve(laws.size());
    law_k_m_[d].reserve(laws.size());
  }
  for (std::size_t l = 0; l < laws.size(); ++l) {
    law_shape_[0].push_back(shape_of(laws[l].normal, std::to_string(l) + " normal"));
    law_shape_[1].push_back(shape_of(laws[l].tangential, std::to_string(l) + " tangential"));
    law_k_m_[0].push_back(laws[l].normal.k_m());
    law_k_m_[1].push_back(laws[l].tangential.k_m());
  }
  const auto& contacts = system.contacts();
  blocks_.reserve(3 * contacts.size());
  for (const auto& ct : contacts) {
    std::int64_t z = ct.z_offset;
    for (int k = 0; k < 3; ++k) {
      const int d = k == 0 ? 0 : 1;
      Block b;
      b.z = z;
      b.k_m = law_k_m_[d][static_cast<std::size_t>(ct.law)];
      b.shape = law_shape_[d][static_cast<std::size_t>(ct.law)];
      if (b.shape >= 0) {
        shapes_[static_cast<std::size_t>(b.shape)].members.push_back(
            static_cast<int>(blocks_.size()));
        z += shapes_[static_cast<std::size_t>(b.shape)].n;
      }
      blocks_.push_back(b);
    }
  }
  g_block_.assign(blocks_.size(), 0.0);
  u_block_.assign(blocks_.size(), 0.0);
  for (Shape& sh : shapes_) {
    sh.Z.resize(sh.n, static_cast<Eigen::Index>(sh.members.size()));
    sh.X.resize(sh.n, static_cast<Eigen::Index>(sh.members.size()));
  }
}

CondensedSolver::~CondensedSolver() = default;

// D, the rigid-body modes (particle_near_null_space.hpp) and the row norms of M_node^-1 D_node^-1
// that bound the residual (header comment).
void CondensedSolver::prepare_amg() {
  ParticleNearNullSpace ns = particle_near_null_space(sys_);
  amg_scale_ = std::move(ns.scale);
  amg_modes_ = std::move(ns.modes);
  amg_row_norm_.assign(static_cast<std::size_t>(n_), 0.0);
  for (int node = 0; node < static_cast<int>(mass_.size()); ++node) {
    const std::int64_t o = sys_.node_offset(node);
    const std::vector<double>& M = mass_[static_cast<std::size_t>(node)];
    if (node == sys_.plate_node()) {
      amg_row_norm_[static_cast<std::size_t>(o)] =
          1.0 / (M[0] * amg_scale_[static_cast<std::size_t>(o)]);
      continue;
    }
    Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> Mn(M.data());
    Eigen::Matrix<double, 6, 1> dinv;
    for (int k = 0; k < 6; ++k) dinv(k) = 1.0 / amg_scale_[static_cast<std::size_t>(o + k)];
    const Eigen::Matrix<double, 6, 6> B = Mn.inverse() * dinv.asDiagonal();
    for (int k = 0; k < 6; ++k) amg_row_norm_[static_cast<std::size_t>(o + k)] = B.row(k).norm();
  }
}

AmgSummary CondensedSolver::amg_summary() const { return amg_ ? amg_->summary() : AmgSummary{}; }

std::int64_t CondensedSolver::condensed_nonzeros() const {
  return chol_->S ? static_cast<std::int64_t>(static_cast<const std::int64_t*>(chol_->S->p)[n_])
                  : 0;
}

CscMatrix CondensedSolver::condensed_lower() const {
  CscMatrix S;
  if (!chol_->S) return S;
  const auto* p = static_cast<const std::int64_t*>(chol_->S->p);
  const auto* i = static_cast<const std::int64_t*>(chol_->S->i);
  const auto* x = static_cast<const double*>(chol_->S->x);
  S.rows = S.cols = n_;
  S.col_ptr.assign(p, p + n_ + 1);
  S.row_ind.assign(i, i + p[n_]);
  S.values.assign(x, x + p[n_]);
  return S;
}

int CondensedSolver::chain_shapes() const { return static_cast<int>(shapes_.size()); }

double CondensedSolver::factor_nonzeros() const { return chol_->common.lnz; }

void CondensedSolver::factor(double gamma) {
  require_positive_finite("gamma", gamma);
  gamma_ = gamma;
  for (Shape& sh : shapes_) {
    const Eigen::MatrixXd D = Eigen::MatrixXd::Identity(sh.n, sh.n) - gamma * sh.A;
    ShapeAtGamma& g = sh.at;
    g.Dinv = D.partialPivLu().inverse();
    g.h = gamma * (g.Dinv * sh.a);
    g.ones = g.Dinv.colwise().sum();
    g.kappa_per_k_m = 1.0 - g.h.sum();
    if (!(g.kappa_per_k_m > 0.0))
      throw Error("condensed solver: law " + sh.law + " has step stiffness " +
                  format_value(g.kappa_per_k_m) + " k_m at gamma " + format_value(gamma) +
                  " s; it must be positive");
  }
  auto kappa = [&](int law, int d) {
    const int s = law_shape_[d][static_cast<std::size_t>(law)];
    const double k_m = law_k_m_[d][static_cast<std::size_t>(law)];
    return s < 0 ? k_m : k_m * shapes_[static_cast<std::size_t>(s)].at.kappa_per_k_m;
  };
  // S = M / gamma + gamma sum_c B_c^T kappa B_c, lower triangle; emit(row, col, value) gets every
  // term, always in the same order.
  auto assemble = [&](auto&& emit) {
    for (int node = 0; node < static_cast<int>(mass_.size()); ++node) {
      const std::vector<double>& M = mass_[node];
      const int d = sys_.node_dof(node);
      const std::int64_t o = sys_.node_offset(node);
      for (int r = 0; r < d; ++r)
        for (int cc = 0; cc <= r; ++cc)
          emit(o + r, o + cc, M[static_cast<std::size_t>(r) * d + cc] / gamma);
    }
    for (const auto& ct : sys_.contacts()) {
      const double kap[3] = {kappa(ct.law, 0), kappa(ct.law, 1), kappa(ct.law, 1)};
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
    std::copy(S.outerIndexPtr(), S.outerIndexPtr() + n_ + 1,
              static_cast<std::int64_t*>(chol_->S->p));
    std::copy(S.innerIndexPtr(), S.innerIndexPtr() + S.nonZeros(),
              static_cast<std::int64_t*>(chol_->S->i));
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
  if (options_.particle_solver == ParticleSolver::amg) {
    const auto* p = static_cast<const std::int64_t*>(chol_->S->p);
    const auto* xv = static_cast<const double*>(chol_->S->x);
    if (!amg_) {
      amg_ = std::make_unique<AmgSolver>(condensed_lower(), 6, amg_scale_, amg_modes_, 6,
                                         options_.amg);
    } else {
      amg_->update(std::vector<double>(xv, xv + p[n_]));
    }
    ++factorizations_;
    return;
  }
  // The factor to fill: a new one while there is room (analysed once, then copies of the
  // analysis), else the least recently used.
  Cholmod& ch = *chol_;
  Cholmod::Stored* target = nullptr;
  if (ch.stored.empty() || ch.stored.size() < ch.capacity) {
    cholmod_factor* L = ch.stored.empty() ? cholmod_l_analyze(ch.S, cm)
                                          : cholmod_l_copy_factor(ch.stored.front().L, cm);
    if (!L)
      throw Error("condensed solver: CHOLMOD analysis failed (status " +
                  std::to_string(cm->status) + ")");
    ch.stored.push_back(Cholmod::Stored{});
    ch.stored.back().L = L;
    target = &ch.stored.back();
  } else {
    target = &*std::min_element(
        ch.stored.begin(), ch.stored.end(),
        [](const Cholmod::Stored& a, const Cholmod::Stored& b) { return a.used < b.used; });
  }
  target->gamma = -1.0;  // not valid until factored
  ch.L = target->L;
  cholmod_l_factorize(ch.S, target->L, cm);
  if (cm->status == CHOLMOD_NOT_POSDEF)
    throw Error("condensed solver: S is not positive definite at gamma " + format_value(gamma) +
                " s (column " + std::to_string(target->L->minor) + ")");
  if (cm->status < 0)
    throw Error("condensed solver: CHOLMOD factorization failed (status " +
                std::to_string(cm->status) + ")");
  target->gamma = gamma;
  target->used = ++ch.clock;
  target->shapes.resize(shapes_.size());
  for (std::size_t k = 0; k < shapes_.size(); ++k) target->shapes[k] = shapes_[k].at;
  if (ch.capacity == 0) {
    double budget = options_.factor_cache_bytes;
    const std::uint64_t physical = physical_memory_bytes();  // 0: unknown
    if (physical > 0) budget = std::min(budget, static_cast<double>(physical) / 8.0);
    ch.capacity =
        static_cast<std::size_t>(std::clamp(std::floor(budget / factor_bytes()), 1.0, 64.0));
  }
  ++factorizations_;
}

double CondensedSolver::factor_bytes() const {
  const cholmod_factor* L = chol_->L;
  if (!L) return 0.0;
  // The supernodal values and row indices (or the simplicial ones), and the n-sized arrays of
  // the analysis.
  const double values = L->is_super
                            ? 8.0 * (static_cast<double>(L->xsize) + static_cast<double>(L->ssize))
                            : 16.0 * static_cast<double>(L->nzmax);
  return values + 48.0 * static_cast<double>(n_);
}

bool CondensedSolver::use_cached(double gamma, double max_rel_change) {
  require_positive_finite("gamma", gamma);
  if (options_.particle_solver == ParticleSolver::amg) return false;
  Cholmod& ch = *chol_;
  Cholmod::Stored* best = nullptr;
  double best_change = max_rel_change;
  for (Cholmod::Stored& e : ch.stored) {
    if (!(e.gamma > 0.0)) continue;
    const double change = std::abs(gamma / e.gamma - 1.0);
    if (change <= best_change) {
      best_change = change;
      best = &e;
    }
  }
  if (!best) return false;
  best->used = ++ch.clock;
  ch.L = best->L;
  gamma_ = best->gamma;
  for (std::size_t k = 0; k < shapes_.size(); ++k) shapes_[k].at = best->shapes[k];
  ++reuses_;
  return true;
}

int CondensedSolver::factors_stored() const {
  int n = 0;
  for (const auto& e : chol_->stored) n += e.gamma > 0.0 ? 1 : 0;
  return n;
}

void CondensedSolver::solve_particles(const double* r, double* q, const double* weights,
                                      double tol) const {
  if (amg_) {
    double abs_tol = 0.0;
    if (weights && tol > 0.0) {
      // The full system's weighted residual is that of the velocity rows, M^-1 (r - S q) =
      // M^-1 D^-1 e~ node by node; ||diag(w) M_n^-1 D_n^-1||_2 is at most its Frobenius norm,
      // sqrt(sum_i (w_i R_i)^2) with R_i the row norms of M_n^-1 D_n^-1.
      double bound2 = 0.0;
      const std::int64_t nd = n_;
      for (int node = 0; node < static_cast<int>(mass_.size()); ++node) {
        const std::int64_t o = sys_.node_offset(node);
        double b2 = 0.0;
        for (int i = 0; i < sys_.node_dof(node); ++i) {
          const double c = weights[nd + o + i] * amg_row_norm_[static_cast<std::size_t>(o + i)];
          b2 += c * c;
        }
        bound2 = std::max(bound2, b2);
      }
      if (bound2 > 0.0) abs_tol = tol / std::sqrt(bound2);
    }
    amg_->solve(r, q, abs_tol);
    return;
  }
  cholmod_common* cm = &chol_->common;
  cholmod_dense* rhs = cholmod_l_allocate_dense(n_, 1, n_, CHOLMOD_REAL, cm);
  if (!rhs) throw Error("condensed solver: CHOLMOD could not allocate the right-hand side");
  std::copy(r, r + n_, static_cast<double*>(rhs->x));
  cholmod_dense* xq = cholmod_l_solve(CHOLMOD_A, chol_->L, rhs, cm);
  cholmod_l_free_dense(&rhs, cm);
  if (!xq)
    throw Error("condensed solver: CHOLMOD solve failed (status " + std::to_string(cm->status) +
                ")");
  const double* v = static_cast<const double*>(xq->x);
  std::copy(v, v + n_, q);
  cholmod_l_free_dense(&xq, cm);
}

void CondensedSolver::solve(const double* b, double* x, const double* weights, double tol) const {
  if (!chol_->L && !amg_) throw Error("condensed solver: solve before factor");
  const double g = gamma_;
  const std::int64_t nd = n_;
  const double* bq = b;
  const double* bv = b + nd;
  const double* bz = b + 2 * nd;
  std::vector<double>& rv = r_scratch_;
  rv.assign(static_cast<std::size_t>(nd), 0.0);
  double* r = rv.data();
  // r = M (b_v + b_q / gamma) + gamma sum_c B_c^T g_c.
  for (int node = 0; node < static_cast<int>(mass_.size()); ++node) {
    const std::vector<double>& M = mass_[node];
    const int d = sys_.node_dof(node);
    const std::int64_t o = sys_.node_offset(node);
    for (int i = 0; i < d; ++i)
      for (int j = 0; j < d; ++j)
        r[o + i] += M[static_cast<std::size_t>(i) * d + j] * (bv[o + j] + bq[o + j] / g);
  }
  // g of every chain: k_m 1^T D^-1 b_z, from the members' b_z gathered per shape (kept for the
  // back-substitution below; they are also the copy of b_z that lets x alias b).
  std::vector<double>& g_block = g_block_;  // blocks without internal states keep g = 0
  for (const Shape& sh : shapes_) {
    for (std::size_t m = 0; m < sh.members.size(); ++m)
      sh.Z.col(static_cast<Eigen::Index>(m)) = Eigen::Map<const Eigen::VectorXd>(
          bz + blocks_[static_cast<std::size_t>(sh.members[m])].z, sh.n);
    const Eigen::RowVectorXd g1 = sh.at.ones * sh.Z;
    for (std::size_t m = 0; m < sh.members.size(); ++m) {
      const std::size_t b = static_cast<std::size_t>(sh.members[m]);
      g_block[b] = blocks_[b].k_m * g1[static_cast<Eigen::Index>(m)];
    }
  }
  const auto& contacts = sys_.contacts();
  for (std::size_t ci = 0; ci < contacts.size(); ++ci) {
    const auto& ct = contacts[ci];
    const double* gc = &g_block[3 * ci];
    for (int e = 0; e < ct.entries; ++e) {
      const auto& E = ct.entry[e];
      const std::int64_t on = sys_.node_offset(E.node);
      for (int i = 0; i < sys_.node_dof(E.node); ++i)
        r[on + i] += g * (E.blk[0][i] * gc[0] + E.blk[1][i] * gc[1] + E.blk[2][i] * gc[2]);
    }
  }
  std::vector<double>& qv = q_scratch_;
  qv.resize(static_cast<std::size_t>(nd));
  solve_particles(r, qv.data(), weights, tol);
  const double* q = qv.data();
  // Internal states first (b_z is gathered in the shapes' Z, so x may alias b), then velocities,
  // then q: x_z = D^-1 b_z + h u, u = B x_q, one product per shape.
  std::vector<double>& u_block = u_block_;
  std::fill(u_block.begin(), u_block.end(), 0.0);
  for (std::size_t ci = 0; ci < contacts.size(); ++ci) {
    const auto& ct = contacts[ci];
    double* u = &u_block[3 * ci];
    for (int e = 0; e < ct.entries; ++e) {
      const auto& E = ct.entry[e];
      const std::int64_t on = sys_.node_offset(E.node);
      for (int i = 0; i < sys_.node_dof(E.node); ++i)
        for (int k = 0; k < 3; ++k) u[k] += E.blk[k][i] * q[on + i];
    }
  }
  double* xz_all = x + 2 * nd;
  for (const Shape& sh : shapes_) {
    sh.X.noalias() = sh.at.Dinv * sh.Z;
    for (std::size_t m = 0; m < sh.members.size(); ++m) {
      const std::size_t b = static_cast<std::size_t>(sh.members[m]);
      Eigen::Map<Eigen::VectorXd>(xz_all + blocks_[b].z, sh.n) =
          sh.X.col(static_cast<Eigen::Index>(m)) + sh.at.h * u_block[b];
    }
  }
  for (std::int64_t i = 0; i < nd; ++i) {
    const double xqi = q[i];
    x[nd + i] = (xqi - bq[i]) / g;
    x[i] = xqi;
  }
}

}  // namespace vedem
