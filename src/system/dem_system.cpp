#include "vedem/system/dem_system.hpp"

#include <algorithm>
#include <cmath>

#include "vedem/core/error.hpp"
#include "vedem/specimen/size_guard.hpp"
#include "vedem/system/system_size.hpp"

namespace vedem {

namespace {

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }

// Orthonormal frame (n, t1, t2) with t1 perpendicular to n and to the axis least aligned with n.
std::array<Vec3, 3> make_frame(const Vec3& n_in) {
  const double l = norm(n_in);
  if (!(l > 0.0)) throw Error("contact normal has zero length");
  const Vec3 n{n_in[0] / l, n_in[1] / l, n_in[2] / l};
  int k = 0;
  for (int a = 1; a < 3; ++a)
    if (std::abs(n[a]) < std::abs(n[k])) k = a;
  Vec3 e{0, 0, 0};
  e[k] = 1.0;
  Vec3 t1 = cross(n, e);
  const double lt = norm(t1);
  t1 = {t1[0] / lt, t1[1] / lt, t1[2] / lt};
  return {n, t1, cross(n, t1)};
}

// Motion of the top plate per unit s, at a point: rotation about z (torsion) or z translation.
Vec3 plate_point_mode(PlateMode mode, const Vec3& x) {
  if (mode == PlateMode::torsion) return {-x[1], x[0], 0.0};
  return {0.0, 0.0, 1.0};
}
std::array<double, 6> plate_particle_mode(PlateMode mode, const Vec3& x) {
  if (mode == PlateMode::torsion) return {-x[1], x[0], 0.0, 0.0, 0.0, 1.0};
  return {0.0, 0.0, 1.0, 0.0, 0.0, 0.0};
}

// Inverse of a symmetric 3x3 tensor {xx, yy, zz, xy, xz, yz}, row-major out; throws if not SPD.
std::array<double, 9> inverse_spd3(const std::array<double, 6>& I, int particle) {
  const double a = I[0], b = I[1], c = I[2], d = I[3], e = I[4], f = I[5];
  const double det = a * (b * c - f * f) - d * (d * c - f * e) + e * (d * f - b * e);
  if (!(a > 0.0 && a * b - d * d > 0.0 && det > 0.0))
    throw Error("particle " + std::to_string(particle) +
                ": inertia tensor is not positive definite");
  return {(b * c - f * f) / det, (e * f - d * c) / det, (d * f - b * e) / det,
          (e * f - d * c) / det, (a * c - e * e) / det, (d * e - a * f) / det,
          (d * f - b * e) / det, (d * e - a * f) / det, (a * b - d * d) / det};
}

}  // namespace

void SystemOptions::validate() const {
  require_positive_finite("mass_scale", mass_scale);
  require_positive_finite("density_kg_m3", density_kg_m3);
  if (plates == PlateBonding::elastic) wall.validate();
}

DemSystem::DemSystem(const Specimen& specimen, const BondMaterials& materials,
                     const SystemOptions& options)
    : options_(options) {
  options_.validate();
  build(specimen, materials);
}

void DemSystem::add_entry(Contact& c, const Specimen& s, int particle, double sign,
                          const Vec3& point) {
  // Local displacement of the material point `point` of the particle, component d:
  //   e_d . (u + theta x r) = e_d . u + theta . (r x e_d),  r = point - x_p.
  const Vec3 r = sub(point, s.particles[particle].x_m);
  std::array<std::array<double, 6>, 3> P{};
  for (int d = 0; d < 3; ++d) {
    const Vec3& e = c.frame[d];
    const Vec3 rxe = cross(r, e);
    for (int k = 0; k < 3; ++k) {
      P[d][k] = sign * e[k];
      P[d][3 + k] = sign * rxe[k];
    }
  }
  const int f = free_index_[particle];
  if (f >= 0) {
    NodeEntry& ne = c.entry[c.entries++];
    ne.node = f;
    ne.blk = P;
    return;
  }
  if (plate_of_[particle] != 1) return;  // fixed to the bottom plate
  const auto m = plate_particle_mode(options_.mode, s.particles[particle].x_m);
  Vec3 w{};
  for (int d = 0; d < 3; ++d)
    for (int k = 0; k < 6; ++k) w[d] += P[d][k] * m[k];
  if (plate_node_ < 0) {
    for (int d = 0; d < 3; ++d) c.b[d] += w[d];
    return;
  }
  int e = 0;
  while (e < c.entries && c.entry[e].node != plate_node_) ++e;
  if (e == c.entries) {
    c.entry[c.entries++].node = plate_node_;
  }
  for (int d = 0; d < 3; ++d) c.entry[e].blk[d][0] += w[d];
}

void DemSystem::build(const Specimen& s, const BondMaterials& materials) {
  const int np = static_cast<int>(s.particles.size());
  if (np == 0) throw Error("the specimen has no particles");
  // Refused before anything large is allocated (system_size.hpp): here the model's own records;
  // state vectors and the Jacobian where they are allocated.
  size_ = estimate_system_size(s, materials, options_);
  require_part_fits(size_.model_bytes, physical_memory_bytes(), "its contact records",
                    s.particles.size(), s.bonds.size() + s.plate_contacts.size());
  require_positive_finite("specimen diameter_m", s.diameter_m);
  require_positive_finite("specimen height_m", s.height_m);
  radius_m_ = 0.5 * s.diameter_m;
  height_m_ = s.height_m;
  x_.resize(np);
  volume_.resize(np);
  plate_of_.assign(np, -1);
  for (int p = 0; p < np; ++p) {
    x_[p] = s.particles[p].x_m;
    require_positive_finite("particle " + std::to_string(p) + " mass_kg", s.particles[p].mass_kg);
    volume_[p] = s.particles[p].mass_kg / options_.density_kg_m3;
  }
  const bool rigid = options_.plates == PlateBonding::rigid;
  if (rigid) {
    for (const auto& pc : s.plate_contacts) {
      if (pc.particle < 0 || pc.particle >= np)
        throw Error("plate contact names particle " + std::to_string(pc.particle) + " of " +
                    std::to_string(np));
      // A particle touching both plates is held by the bottom one.
      if (pc.plate == Plate::bottom)
        plate_of_[pc.particle] = 0;
      else if (pc.plate == Plate::top && plate_of_[pc.particle] != 0)
        plate_of_[pc.particle] = 1;
    }
  }
  free_index_.assign(np, -1);
  for (int p = 0; p < np; ++p) {
    if (plate_of_[p] == -1) {
      free_index_[p] = static_cast<int>(free_particle_.size());
      free_particle_.push_back(p);
    }
  }
  const int nf = static_cast<int>(free_particle_.size());
  layout_.free_particles = nf;
  layout_.fixed_particles = static_cast<int>(std::count(plate_of_.begin(), plate_of_.end(), 0));
  layout_.plate_particles = static_cast<int>(std::count(plate_of_.begin(), plate_of_.end(), 1));
  plate_node_ = options_.drive == PlateDrive::loaded ? nf : -1;
  layout_.dof = 6 * static_cast<std::int64_t>(nf) + (plate_node_ >= 0 ? 1 : 0);

  // Plate inertia: the particles bonded to (or touching) the top plate, about the axis or along z.
  std::vector<char> on_top(np, 0);
  for (const auto& pc : s.plate_contacts)
    if (pc.plate == Plate::top) on_top[pc.particle] = 1;
  for (int p = 0; p < np; ++p) {
    if (!on_top[p]) continue;
    const auto& q = s.particles[p];
    plate_inertia_ +=
        options_.mode == PlateMode::torsion
            ? q.inertia_kg_m2[2] + q.mass_kg * (q.x_m[0] * q.x_m[0] + q.x_m[1] * q.x_m[1])
            : q.mass_kg;
  }
  plate_inertia_ *= options_.mass_scale;
  if (plate_node_ >= 0 && !(plate_inertia_ > 0.0))
    throw Error("a loaded top plate needs particles touching it (none do)");

  inv_mass_.resize(nf);
  mass_.resize(nf);
  for (int f = 0; f < nf; ++f) {
    const auto& q = s.particles[free_particle_[f]];
    require_positive_finite("particle " + std::to_string(free_particle_[f]) + " mass_kg",
                            q.mass_kg);
    auto I = q.inertia_kg_m2;
    for (auto& v : I) v *= options_.mass_scale;
    const auto inv = inverse_spd3(I, free_particle_[f]);
    inv_mass_[f][0] = 1.0 / (q.mass_kg * options_.mass_scale);
    mass_[f] = {
        q.mass_kg * options_.mass_scale, I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2]};
    std::copy(inv.begin(), inv.end(), inv_mass_[f].begin() + 1);
  }

  // Contacts: bonds, then wall contacts when the plates carry an elastic law.
  std::int64_t z = 0;
  std::vector<int> contacts_of_free(nf, 0);
  auto finish = [&](Contact& c, const GKChain& n, const GKChain& t, const BondMaterial* mat) {
    const bool active = c.entries > 0 || c.b[0] != 0.0 || c.b[1] != 0.0 || c.b[2] != 0.0;
    if (!active) {
      ++layout_.inactive_contacts;
      return;
    }
    c.law = static_cast<int>(laws_.size());
    laws_.push_back({n, t, nullptr, nullptr});
    if (mat && mat->friction_mu) {
      // eta_slip = k_m,t x slip time, so every contact's excess force relaxes in the same time.
      // No slip time given: ContactLaw's default eta (k_m,t x 1e-6 s) in the ODE form and the
      // rate-independent return mapping in the explicit (incremental) form.
      ContactOptions co;
      co.friction_mu = *mat->friction_mu;
      if (mat->slip_time_s) co.slip_viscosity_N_s_m = t.k_m() * *mat->slip_time_s;
      laws_.back().frictional = std::make_shared<const ContactLaw>(ContactLaw::model_I(n, t, co));
      ++layout_.frictional_contacts;
    } else if (n.has_memory() || t.has_memory()) {
      laws_.back().memory = std::make_shared<const ContactLaw>(ContactLaw::model_I(n, t));
    }
    if (n.has_memory() || t.has_memory()) ++layout_.memory_contacts;
    c.z_offset = z;
    z += n.internal_count() + 2 * t.internal_count() + laws_.back().slip_count();
    for (int e = 0; e < c.entries; ++e)
      if (c.entry[e].node != plate_node_) ++contacts_of_free[c.entry[e].node];
    contacts_.push_back(c);
  };
  for (std::size_t b = 0; b < s.bonds.size(); ++b) {
    const Bond& bd = s.bonds[b];
    if (bd.i < 0 || bd.i >= np || bd.j < 0 || bd.j >= np || bd.i == bd.j)
      throw Error("bond " + std::to_string(b) + " joins particles " + std::to_string(bd.i) +
                  " and " + std::to_string(bd.j) + "; they must be two distinct particles of " +
                  std::to_string(np));
    const std::string where = "bond " + std::to_string(b);
    require_positive_finite(where + " area_m2", bd.area_m2);
    require_positive_finite(where + " length_m", bd.length_m);
    const int pa = s.particles[bd.i].phase, pb = s.particles[bd.j].phase;
    const auto name = [&](int ph) {
      return ph >= 0 && ph < static_cast<int>(s.phase_names.size()) ? s.phase_names[ph]
                                                                    : std::string();
    };
    const BondMaterial& mat = materials.get(pa, pb, name(pa), name(pb));
    // Both ends held by the same plate: the bond moves rigidly and never deforms.
    if (plate_of_[bd.i] >= 0 && plate_of_[bd.i] == plate_of_[bd.j]) {
      ++layout_.inactive_contacts;
      continue;
    }
    // Flow memory: u_c = memory_strain x L for every chain of the bond (the tangential chain of
    // Model II is alpha x the normal one, u_c included).
    const GKChain n =
        GKChain::from_macro(mat.normal, bd.area_m2, bd.length_m, mat.delta, mat.memory_strain);
    const GKChain t = mat.tangential ? GKChain::from_macro(*mat.tangential, bd.area_m2, bd.length_m,
                                                           mat.delta, mat.memory_strain)
                                     : n.scaled(mat.alpha);
    Contact c;
    c.i = bd.i;
    c.j = bd.j;
    c.point = bd.point_m;
    c.frame = make_frame(bd.normal);
    add_entry(c, s, bd.i, -1.0, bd.point_m);
    add_entry(c, s, bd.j, +1.0, bd.point_m);
    finish(c, n, t, &mat);
  }
  if (!rigid) {
    const WallLaw& w = options_.wall;
    for (std::size_t k = 0; k < s.plate_contacts.size(); ++k) {
      const PlateContact& pc = s.plate_contacts[k];
      const std::string where = "plate contact " + std::to_string(k);
      require_positive_finite(where + " area_m2", pc.area_m2);
      require_positive_finite(where + " length_m", pc.length_m);
      const double kn = w.E_Pa * pc.area_m2 / pc.length_m * w.delta;
      const GKChain n(GKModel(kn, std::nullopt, {}));
      const GKChain t = n.scaled(w.alpha);
      Contact c;
      c.i = pc.particle;
      c.j = -1;
      c.wall = true;
      c.point = pc.point_m;
      c.frame = make_frame(pc.plate == Plate::bottom ? Vec3{0, 0, -1} : Vec3{0, 0, 1});
      add_entry(c, s, pc.particle, -1.0, pc.point_m);
      if (pc.plate == Plate::top) {
        const Vec3 m = plate_point_mode(options_.mode, pc.point_m);
        Vec3 wv{dot(c.frame[0], m), dot(c.frame[1], m), dot(c.frame[2], m)};
        if (plate_node_ < 0) {
          for (int d = 0; d < 3; ++d) c.b[d] += wv[d];
        } else {
          NodeEntry& ne = c.entry[c.entries++];
          ne.node = plate_node_;
          for (int d = 0; d < 3; ++d) ne.blk[d][0] = wv[d];
        }
      }
      ++layout_.wall_contacts;
      finish(c, n, t, nullptr);  // wall contacts carry no friction
    }
  }
  for (int f = 0; f < nf; ++f)
    if (contacts_of_free[f] == 0)
      throw Error("particle " + std::to_string(free_particle_[f]) +
                  " is free but has no bond: the assembly would be singular");
  layout_.active_contacts = static_cast<int>(contacts_.size());
  layout_.internal = z;
  layout_.state = 2 * layout_.dof + z;
}

void DemSystem::require_memory_for(double bytes, const std::string& what) const {
  require_part_fits(size_.model_bytes + bytes, physical_memory_bytes(), what,
                    static_cast<std::size_t>(layout_.free_particles + layout_.fixed_particles +
                                             layout_.plate_particles),
                    contacts_.size());
}

Vec3 DemSystem::node_point(int node) const {
  if (node == plate_node_) return {0.0, 0.0, height_m_};
  if (node < 0 || node >= static_cast<int>(free_particle_.size()))
    throw Error("node_point: node " + std::to_string(node) +
                " is not a free particle or the plate");
  return x_[static_cast<std::size_t>(free_particle_[static_cast<std::size_t>(node)])];
}

std::vector<double> DemSystem::mass_block(int node) const {
  if (node == plate_node_) return {plate_inertia_};
  const auto& mm = mass_[node];
  const double m = mm[0];
  const double* I = mm.data() + 1;
  std::vector<double> M(36, 0.0);
  for (int k = 0; k < 3; ++k) M[k * 6 + k] = m;
  for (int r = 0; r < 3; ++r)
    for (int cc = 0; cc < 3; ++cc) M[(3 + r) * 6 + 3 + cc] = I[r * 3 + cc];
  return M;
}

void DemSystem::apply_inverse_mass(int node, double* q) const {
  if (node == plate_node_) {
    q[0] /= plate_inertia_;
    return;
  }
  const auto& iv = inv_mass_[node];
  for (int k = 0; k < 3; ++k) q[k] *= iv[0];
  const double r0 = q[3], r1 = q[4], r2 = q[5];
  for (int r = 0; r < 3; ++r)
    q[3 + r] = iv[1 + 3 * r] * r0 + iv[2 + 3 * r] * r1 + iv[3 + 3 * r] * r2;
}

std::array<double, 3> DemSystem::contact_displacement(int ci, const double* y, double s) const {
  const Contact& c = contacts_[ci];
  std::array<double, 3> u{};
  const double sp = plate_node_ < 0 ? s : 0.0;
  for (int d = 0; d < 3; ++d) u[d] = c.b[d] * sp;
  for (int e = 0; e < c.entries; ++e) {
    const NodeEntry& ne = c.entry[e];
    const double* q = y + node_offset(ne.node);
    const int nd = node_dof(ne.node);
    for (int d = 0; d < 3; ++d)
      for (int k = 0; k < nd; ++k) u[d] += ne.blk[d][k] * q[k];
  }
  return u;
}

std::array<double, 3> DemSystem::contact_force(int ci, const double* y, double s) const {
  const Contact& c = contacts_[ci];
  const auto u = contact_displacement(ci, y, s);
  const ChainPair& law = laws_[c.law];
  const double* z = y + 2 * layout_.dof + c.z_offset;
  if (const ContactLaw* cl = law.contact_law()) return cl->force(u, z);
  const int nn = law.normal.internal_count(), nt = law.tangential.internal_count();
  return {law.normal.force(u[0], z), law.tangential.force(u[1], z + nn),
          law.tangential.force(u[2], z + nn + nt)};
}

void DemSystem::require_linear(const std::string& who) const {
  if (is_linear()) return;
  if (layout_.frictional_contacts > 0)
    throw Error(
        who + ": the system has " + std::to_string(layout_.frictional_contacts) +
        " frictional contacts (friction_mu set); friction makes it nonlinear (state-dependent "
        "Jacobian), and " +
        who +
        " assumes a linear system with constant per-law chain blocks; "
        "use CVODE with the KLU linear solver (linear_solver = \"klu\") or the explicit "
        "integrator");
  throw Error(who + " needs a linear system; bonds with memory_strain are nonlinear (" +
              std::to_string(layout_.memory_contacts) +
              " contacts with flow memory: a state-dependent Jacobian): use kind = \"cvode\" "
              "with linear_solver = \"klu\", or kind = \"explicit\"");
}

void DemSystem::accelerations(const double* f, double plate_input, double* Q) const {
  std::fill(Q, Q + layout_.dof, 0.0);
  for (std::size_t ci = 0; ci < contacts_.size(); ++ci) {
    const Contact& c = contacts_[ci];
    const double* fc = f + 3 * ci;
    for (int e = 0; e < c.entries; ++e) {
      const NodeEntry& ne = c.entry[e];
      double* Qn = Q + node_offset(ne.node);
      const int ndof = node_dof(ne.node);
      for (int k = 0; k < ndof; ++k)
        Qn[k] -= ne.blk[0][k] * fc[0] + ne.blk[1][k] * fc[1] + ne.blk[2][k] * fc[2];
    }
  }
  if (plate_node_ >= 0) Q[node_offset(plate_node_)] += plate_input;
  for (int n = 0; n < layout_.free_particles; ++n) apply_inverse_mass(n, Q + node_offset(n));
  if (plate_node_ >= 0) apply_inverse_mass(plate_node_, Q + node_offset(plate_node_));
}

void DemSystem::rhs(const double* y, double plate_input, double* ydot) const {
  const std::int64_t nd = layout_.dof;
  std::copy(y + nd, y + 2 * nd, ydot);  // dq/dt = v
  const double* z = y + 2 * nd;
  double* zdot = ydot + 2 * nd;
  thread_local std::vector<double> f;
  f.resize(3 * contacts_.size());
  for (std::size_t ci = 0; ci < contacts_.size(); ++ci) {
    const Contact& c = contacts_[ci];
    const auto u = contact_displacement(static_cast<int>(ci), y, plate_input);
    const ChainPair& law = laws_[c.law];
    const int nn = law.normal.internal_count(), nt = law.tangential.internal_count();
    const std::int64_t o = c.z_offset;
    if (const ContactLaw* cl = law.contact_law()) {  // friction or memory
      const Vec3 fc = cl->force(u, z + o);
      for (int d = 0; d < 3; ++d) f[3 * ci + d] = fc[d];
      cl->rates(u, z + o, false, zdot + o);
      continue;
    }
    f[3 * ci] = law.normal.force(u[0], z + o);
    f[3 * ci + 1] = law.tangential.force(u[1], z + o + nn);
    f[3 * ci + 2] = law.tangential.force(u[2], z + o + nn + nt);
    law.normal.rates(u[0], z + o, zdot + o);
    law.tangential.rates(u[1], z + o + nn, zdot + o + nn);
    law.tangential.rates(u[2], z + o + nn + nt, zdot + o + nn + nt);
  }
  accelerations(f.data(), plate_input, ydot + nd);
}

double DemSystem::plate_reaction(const double* y, double s) const {
  double T = 0.0;
  for (std::size_t ci = 0; ci < contacts_.size(); ++ci) {
    const Contact& c = contacts_[ci];
    Vec3 w = c.b;
    if (plate_node_ >= 0) {
      w = {0, 0, 0};
      for (int e = 0; e < c.entries; ++e)
        if (c.entry[e].node == plate_node_)
          w = {c.entry[e].blk[0][0], c.entry[e].blk[1][0], c.entry[e].blk[2][0]};
    }
    if (w[0] == 0.0 && w[1] == 0.0 && w[2] == 0.0) continue;
    const auto f = contact_force(static_cast<int>(ci), y, s);
    T += w[0] * f[0] + w[1] * f[1] + w[2] * f[2];
  }
  return T;
}

std::vector<Vec3> DemSystem::particle_displacement(const double* y, double s) const {
  std::vector<Vec3> u(x_.size(), Vec3{0, 0, 0});
  const double splate = plate_node_ >= 0 ? y[node_offset(plate_node_)] : s;
  for (std::size_t p = 0; p < x_.size(); ++p) {
    if (free_index_[p] >= 0) {
      const double* q = y + node_offset(free_index_[p]);
      u[p] = {q[0], q[1], q[2]};
    } else if (plate_of_[p] == 1) {
      const Vec3 m = plate_point_mode(options_.mode, x_[p]);
      u[p] = {m[0] * splate, m[1] * splate, m[2] * splate};
    }
  }
  return u;
}

std::vector<std::array<double, 6>> DemSystem::particle_stress(const double* y, double s) const {
  std::vector<std::array<double, 6>> sig(x_.size(), std::array<double, 6>{});
  auto add = [&](int p, const Vec3& point, const Vec3& F) {
    const Vec3 r = sub(point, x_[p]);
    auto& S = sig[p];
    const double iv = 1.0 / volume_[p];
    S[0] += r[0] * F[0] * iv;
    S[1] += r[1] * F[1] * iv;
    S[2] += r[2] * F[2] * iv;
    S[3] += 0.5 * (r[0] * F[1] + r[1] * F[0]) * iv;
    S[4] += 0.5 * (r[0] * F[2] + r[2] * F[0]) * iv;
    S[5] += 0.5 * (r[1] * F[2] + r[2] * F[1]) * iv;
  };
  for (std::size_t ci = 0; ci < contacts_.size(); ++ci) {
    const Contact& c = contacts_[ci];
    const auto f = contact_force(static_cast<int>(ci), y, s);
    Vec3 F{};  // force on particle i (global): +R^T f
    for (int d = 0; d < 3; ++d)
      for (int k = 0; k < 3; ++k) F[k] += c.frame[d][k] * f[d];
    add(c.i, c.point, F);
    if (c.j >= 0) add(c.j, c.point, {-F[0], -F[1], -F[2]});
  }
  return sig;
}

double DemSystem::max_frequency_rad_s(int iterations) const {
  // Power iteration on M^-1 K_glassy: with v = z = 0 and s = 0, rhs gives dv/dt = -M^-1 K q.
  const std::int64_t nd = layout_.dof;
  if (nd == 0) return 0.0;
  std::vector<double> y(layout_.state, 0.0), yd(layout_.state, 0.0);
  for (std::int64_t k = 0; k < nd; ++k) y[k] = 1.0 + 0.37 * std::sin(1.3 * static_cast<double>(k));
  double lambda = 0.0;
  for (int it = 0; it < iterations; ++it) {
    double n0 = 0.0;
    for (std::int64_t k = 0; k < nd; ++k) n0 += y[k] * y[k];
    n0 = std::sqrt(n0);
    for (std::int64_t k = 0; k < nd; ++k) y[k] /= n0;
    rhs(y.data(), 0.0, yd.data());
    double n1 = 0.0;
    for (std::int64_t k = 0; k < nd; ++k) n1 += yd[nd + k] * yd[nd + k];
    lambda = std::sqrt(n1);
    for (std::int64_t k = 0; k < nd; ++k) y[k] = -yd[nd + k];
  }
  return std::sqrt(lambda);
}

}  // namespace vedem
