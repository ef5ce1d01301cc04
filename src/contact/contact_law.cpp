#include "vedem/contact/contact_law.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "vedem/core/error.hpp"

namespace vedem {

void ContactOptions::validate() const {
  if (friction_mu) require_non_negative_finite("friction_mu", *friction_mu);
  if (slip_viscosity_N_s_m) {
    require_positive_finite("slip_viscosity_N_s_m", *slip_viscosity_N_s_m);
    if (!friction_mu)
      throw Error("slip_viscosity_N_s_m = " + format_value(*slip_viscosity_N_s_m) +
                  " is set but friction_mu is not: the slip viscosity only acts with friction");
  }
  if (tensile_strength_N) require_non_negative_finite("tensile_strength_N", *tensile_strength_N);
}

void ContactJacobian::resize(int internal_count) {
  m = internal_count;
  df_du.fill(0.0);
  df_dz.assign(3 * static_cast<std::size_t>(m), 0.0);
  dz_du.assign(static_cast<std::size_t>(m) * 3, 0.0);
  dz_dz.assign(static_cast<std::size_t>(m) * m, 0.0);
}

ContactLaw::ContactLaw(GKChain normal, GKChain tangential, const ContactOptions& options)
    : normal_(std::move(normal)), tangential_(std::move(tangential)), options_(options) {
  options_.validate();
  eta_slip_ = options_.slip_viscosity_N_s_m ? *options_.slip_viscosity_N_s_m
                                            : tangential_.k_m() * kDefaultSlipTime_s;
}

ContactLaw ContactLaw::model_II(const GKChain& normal, double alpha,
                                const ContactOptions& options) {
  require_positive_finite("alpha", alpha);
  return ContactLaw(normal, normal.scaled(alpha), options);
}

ContactLaw ContactLaw::model_I(const GKChain& normal, const GKChain& tangential,
                               const ContactOptions& options) {
  return ContactLaw(normal, tangential, options);
}

ContactLaw ContactLaw::linear_elastic(double k_n, double k_s, const ContactOptions& options) {
  require_positive_finite("k_n_N_m", k_n);
  require_positive_finite("k_s_N_m", k_s);
  return ContactLaw(GKChain(GKModel(k_n, std::nullopt, {})),
                    GKChain(GKModel(k_s, std::nullopt, {})), options);
}

int ContactLaw::offset(int direction) const {
  if (direction < 0 || direction > 2)
    throw Error("ContactLaw::offset: direction = " + std::to_string(direction) +
                " must be 0, 1 or 2");
  return direction == 0 ? 0
                        : normal_.internal_count() + (direction - 1) * tangential_.internal_count();
}

ContactState ContactLaw::initial_state() const {
  ContactState s;
  s.z.assign(internal_count(), 0.0);
  return s;
}

double ContactLaw::normal_chain_force(double u_n, const double* z) const {
  return normal_.force(u_n, z);
}

// ---------------------------------------------------------------------------------------------
// ODE form
// ---------------------------------------------------------------------------------------------

Vec3 ContactLaw::force(const Vec3& u, const double* z, bool broken) const {
  Vec3 f;
  f[0] = normal_chain_force(u[0], z);
  if (broken && f[0] > 0.0) f[0] = 0.0;  // open: a broken bond carries no tension
  const double* s = has_friction() ? z + slip_offset() : nullptr;
  for (int k = 1; k <= 2; ++k) f[k] = tangential_.force(u[k] - (s ? s[k - 1] : 0.0), z + offset(k));
  return f;
}

void ContactLaw::rates(const Vec3& u, const double* z, bool broken, double* dz) const {
  const Vec3 f = force(u, z, broken);
  normal_.rates_at_force(f[0], z, dz);
  const double rt = tangential_memory_rate(f);  // one rate for both tangents (0 without memory)
  for (int k = 1; k <= 2; ++k)
    tangential_.rates_at_force_and_rate(f[k], rt, z + offset(k), dz + offset(k));
  if (has_friction()) {
    double* ds = dz + slip_offset();
    const double ft = std::hypot(f[1], f[2]);
    const double excess = ft - *options_.friction_mu * std::max(0.0, -f[0]);
    if (excess > 0.0) {  // implies ft > 0
      ds[0] = excess / eta_slip_ * f[1] / ft;
      ds[1] = excess / eta_slip_ * f[2] / ft;
    } else {
      ds[0] = ds[1] = 0.0;
    }
  }
}

void ContactLaw::jacobian(const Vec3& u, const double* z, bool broken, ContactJacobian& J) const {
  const int m = internal_count();
  J.resize(m);
  const Vec3 f = force(u, z, broken);
  // Force gradients: row d of (df_du | df_dz).
  auto Fu = [&](int d, int col) -> double& { return J.df_du[3 * d + col]; };
  auto Fz = [&](int d, int col) -> double& {
    return J.df_dz[static_cast<std::size_t>(d) * m + col];
  };
  const bool open = broken && normal_chain_force(u[0], z) > 0.0;
  if (!open) {
    Fu(0, 0) = normal_.k_m();
    for (int j = 0; j < normal_.internal_count(); ++j) Fz(0, j) = -normal_.k_m();
  }
  for (int k = 1; k <= 2; ++k) {
    Fu(k, k) = tangential_.k_m();
    for (int j = 0; j < tangential_.internal_count(); ++j)
      Fz(k, offset(k) + j) = -tangential_.k_m();
    if (has_friction()) Fz(k, slip_offset() + k - 1) = -tangential_.k_m();
  }
  // Rate rows as combinations of force rows: row r += a * (force row d), plus diagonal terms.
  auto add_force_row = [&](int r, int d, double a) {
    for (int col = 0; col < 3; ++col)
      J.dz_du[static_cast<std::size_t>(r) * 3 + col] += a * Fu(d, col);
    for (int col = 0; col < m; ++col)
      J.dz_dz[static_cast<std::size_t>(r) * m + col] += a * Fz(d, col);
  };
  for (int d = 0; d < 3; ++d) {
    const GKChain& ch = d == 0 ? normal_ : tangential_;
    const int o = offset(d);
    for (int i = 0; i < ch.kelvin_count(); ++i) {  // dz_i = (f_d - k_i z_i) / c_i
      add_force_row(o + i, d, 1.0 / ch.c()[i]);
      J.dz_dz[static_cast<std::size_t>(o + i) * m + o + i] -= ch.k()[i] / ch.c()[i];
    }
    if (ch.has_dashpot()) add_force_row(o + ch.kelvin_count(), d, 1.0 / ch.c_m());  // f_d / c_m
  }
  // Flow memory: dq_i -= r q_i, dp_i = r q_i, r = sqrt(F^2 + eps^2) / (c_m u_c) over the force
  // components F of the chain's group (f_n; or f_t1 and f_t2), dr/df_g = f_g / ((c_m u_c)^2 r):
  //   d(r q_i) = r dq_i + q_i sum_g dr/df_g (force row g).
  for (int grp = 0; grp < 2; ++grp) {
    const GKChain& ch = grp == 0 ? normal_ : tangential_;
    if (!ch.has_memory()) continue;
    const double r = grp == 0 ? normal_memory_rate(f) : tangential_memory_rate(f);
    const double cu = ch.c_m() * ch.memory_displacement_m();
    const int first = grp == 0 ? 0 : 1, last = grp == 0 ? 0 : 2;
    for (int d = first; d <= last; ++d) {
      const int o = offset(d);
      for (int i = 0; i < ch.kelvin_count(); ++i) {
        const int qi = o + i, pi = o + ch.memory_offset() + i;
        const double q = z[qi];
        for (int g = first; g <= last; ++g) {
          const double a = q * f[g] / (cu * cu * r);
          add_force_row(qi, g, -a);
          add_force_row(pi, g, a);
        }
        J.dz_dz[static_cast<std::size_t>(qi) * m + qi] -= r;
        J.dz_dz[static_cast<std::size_t>(pi) * m + qi] += r;
      }
    }
  }
  if (has_friction()) {
    // ds = (1/eta) (f_t - cap f_t/|f_t|), cap = mu max(0, -f_n), while |f_t| > cap:
    //   d ds / d f_t = (1/eta) (I - cap/|f_t| (I - e e^T)),  e = f_t / |f_t|,
    //   d ds / d f_n = (mu/eta) e  when f_n < 0.
    const double mu = *options_.friction_mu;
    const double ft = std::hypot(f[1], f[2]);
    const double cap = mu * std::max(0.0, -f[0]);
    if (ft - cap > 0.0) {
      const double e[2] = {f[1] / ft, f[2] / ft};
      const int so = slip_offset();
      for (int a = 0; a < 2; ++a) {
        for (int b = 0; b < 2; ++b) {
          const double D =
              ((a == b ? 1.0 : 0.0) - cap / ft * ((a == b ? 1.0 : 0.0) - e[a] * e[b])) / eta_slip_;
          add_force_row(so + a, 1 + b, D);
        }
        if (f[0] < 0.0) add_force_row(so + a, 0, mu / eta_slip_ * e[a]);
      }
    }
  }
}

void ContactLaw::jacobian_pattern(ContactJacobian& P) const {
  const int m = internal_count();
  P.resize(m);
  auto mark_force = [&](int d) {  // force of direction d depends on u_d, its chain and its slip
    P.df_du[3 * d + d] = 1.0;
    const GKChain& ch = d == 0 ? normal_ : tangential_;
    for (int j = 0; j < ch.internal_count(); ++j)
      P.df_dz[static_cast<std::size_t>(d) * m + offset(d) + j] = 1.0;
    if (d > 0 && has_friction())
      P.df_dz[static_cast<std::size_t>(d) * m + slip_offset() + d - 1] = 1.0;
  };
  for (int d = 0; d < 3; ++d) mark_force(d);
  auto mark_row = [&](int r, int d) {
    for (int col = 0; col < 3; ++col)
      if (P.df_du[3 * d + col] != 0.0) P.dz_du[static_cast<std::size_t>(r) * 3 + col] = 1.0;
    for (int col = 0; col < m; ++col)
      if (P.df_dz[static_cast<std::size_t>(d) * m + col] != 0.0)
        P.dz_dz[static_cast<std::size_t>(r) * m + col] = 1.0;
  };
  for (int d = 0; d < 3; ++d) {
    const GKChain& ch = d == 0 ? normal_ : tangential_;
    for (int i = 0; i < ch.internal_count(); ++i) {
      mark_row(offset(d) + i, d);
      P.dz_dz[static_cast<std::size_t>(offset(d) + i) * m + offset(d) + i] = 1.0;
    }
    if (!ch.has_memory()) continue;
    // Memory: q_i and p_i rows depend on the force rows of the chain's group (the other tangent's
    // too, through the shared rate) and p_i on q_i.
    for (int i = 0; i < ch.kelvin_count(); ++i) {
      const int qi = offset(d) + i, pi = offset(d) + ch.memory_offset() + i;
      for (int g = (d == 0 ? 0 : 1); g <= (d == 0 ? 0 : 2); ++g) {
        mark_row(qi, g);
        mark_row(pi, g);
      }
      P.dz_dz[static_cast<std::size_t>(pi) * m + qi] = 1.0;
    }
  }
  if (has_friction())
    for (int a = 0; a < 2; ++a)
      for (int d = 0; d < 3; ++d) mark_row(slip_offset() + a, d);
}

double ContactLaw::bond_margin(const Vec3& u, const double* z, bool broken) const {
  if (!has_tension_cutoff() || broken) return 1.0;
  return *options_.tensile_strength_N - normal_chain_force(u[0], z);
}

bool ContactLaw::break_if_exceeded(const Vec3& u, const double* z, bool& broken) const {
  if (broken || !has_tension_cutoff()) return false;
  if (normal_chain_force(u[0], z) > *options_.tensile_strength_N) {
    broken = true;
    return true;
  }
  return false;
}

// ---------------------------------------------------------------------------------------------
// Incremental form
// ---------------------------------------------------------------------------------------------

ContactLaw::StepCoefficients ContactLaw::step_coefficients(double dt) const {
  return {normal_.step_coefficients(dt), tangential_.step_coefficients(dt)};
}

Vec3 ContactLaw::step(const Vec3& u0, const Vec3& u1, double dt, ContactState& s) const {
  return step(u0, u1, step_coefficients(dt), s);
}

Vec3 ContactLaw::step(const Vec3& u0, const Vec3& u1, const StepCoefficients& c,
                      ContactState& s) const {
  if (static_cast<int>(s.z.size()) != internal_count())
    throw Error("ContactLaw::step: state size " + std::to_string(s.z.size()) +
                " must be internal_count() = " + std::to_string(internal_count()));
  return step(u0, u1, c.normal, c.tangential, s.z.data(), s.broken);
}

Vec3 ContactLaw::step(const Vec3& u0, const Vec3& u1, const GKChain::StepCoefficients& cn,
                      const GKChain::StepCoefficients& ct, double* z, bool& broken) const {
  const Vec3 f0 = force(u0, z, broken);
  Vec3 f1;
  // Memory (Strang splitting): the first half of the transfer at the start force's rates.
  if (has_memory()) {
    normal_.transfer_memory(normal_memory_rate(f0), 0.5 * cn.dt, z);
    const double rt = tangential_memory_rate(f0);
    for (int k = 1; k <= 2; ++k) tangential_.transfer_memory(rt, 0.5 * ct.dt, z + offset(k));
  }

  // Normal direction, with the tension cut-off.
  f1[0] = normal_.trial_force(f0[0], u1[0], cn, z);
  if (!broken && has_tension_cutoff() && f1[0] > *options_.tensile_strength_N) broken = true;
  if (broken && f1[0] > 0.0) f1[0] = 0.0;  // open: relax at zero force, the rest is a gap
  normal_.advance(f0[0], f1[0], cn, z);

  // Tangential directions: trial with the slip held, then the Coulomb return mapping.
  double* slip = has_friction() ? z + slip_offset() : nullptr;
  for (int k = 1; k <= 2; ++k)
    f1[k] = tangential_.trial_force(f0[k], u1[k] - (slip ? slip[k - 1] : 0.0), ct, z + offset(k));
  bool slipping = false;
  if (slip) {
    const double mu = *options_.friction_mu;
    const double cap = mu * std::max(0.0, -f1[0]);
    const double ft = std::hypot(f1[1], f1[2]);
    if (ft > cap) {
      double target = cap;  // rate independent: back onto the cone
      if (options_.slip_viscosity_N_s_m) {
        // Viscoplastic: the excess e over the cap obeys de/dt = (e_trial - e0) / dt - e / tau,
        // tau = eta_slip / k_step, whose exact solution over the step is
        //   e(dt) = e0 exp(-h) + (e_trial - e0) (1 - exp(-h)) / h,  h = dt / tau.
        const double e0 = std::max(0.0, std::hypot(f0[1], f0[2]) - mu * std::max(0.0, -f0[0]));
        const double et = ft - cap;
        const double h = ct.dt * ct.stiffness / eta_slip_;
        const double decay = std::exp(-h), gain = h > 0.0 ? -std::expm1(-h) / h : 1.0;
        target = cap + std::clamp(e0 * decay + (et - e0) * gain, 0.0, et);
      }
      if (target < ft) {
        slipping = true;
        f1[1] *= target / ft;
        f1[2] *= target / ft;
      }
    }
  }
  for (int k = 1; k <= 2; ++k) {
    tangential_.advance(f0[k], f1[k], ct, z + offset(k));
    // The chain now sits at displacement(f1, z); what u_t has beyond that is slip (along f_t,
    // because the step is affine in the end force with the same stiffness in t1 and t2).
    if (slipping) slip[k - 1] = u1[k] - tangential_.displacement(f1[k], z + offset(k));
  }
  // The second half of the memory transfer at the end force's rates (it keeps every q_i + p_i,
  // so the force and the slips above stay as they are).
  if (has_memory()) {
    normal_.transfer_memory(normal_memory_rate(f1), 0.5 * cn.dt, z);
    const double rt = tangential_memory_rate(f1);
    for (int k = 1; k <= 2; ++k) tangential_.transfer_memory(rt, 0.5 * ct.dt, z + offset(k));
  }
  return f1;
}

}  // namespace vedem
