// vedem::DemSystem: the assembled bonded-particle model as one ODE  dy/dt = F(t, y).
//
// Small-strain assumption: the contact geometry (points, frames, areas) is that of the reference
// configuration and never updated, so with viscoelastic bonds the system is linear and its
// Jacobian constant. (A geometric update for large motion is not implemented.) Bonds with Coulomb
// friction (BondMaterial::friction_mu) make it nonlinear: their tangential force is capped at
// mu max(0, -f_n) through a regularised slip (contact/contact_law.hpp), so the Jacobian depends on
// the state (stick or slip, the sign of f_n); its sparsity pattern does not. So do bonds with flow
// memory (BondMaterial::memory_strain): their memory rate and its derivatives depend on the
// contact force.
//
// Degrees of freedom. Particles that touch the bottom plate are fixed and those that touch the top
// plate move rigidly with it when the plates are rigidly bonded; all others are free, with 6 DOF
// each: displacement u [m] and small rotation theta [rad] of the mass centre. The top plate has one
// generalized coordinate s: the rotation about the z axis [rad] (torsion, DSR) or the axial
// displacement [m] (axial, uniaxial tests). s is prescribed (s(t) given: it is not in the state)
// or loaded (a torque [N m] or force [N] is applied: s and ds/dt are in the state, with the
// plate's inertia that of the particles bonded to it).
//
// State layout y = [ q | v | z ]:
//   q: 6 per free particle (ux, uy, uz, thx, thy, thz), in particle order, then s when loaded;
//   v = dq/dt, same layout;
//   z: per active contact, the internal states of its normal chain, then of tangent 1, then of
//      tangent 2 (see GKChain for the order inside a chain: with memory the permanent offsets
//      p_1..p_N follow the free dashpot), then, for a frictional contact only, its slips s_1, s_2
//      [m] (ContactLaw's layout). Without friction the layout has no slips, without memory no
//      permanent offsets.
// Equations: dq/dt = v;  M dv/dt = -sum_c B_c^T f_c (+ applied plate load);  dz/dt = rates(u_c,
// z_c) (for a frictional contact the chains' rates and the slip law, ContactLaw::rates), with u_c =
// B_c q + b_c s(t) the contact's relative displacement (particle j relative to i) in its frame (n,
// t1, t2) and f_c the force it resists with.
#pragma once

#include <array>
#include <complex>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "vedem/contact/contact_law.hpp"
#include "vedem/contact/gk_chain.hpp"
#include "vedem/specimen/specimen.hpp"
#include "vedem/system/bond_material.hpp"
#include "vedem/system/system_size.hpp"

namespace vedem {

enum class PlateMode { torsion, axial };
enum class PlateDrive { prescribed, loaded };
enum class PlateBonding { rigid, elastic };

struct SystemOptions {
  PlateMode mode = PlateMode::torsion;
  PlateDrive drive = PlateDrive::prescribed;
  PlateBonding plates = PlateBonding::rigid;
  WallLaw wall;                 // used when plates == elastic
  double mass_scale = 1.0;      // every mass and inertia times this (explicit mass scaling)
  double density_kg_m3 = 2000;  // particle volume = mass / density, for particle stresses
  void validate() const;
};

// Compressed sparse column matrix, 0-based, rows sorted within each column.
struct CscMatrix {
  std::int64_t rows = 0, cols = 0;
  std::vector<std::int64_t> col_ptr;  // cols + 1
  std::vector<std::int64_t> row_ind;  // nnz
  std::vector<double> values;         // nnz
  std::int64_t nnz() const { return static_cast<std::int64_t>(row_ind.size()); }
};

// What the state layout looks like, for reports.
struct SystemLayout {
  int free_particles = 0, fixed_particles = 0, plate_particles = 0;
  int active_contacts = 0, inactive_contacts = 0, wall_contacts = 0;
  int frictional_contacts = 0;  // active contacts with Coulomb friction (2 slip states each)
  int memory_contacts = 0;      // active contacts whose chains carry flow memory
  std::int64_t dof = 0;         // length of q
  std::int64_t internal = 0;    // length of z (slips included)
  std::int64_t state = 0;       // 2 dof + internal
};

class DemSystem {
 public:
  // One contact: relative displacement u = sum over its (at most two) node entries of
  // block * q_node + b * s. A node is a free particle (6 DOF) or the loaded plate (1 DOF).
  struct NodeEntry {
    int node = -1;                               // free-particle index, or plate_node()
    std::array<std::array<double, 6>, 3> blk{};  // d u_local / d q_node (3 x ndof(node))
  };
  struct Contact {
    int i = -1, j = -1;  // particle indices in the specimen (j = -1 for a wall contact)
    bool wall = false;
    Vec3 point{};                 // contact point [m]
    std::array<Vec3, 3> frame{};  // n, t1, t2
    std::array<NodeEntry, 2> entry{};
    int entries = 0;
    Vec3 b{};                   // d u_local / d s for a prescribed plate coordinate
    int law = 0;                // index into laws()
    std::int64_t z_offset = 0;  // first internal state of this contact in z
  };
  struct ChainPair {
    GKChain normal, tangential;
    // Set for a bond with Coulomb friction: the whole contact law (these chains, mu, eta_slip),
    // whose ODE form gives the forces, rates and Jacobian blocks of the contact (its chains may
    // carry memory too).
    // (Held by pointer: a linear contact, the common case, then carries 16 bytes for both instead
    // of two empty 208-byte optionals; copies of the system share the immutable laws.)
    std::shared_ptr<const ContactLaw> frictional;
    // Set for a bond with flow memory and no friction: the whole contact law (these chains, which
    // carry the memory; the tangential pair shares one memory rate), used like `frictional`.
    std::shared_ptr<const ContactLaw> memory;
    int slip_count() const { return frictional ? 2 : 0; }
    // The whole law of a nonlinear contact (frictional or with memory), nullptr for a linear one.
    const ContactLaw* contact_law() const {
      return frictional ? &*frictional : (memory ? &*memory : nullptr);
    }
  };

  DemSystem(const Specimen& specimen, const BondMaterials& materials, const SystemOptions& options);

  const SystemOptions& options() const { return options_; }
  // The size estimate of this system (system_size.hpp), made before it was built.
  const SystemSizeEstimate& size_estimate() const { return size_; }
  // Refuses (vedem::Error naming `what`) when `bytes` more would not fit in physical memory.
  void require_memory_for(double bytes, const std::string& what) const;
  const SystemLayout& layout() const { return layout_; }
  std::int64_t dof() const { return layout_.dof; }
  std::int64_t state_size() const { return layout_.state; }
  int free_particles() const { return layout_.free_particles; }
  // Node index of the loaded plate (== free_particles()), or -1 when the plate is prescribed.
  int plate_node() const { return plate_node_; }
  int node_dof(int node) const { return node == plate_node_ ? 1 : 6; }
  std::int64_t node_offset(int node) const { return 6 * static_cast<std::int64_t>(node); }
  // Free-particle index of a specimen particle, or -1 (fixed or plate-bonded).
  int free_index(int particle) const { return free_index_[particle]; }
  const std::vector<Contact>& contacts() const { return contacts_; }
  const std::vector<ChainPair>& laws() const { return laws_; }
  // Mass-matrix block of node: 6x6 row-major for a particle (m I, inertia tensor), 1x1 for the
  // plate.
  std::vector<double> mass_block(int node) const;
  // Reference point of a node [m]: a free particle's mass centre; the loaded plate's is (0, 0, h),
  // on the axis its coordinate turns about or moves along.
  Vec3 node_point(int node) const;
  // Plate inertia: about z [kg m^2] (torsion) or mass [kg] (axial).
  double plate_inertia() const { return plate_inertia_; }
  // Geometry of the specimen, for stress and strain of the plate test.
  double radius_m() const { return radius_m_; }
  double height_m() const { return height_m_; }

  // dy/dt. plate_input is s(t) when the plate is prescribed, the applied load when loaded.
  void rhs(const double* y, double plate_input, double* ydot) const;
  // dv/dt from given contact forces f (3 per contact, in contact frames, in contacts() order):
  // M^-1 (-sum_c B_c^T f_c + applied plate load when loaded). vdot has dof() entries.
  void accelerations(const double* f, double plate_input, double* vdot) const;
  // The constant Jacobian dF/dy (diagonal always present) with a sparsity pattern built once.
  // Assembled on the first call (thread-safe), so solvers that never need it (the condensed
  // solver, the frequency domain, the explicit integrator) never pay for its memory.
  const CscMatrix& jacobian() const;
  bool jacobian_assembled() const;
  // Assembles the same Jacobian into J, reusing J's storage (what a re-assembly costs once the
  // memory exists; the constructor's first assembly also pays for first-touch page faults).
  void assemble_jacobian(CscMatrix& J) const;
  // true without frictional contacts and without memory contacts: then the Jacobian is constant.
  // Otherwise jacobian() and assemble_jacobian(J) give it at the reference state y = 0 (every
  // contact sticking, every memory rate at its floor).
  bool is_linear() const {
    return layout_.frictional_contacts == 0 && layout_.memory_contacts == 0;
  }
  // Throws vedem::Error naming `who`, the rule and the alternatives when the system is not linear
  // (for solvers built on constant per-law chain blocks: condensed, frequency domain).
  void require_linear(const std::string& who) const;
  // The Jacobian dF/dy at the state y (plate input s as for rhs) into J, with the same sparsity
  // pattern at every state (entries that vanish in this regime are stored as zeros). For a linear
  // system it equals assemble_jacobian(J).
  void assemble_jacobian(const double* y, double plate_input, CscMatrix& J) const;
  // Relative displacements of contact c in its frame.
  std::array<double, 3> contact_displacement(int c, const double* y, double plate_input) const;
  // Force the contact resists with, in its frame [N].
  std::array<double, 3> contact_force(int c, const double* y, double plate_input) const;
  // Torque [N m] (torsion) or axial force [N] that the contacts exert on the top plate, with the
  // sign of the load that holds it there (positive for positive s on a stiff specimen).
  double plate_reaction(const double* y, double plate_input) const;
  // Average stress tensor of each specimen particle [Pa], {xx, yy, zz, xy, xz, yz}:
  // sigma = (1/V) sum_c sym((x_c - x_p) (x) F_c), V = mass / density, F_c the force on p.
  std::vector<std::array<double, 6>> particle_stress(const double* y, double plate_input) const;
  // Displacement of every specimen particle (free, fixed, or moving with the plate) [m].
  std::vector<Vec3> particle_displacement(const double* y, double plate_input) const;

  // Instantaneous-stiffness frequency bound sqrt(max eigenvalue of M^-1 K_glassy) [rad/s] by power
  // iteration (for the explicit critical step).
  double max_frequency_rad_s(int iterations = 60) const;

 private:
  void build(const Specimen& specimen, const BondMaterials& materials);
  void add_entry(Contact& c, const Specimen& s, int particle, double sign, const Vec3& point);
  void apply_inverse_mass(int node, double* q) const;

  SystemOptions options_;
  SystemLayout layout_;
  SystemSizeEstimate size_;
  std::vector<int> free_index_;
  std::vector<int> free_particle_;  // specimen index of each free particle
  std::vector<int> plate_of_;       // -1 free, 0 fixed (bottom), 1 top plate
  std::vector<Contact> contacts_;
  std::vector<ChainPair> laws_;
  std::vector<std::array<double, 10>> inv_mass_;  // 1/m, then the 3x3 inverse inertia row-major
  std::vector<std::array<double, 10>> mass_;      // m, then the 3x3 inertia row-major
  std::vector<Vec3> x_;                           // reference points of all specimen particles
  std::vector<double> volume_;
  int plate_node_ = -1;
  double plate_inertia_ = 0.0;
  double radius_m_ = 0.0, height_m_ = 0.0;
  // The lazily assembled Jacobian; the lock is not copied (a copy gets its own).
  struct JacobianLock {
    std::mutex mutex;
    JacobianLock() = default;
    JacobianLock(const JacobianLock&) {}
    JacobianLock& operator=(const JacobianLock&) { return *this; }
  };
  mutable JacobianLock jacobian_lock_;
  mutable bool jacobian_built_ = false;
  mutable CscMatrix jacobian_;
};

}  // namespace vedem
