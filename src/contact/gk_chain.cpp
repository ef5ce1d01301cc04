#include "vedem/contact/gk_chain.hpp"

#include <cmath>
#include <string>

#include "vedem/core/error.hpp"

namespace vedem {

namespace {

// g(h) = 1 - (1 - exp(-h)) / h, the weight of the end force in the exact response of a Kelvin
// element to a force linear over the step. For small h the closed form loses digits to
// cancellation (g ~ h/2), so a Taylor series is used there; at h = 0.02 its first dropped term is
// 2 h^6 / 9! ~ 4e-16 relative.
double end_weight(double h) {
  if (h < 0.02)
    return h *
           (1.0 / 2 -
            h * (1.0 / 6 - h * (1.0 / 24 -
                                h * (1.0 / 120 - h * (1.0 / 720 - h * (1.0 / 5040 - h / 40320))))));
  return 1.0 + std::expm1(-h) / h;
}

}  // namespace

GKChain::GKChain(const GKModel& law) {
  if (!law.has_free_spring())
    throw Error("GKChain: the contact law (a " + law.kind() +
                " law) has no free spring k_m; a contact law must have one");
  k_m_ = law.Em_Pa();
  c_m_ = law.has_free_dashpot() ? law.Cm_Pa_s() : 0.0;
  k_.reserve(law.kelvin_count());
  c_.reserve(law.kelvin_count());
  for (const auto& e : law.kelvin()) {
    k_.push_back(e.E_Pa);
    c_.push_back(e.C_Pa_s);
  }
}

GKChain GKChain::from_macro(const GKModel& macro, double area_m2, double length_m, double delta) {
  require_positive_finite("area_m2", area_m2);
  require_positive_finite("length_m", length_m);
  require_positive_finite("delta", delta);
  return GKChain(macro.scaled(area_m2 / length_m * delta));
}

GKChain GKChain::from_macro(const GKModel& macro, double area_m2, double length_m, double delta,
                            std::optional<double> memory_strain) {
  GKChain c = from_macro(macro, area_m2, length_m, delta);
  if (!memory_strain) return c;
  require_positive_finite("memory_strain", *memory_strain);
  return c.with_memory(*memory_strain * length_m);
}

GKChain GKChain::with_memory(double u_c) const {
  require_positive_finite("memory_displacement_m", u_c);
  GKChain out = *this;
  // Only where it acts (a free dashpot that flows, Kelvin elements that store): elsewhere the
  // chain stays exactly the linear one.
  out.u_c_ = has_dashpot() && kelvin_count() > 0 ? u_c : 0.0;
  return out;
}

double GKChain::memory_rate(double f1, double f2) const {
  if (!has_memory()) return 0.0;
  const double eps = kMemoryForceEpsilon * k_m_ * u_c_;
  return std::sqrt(f1 * f1 + f2 * f2 + eps * eps) / (c_m_ * u_c_);
}

void GKChain::transfer_memory(double r, double dt, double* z) const {
  if (!has_memory()) return;
  const double one_minus_e = -std::expm1(-r * dt);
  const int n = kelvin_count(), o = memory_offset();
  for (int i = 0; i < n; ++i) {
    const double moved = z[i] * one_minus_e;
    z[i] -= moved;
    z[o + i] += moved;
  }
}

GKChain GKChain::scaled(double factor) const {
  require_positive_finite("GKChain::scaled factor", factor);
  GKChain out = *this;
  out.k_m_ *= factor;
  out.c_m_ *= factor;
  for (auto& k : out.k_) k *= factor;
  for (auto& c : out.c_) c *= factor;
  return out;
}

GKModel GKChain::as_model() const {
  std::vector<KelvinElement> kelvin;
  kelvin.reserve(k_.size());
  for (std::size_t i = 0; i < k_.size(); ++i) kelvin.push_back({k_[i], c_[i]});
  return GKModel(k_m_, has_dashpot() ? std::optional<double>(c_m_) : std::nullopt,
                 std::move(kelvin));
}

double GKChain::force(double u, const double* z) const {
  double s = 0.0;
  for (int j = 0; j < internal_count(); ++j) s += z[j];
  return k_m_ * (u - s);
}

double GKChain::displacement(double f, const double* z) const {
  double s = 0.0;
  for (int j = 0; j < internal_count(); ++j) s += z[j];
  return f / k_m_ + s;
}

void GKChain::rates_at_force(double f, const double* z, double* dz) const {
  rates_at_force_and_rate(f, memory_rate(f), z, dz);
}

void GKChain::rates_at_force_and_rate(double f, double r, const double* z, double* dz) const {
  const int n = kelvin_count();
  for (int i = 0; i < n; ++i) dz[i] = (f - k_[i] * z[i]) / c_[i];
  if (has_dashpot()) dz[n] = f / c_m_;
  if (has_memory()) {
    const int o = memory_offset();
    for (int i = 0; i < n; ++i) {
      const double moved = r * z[i];
      dz[i] -= moved;
      dz[o + i] = moved;
    }
  }
}

void GKChain::rates(double u, const double* z, double* dz) const {
  rates_at_force(force(u, z), z, dz);
}

void GKChain::rate_jacobian(double* dz_du, double* dz_dz) const {
  if (has_memory())
    throw Error("GKChain::rate_jacobian: the chain has flow memory (memory_displacement_m = " +
                format_value(u_c_) +
                "), whose Jacobian depends on the state; use ContactLaw::jacobian at the state");
  const int n = kelvin_count();
  const int m = internal_count();
  for (int i = 0; i < n; ++i) {
    dz_du[i] = k_m_ / c_[i];
    for (int j = 0; j < m; ++j) dz_dz[i * m + j] = -k_m_ / c_[i];
    dz_dz[i * m + i] -= k_[i] / c_[i];
  }
  if (has_dashpot()) {
    dz_du[n] = k_m_ / c_m_;
    for (int j = 0; j < m; ++j) dz_dz[n * m + j] = -k_m_ / c_m_;
  }
}

GKChain::StepCoefficients GKChain::step_coefficients(double dt) const {
  require_non_negative_finite("dt", dt);
  StepCoefficients s;
  s.dt = dt;
  const int n = kelvin_count();
  s.e.resize(n);
  s.w0.resize(n);
  s.w1.resize(n);
  double compliance = 1.0 / k_m_;
  for (int i = 0; i < n; ++i) {
    const double h = dt * k_[i] / c_[i];
    const double one_minus_e = -std::expm1(-h);
    const double g = end_weight(h);
    s.e[i] = 1.0 - one_minus_e;
    s.w0[i] = (one_minus_e - g) / k_[i];
    s.w1[i] = g / k_[i];
    compliance += s.w1[i];
  }
  if (has_dashpot()) {
    s.half_dt_over_cm = 0.5 * dt / c_m_;
    compliance += s.half_dt_over_cm;
  }
  s.stiffness = 1.0 / compliance;
  return s;
}

double GKChain::step_stiffness(double dt) const {
  require_non_negative_finite("dt", dt);
  double compliance = 1.0 / k_m_;
  for (int i = 0; i < kelvin_count(); ++i) compliance += end_weight(dt * k_[i] / c_[i]) / k_[i];
  if (has_dashpot()) compliance += 0.5 * dt / c_m_;
  return 1.0 / compliance;
}

// Relation to seed 002 eqs 8-12: the same pseudo-elastic structure (f1 = f0 + C_t^-1 du_bar),
// but seed 002 weights the end force in element i by dt/(2 c_i) exp(-dt/(2 tau_i)), which agrees
// with the exact g_i / k_i only to leading order in dt/tau_i and tends to 0 instead of 1/k_i for
// an element much faster than the step. Here the weights are the exact ones for a linear force.
//
// With z_j(dt) = a_j + b_j f1 for every internal displacement (a_j from z and f0, b_j = w1_j or
// dt/(2 c_m)), the end force f1 = k_m (u1 - sum_j z_j(dt)) is linear in itself:
//   f1 = (u1 - sum_j a_j) / (1/k_m + sum_j b_j) = stiffness (u1 - sum_j a_j).
double GKChain::trial_force(double f0, double u1, const StepCoefficients& s,
                            const double* z) const {
  const int n = kelvin_count();
  double a = 0.0;
  for (int i = 0; i < n; ++i) a += s.e[i] * z[i] + s.w0[i] * f0;
  if (has_dashpot()) a += z[n] + s.half_dt_over_cm * f0;
  if (has_memory())  // the permanent offsets do not move during the linear step
    for (int i = 0; i < n; ++i) a += z[memory_offset() + i];
  return s.stiffness * (u1 - a);
}

void GKChain::advance(double f0, double f1, const StepCoefficients& s, double* z) const {
  const int n = kelvin_count();
  for (int i = 0; i < n; ++i) z[i] = s.e[i] * z[i] + s.w0[i] * f0 + s.w1[i] * f1;
  if (has_dashpot()) z[n] += s.half_dt_over_cm * (f0 + f1);
}

double GKChain::step(double u0, double u1, const StepCoefficients& s, double* z) const {
  const double f0 = force(u0, z);
  transfer_memory(memory_rate(f0), 0.5 * s.dt, z);  // Strang: half the transfer at r(f0)
  const double f1 = trial_force(f0, u1, s, z);
  advance(f0, f1, s, z);
  transfer_memory(memory_rate(f1), 0.5 * s.dt, z);  // and half at r(f1)
  return f1;
}

// Without precomputed coefficients: the same update in two passes over the elements (no
// allocation); the first pass stores the f0 part of each new z_i in place.
double GKChain::step(double u0, double u1, double dt, double* z) const {
  require_non_negative_finite("dt", dt);
  const int n = kelvin_count();
  const double f0 = force(u0, z);
  transfer_memory(memory_rate(f0), 0.5 * dt, z);  // Strang splitting, as in the other step()
  double a = 0.0, compliance = 1.0 / k_m_;
  for (int i = 0; i < n; ++i) {
    const double h = dt * k_[i] / c_[i];
    const double one_minus_e = -std::expm1(-h);
    const double g = end_weight(h);
    z[i] = (1.0 - one_minus_e) * z[i] + (one_minus_e - g) / k_[i] * f0;
    a += z[i];
    compliance += g / k_[i];
  }
  const double half = has_dashpot() ? 0.5 * dt / c_m_ : 0.0;
  if (has_dashpot()) {
    z[n] += half * f0;
    a += z[n];
    compliance += half;
  }
  if (has_memory())
    for (int i = 0; i < n; ++i) a += z[memory_offset() + i];
  const double f1 = (u1 - a) / compliance;
  for (int i = 0; i < n; ++i) z[i] += end_weight(dt * k_[i] / c_[i]) / k_[i] * f1;
  if (has_dashpot()) z[n] += half * f1;
  transfer_memory(memory_rate(f1), 0.5 * dt, z);
  return f1;
}

std::complex<double> GKChain::stiffness(double omega) const {
  require_non_negative_finite("omega_rad_s", omega);
  if (omega == 0.0 && has_dashpot()) return 0.0;  // a liquid has no static stiffness
  std::complex<double> J = 1.0 / k_m_;
  if (has_dashpot()) J += 1.0 / std::complex<double>(0.0, omega * c_m_);
  for (std::size_t i = 0; i < k_.size(); ++i) J += 1.0 / std::complex<double>(k_[i], omega * c_[i]);
  return 1.0 / J;
}

}  // namespace vedem
