#include "vedem/integrate/explicit_integrator.hpp"

#include <chrono>
#include <cmath>

#include "vedem/core/error.hpp"
#include "vedem/core/timing.hpp"

namespace vedem {

void ExplicitOptions::validate() const {
  if (!(safety > 0.0 && safety <= 1.0))
    throw Error("safety = " + format_value(safety) + " must be in (0, 1]");
  require_non_negative_finite("dt_s", dt_s);
}

ExplicitIntegrator::ExplicitIntegrator(const DemSystem& system, PlateInput input,
                                       const ExplicitOptions& o)
    : sys_(system), input_(std::move(input)) {
  o.validate();
  // Its state, acceleration and force vectors and the caller's copy of the state.
  system.require_memory_for(4.0 * 8.0 * system.size_estimate().states,
                            "the explicit integrator's 4 state vectors");
  // Power iteration underestimates w_max slightly; 100 iterations on these spectra are within a
  // few per cent, which the safety factor covers.
  const double wmax = system.max_frequency_rad_s(100);
  if (!(wmax > 0.0))
    throw Error("explicit integrator: the system has no inertial modes (no free DOF)");
  dt_crit_ = 2.0 / wmax;
  dt_ = o.dt_s > 0.0 ? o.dt_s : o.safety * dt_crit_;
  if (dt_ > dt_crit_)
    throw Error("explicit dt_s = " + format_value(dt_) + " s must not exceed the critical step " +
                format_value(dt_crit_) + " s");
}

void ExplicitIntegrator::reset(double t0, const std::vector<double>& y0) {
  if (static_cast<std::int64_t>(y0.size()) != sys_.state_size())
    throw Error("explicit reset: state has " + std::to_string(y0.size()) + " entries, the system " +
                std::to_string(sys_.state_size()));
  t_ = t0;
  y_ = y0;
  const std::size_t nc = sys_.contacts().size();
  f_.resize(3 * nc);
  for (std::size_t c = 0; c < nc; ++c) {
    const auto f = sys_.contact_force(static_cast<int>(c), y_.data(), input_(t_));
    for (int d = 0; d < 3; ++d) f_[3 * c + d] = f[d];
  }
  a_.resize(sys_.dof());
  sys_.accelerations(f_.data(), input_(t_), a_.data());
}

void ExplicitIntegrator::step(double h) {
  const std::int64_t nd = sys_.dof();
  double* q = y_.data();
  double* v = y_.data() + nd;
  double* z = y_.data() + 2 * nd;
  const double p0 = input_(t_), p1 = input_(t_ + h);
  // Contact displacements at the start, before q moves.
  const std::size_t nc = sys_.contacts().size();
  thread_local std::vector<std::array<double, 3>> u0;
  u0.resize(nc);
  for (std::size_t c = 0; c < nc; ++c)
    u0[c] = sys_.contact_displacement(static_cast<int>(c), y_.data(), p0);
  for (std::int64_t k = 0; k < nd; ++k) {
    v[k] += 0.5 * h * a_[k];
    q[k] += h * v[k];
  }
  // Consecutive advances to equally spaced outputs give steps equal up to the rounding of
  // tout - t (a few ulps): recomputing every law's exponentials for those (0.15 s per output on
  // the seed 002 specimen, more than the steps between two outputs at 100 Hz) changes nothing
  // that matters, so coefficients are kept while h stays within 1e-12 of theirs.
  if (!(std::abs(h - coeffs_h_) <= 1e-12 * h)) {
    coeffs_.clear();
    for (const auto& law : sys_.laws())
      coeffs_.push_back({law.normal.step_coefficients(h), law.tangential.step_coefficients(h)});
    coeffs_h_ = h;
  }
  for (std::size_t c = 0; c < nc; ++c) {
    const auto& ct = sys_.contacts()[c];
    const auto& law = sys_.laws()[ct.law];
    const auto& k = coeffs_[ct.law];
    const auto u1 = sys_.contact_displacement(static_cast<int>(c), y_.data(), p1);
    const int nn = law.normal.internal_count(), nt = law.tangential.internal_count();
    double* zc = z + ct.z_offset;
    // Friction or flow memory: the whole contact's step (ContactLaw::step: the chains' steps with
    // the Coulomb update and/or the Strang-split memory transfer at the shared tangential rate).
    if (const ContactLaw* cl = law.contact_law()) {
      bool broken = false;
      const Vec3 fc = cl->step(u0[c], u1, k[0], k[1], zc, broken);
      for (int d = 0; d < 3; ++d) f_[3 * c + d] = fc[d];
      continue;
    }
    f_[3 * c] = law.normal.step(u0[c][0], u1[0], k[0], zc);
    f_[3 * c + 1] = law.tangential.step(u0[c][1], u1[1], k[1], zc + nn);
    f_[3 * c + 2] = law.tangential.step(u0[c][2], u1[2], k[1], zc + nn + nt);
  }
  sys_.accelerations(f_.data(), p1, a_.data());
  for (std::int64_t k = 0; k < nd; ++k) v[k] += 0.5 * h * a_[k];
  t_ += h;
  ++steps_;
}

void ExplicitIntegrator::advance(double tout, std::vector<double>& y) {
  if (y_.empty()) throw Error("explicit integrator: advance before reset");
  const auto t0 = std::chrono::steady_clock::now();
  interrupted_ = false;
  const double span = tout - t_;
  if (span > 0.0) {
    const long n = static_cast<long>(std::ceil(span / dt_ * (1.0 - 1e-12)));
    const double h = span / static_cast<double>(n);
    const double start = t_;
    auto last_poll = t0;
    for (long i = 1; i <= n; ++i) {
      step(h);
      t_ = start + h * static_cast<double>(i);  // no drift of the time from summing h
      if (poll_ && i % 64 == 0 && i < n) {
        const auto now = std::chrono::steady_clock::now();
        if (std::chrono::duration<double>(now - last_poll).count() >= poll_every_s_) {
          last_poll = now;
          if (poll_()) {  // interrupted: t_ < tout, y_ the state at t_
            interrupted_ = true;
            break;
          }
        }
      }
    }
  }
  wall_s_ += seconds_since(t0);
  for (double v : y_)
    if (!std::isfinite(v))
      throw Error("explicit integrator: non-finite state at t = " + format_value(t_) + " s");
  y = y_;
}

void ExplicitIntegrator::set_interrupt(std::function<bool()> poll, double every_wall_s) {
  if (!(every_wall_s >= 0.0))
    throw Error("explicit integrator: every_wall_s = " + format_value(every_wall_s) +
                " must be >= 0");
  poll_ = std::move(poll);
  poll_every_s_ = every_wall_s;
}

IntegratorSummary ExplicitIntegrator::summary() const {
  IntegratorSummary s;
  s.integrator = "explicit";
  s.steps = steps_;
  s.rhs_evals = steps_;
  s.dt_s = dt_;
  s.mass_scale = sys_.options().mass_scale;
  s.wall_s = wall_s_;
  return s;
}

}  // namespace vedem
