// Verification of one contact (vedem::ContactLaw, Model II with alpha = 0.5, no friction, no
// cut-off) against closed forms, for the seed 002 M-0 Burgers law and a 9-element GK law with
// retardation times 1e-5..1e3 s (tests/contact/laws_for_tests.hpp), both at contact level.
//
// 1. Creep under a constant force F = (-0.2, 0.05, -0.03) N applied at t = 0+: the displacement
//    in each direction must be J_d(t) F_d, J_d the chain's creep compliance
//    1/k_m + t/c_m + sum (1 - exp(-t/tau_i))/k_i, within 1e-6 relative at 81 log-spaced times
//    over 1e-4..1e4 s, (a) from the ODE form integrated by CVODE (BDF, Newton, KLU, rtol 1e-8)
//    and (b) from the incremental update.
// 2. Sinusoidal displacement u_d = u0_d sin(w t): the steady force, read by a least-squares fit of
//    a + b t + c sin wt + d cos wt over the last two whole cycles of a CVODE run, must give
//    |k*_d| within 1e-4 relative and the phase within 0.01 deg of k*_d(w) = 1/J*_d(w), at 1e-3, 1
//    and 1e3 Hz.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <vector>

#include "../../tests/contact/laws_for_tests.hpp"
#include "cvode_driver.hpp"
#include "vedem/contact/contact_law.hpp"

using namespace vedem;
using vedem::verification::CvodeRun;
using vedem::verification::OdeProblem;

namespace {

struct NamedLaw {
  const char* name;
  ContactLaw law;
};

std::vector<NamedLaw> laws() {
  return {
      {"Burgers (seed 002 M-0, 30 C)", ContactLaw::model_II(vedem::testing::burgers_chain(), 0.5)},
      {"9-element GK, tau 1e-5..1e3 s", ContactLaw::model_II(vedem::testing::gk9_chain(), 0.5)}};
}

const GKChain& chain_of(const ContactLaw& law, int d) {
  return d == 0 ? law.normal() : law.tangential();
}

std::vector<double> output_times() {  // 10 per decade, 1e-4..1e4 s
  std::vector<double> t;
  for (int k = 0; k <= 80; ++k) t.push_back(std::pow(10.0, -4.0 + 0.1 * k));
  return t;
}

const Vec3 kCreepForce{-0.2, 0.05, -0.03};  // N: compression and shear

double creep_error(const ContactLaw& law, const Vec3& u, double t) {
  double worst = 0.0;
  for (int d = 0; d < 3; ++d) {
    const double exact = chain_of(law, d).as_model().creep_compliance(t) * kCreepForce[d];
    worst = std::max(worst, std::abs(u[d] - exact) / std::abs(exact));
  }
  return worst;
}

// Under force control the displacement is not a state: f is affine in u with the constant
// diagonal df/du (here k_m per direction), so u follows from f(u, z) = F as
//   u_d = (F_d - f_d(0, z)) / (df_d/du_d) = F_d / k_m,d + sum of direction d's internal states.
Vec3 displacement_at_force(const ContactLaw& law, const double* z, const ContactJacobian& J) {
  const Vec3 f0 = law.force(Vec3{0.0, 0.0, 0.0}, z);
  Vec3 u;
  for (int d = 0; d < 3; ++d) u[d] = (kCreepForce[d] - f0[d]) / J.df_du[4 * d];
  return u;
}

}  // namespace

TEST_CASE("verify contact: creep under constant force, ODE form (CVODE) and incremental form",
          "[verify][contact]") {
  for (const auto& [name, law] : laws()) {
    const int m = law.internal_count();
    ContactJacobian J0;
    law.jacobian(Vec3{0, 0, 0}, std::vector<double>(m, 0.0).data(), false, J0);  // constant blocks

    // (a) ODE form. dz/dt = rates(u(z), z); its Jacobian by the chain rule,
    //     dz_dz + dz_du du/dz with du_d/dz_j = -(df_d/dz_j) / (df_d/du_d).
    OdeProblem p;
    p.n = m;
    p.rhs = [&law, &J0](double, const double* z, double* dz) {
      law.rates(displacement_at_force(law, z, J0), z, false, dz);
    };
    p.jacobian = [&law, &J0, m](double, const double* z, double* Jd) {
      ContactJacobian J;
      law.jacobian(displacement_at_force(law, z, J0), z, false, J);
      for (int r = 0; r < m; ++r)
        for (int c = 0; c < m; ++c) {
          double v = J.dz_dz[r * m + c];
          for (int d = 0; d < 3; ++d) v -= J.dz_du[r * 3 + d] * J.df_dz[d * m + c] / J.df_du[4 * d];
          Jd[r * m + c] = v;
        }
    };
    // Absolute tolerance 1e-10 of each direction's elastic displacement |F_d|/k_m,d: the
    // displacement is at least that, so states below it cannot matter at the 1e-6 level.
    std::vector<double> atol(m);
    for (int d = 0; d < 3; ++d)
      for (int j = 0; j < chain_of(law, d).internal_count(); ++j)
        atol[law.offset(d) + j] = 1e-10 * std::abs(kCreepForce[d]) / chain_of(law, d).k_m();
    const auto t_start = std::chrono::steady_clock::now();
    CvodeRun run(p, std::vector<double>(m, 0.0), 0.0, 1e-8, atol);
    double worst_ode = 0.0;
    for (double t : output_times()) {
      const double* z = run.advance(t);
      worst_ode = std::max(worst_ode, creep_error(law, displacement_at_force(law, z, J0), t));
    }
    const double wall_ode =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

    // (b) Incremental form. Force control per step: the step is affine in u1 with slope
    //     S_d = step stiffness of direction d's chain, so from a trial with u1 = u0,
    //     u1 = u0 + (F - f_trial) / S. From rest, a zero-length step gives the elastic response.
    //     Step schedule: dt = 1e-7 s growing by 10 % a step, cut to land on each output time
    //     (~280 steps up to 1e4 s). This is legitimate because the update is exact for a force
    //     linear over each step, and the creep force is constant after t = 0+: no step size
    //     adds truncation error, so the only error is round-off, which stays small for few steps.
    //     (A fixed step resolving tau = 1e-5 s would need ~1e9 steps to reach 1e4 s.)
    ContactState s = law.initial_state();
    Vec3 u{0.0, 0.0, 0.0};
    auto force_step = [&](double dt) {
      const auto coeffs = law.step_coefficients(dt);
      ContactState trial = s;
      const Vec3 f_trial = law.step(u, u, coeffs, trial);
      Vec3 u1;
      for (int d = 0; d < 3; ++d)
        u1[d] = u[d] + (kCreepForce[d] - f_trial[d]) /
                           (d == 0 ? coeffs.normal.stiffness : coeffs.tangential.stiffness);
      const Vec3 f = law.step(u, u1, coeffs, s);
      for (int d = 0; d < 3; ++d)
        REQUIRE(std::abs(f[d] - kCreepForce[d]) <= 1e-12 * std::abs(kCreepForce[d]));
      u = u1;
    };
    force_step(0.0);
    double t = 0.0, dt = 1e-7, worst_inc = 0.0;
    int steps = 0;
    for (double t_out : output_times()) {
      while (t < t_out) {
        const double h = std::min(dt, t_out - t);
        force_step(h);
        t = (h == t_out - t) ? t_out : t + h;
        dt *= 1.1;
        ++steps;
      }
      worst_inc = std::max(worst_inc, creep_error(law, u, t_out));
    }

    std::printf(
        "[verify_contact] creep, %s: max relative error ODE/CVODE %.3e (%s, %.3f s), "
        "incremental %.3e (%d steps)\n",
        name, worst_ode, run.counters().line().c_str(), wall_ode, worst_inc, steps);
    INFO(name);
    CHECK(worst_ode < 1e-6);
    CHECK(worst_inc < 1e-6);
  }
}

namespace {

// Least-squares fit of a + b t + c sin wt + d cos wt to (t_k, f_k): normal equations in the
// basis 1, (t - t_mid)/T, sin, cos (well conditioned over whole cycles), Gaussian elimination.
std::complex<double> fit_sine(const std::vector<double>& t, const std::vector<double>& f,
                              double w) {
  const double t_mid = 0.5 * (t.front() + t.back()), T = 2.0 * kPi / w;
  double A[4][5] = {};
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double phi[4] = {1.0, (t[k] - t_mid) / T, std::sin(w * t[k]), std::cos(w * t[k])};
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) A[i][j] += phi[i] * phi[j];
      A[i][4] += phi[i] * f[k];
    }
  }
  for (int c = 0; c < 4; ++c) {
    int piv = c;
    for (int r = c + 1; r < 4; ++r)
      if (std::abs(A[r][c]) > std::abs(A[piv][c])) piv = r;
    for (int j = 0; j < 5; ++j) std::swap(A[c][j], A[piv][j]);
    for (int r = c + 1; r < 4; ++r) {
      const double q = A[r][c] / A[c][c];
      for (int j = c; j < 5; ++j) A[r][j] -= q * A[c][j];
    }
  }
  double x[4];
  for (int i = 3; i >= 0; --i) {
    double v = A[i][4];
    for (int j = i + 1; j < 4; ++j) v -= A[i][j] * x[j];
    x[i] = v / A[i][i];
  }
  return {x[2], x[3]};  // f ~ c sin + d cos = Im((c + i d) exp(i w t))
}

double phase_deg(std::complex<double> k) { return std::atan2(k.imag(), k.real()) * 180.0 / kPi; }

}  // namespace

TEST_CASE("verify contact: steady sinusoidal response gives the complex stiffness (CVODE)",
          "[verify][contact]") {
  const Vec3 u0{1e-6, 5e-7, -8e-7};  // m, per direction
  constexpr int kCycles = 4, kSamplesPerCycle = 200;
  for (const auto& [name, law] : laws()) {
    const int m = law.internal_count();
    for (double f_Hz : {1e-3, 1.0, 1e3}) {
      const double w = omega_from_hz(f_Hz), T = 1.0 / f_Hz;
      // Started smoothly: on the exact periodic state of u0 sin(wt) at t = 0, i.e. each internal
      // displacement at Im(Z) of its steady complex amplitude Z_i = F_d / (k_i + i w c_i),
      // Z_vp = F_d / (i w c_m), F_d = k*_d u0_d. Then there is no transient to wait for, and the
      // fit measures only what the integration does to the steady cycle.
      std::vector<double> z0(m, 0.0);
      for (int d = 0; d < 3; ++d) {
        const GKChain& ch = chain_of(law, d);
        const std::complex<double> F = ch.stiffness(w) * u0[d];
        for (int i = 0; i < ch.kelvin_count(); ++i)
          z0[law.offset(d) + i] = std::imag(F / std::complex<double>(ch.k()[i], w * ch.c()[i]));
        if (ch.has_dashpot())
          z0[law.offset(d) + ch.kelvin_count()] =
              std::imag(F / std::complex<double>(0.0, w * ch.c_m()));
      }
      auto u_at = [&](double t) {
        return Vec3{u0[0] * std::sin(w * t), u0[1] * std::sin(w * t), u0[2] * std::sin(w * t)};
      };
      OdeProblem p;
      p.n = m;
      p.rhs = [&](double t, const double* z, double* dz) { law.rates(u_at(t), z, false, dz); };
      p.jacobian = [&](double t, const double* z, double* Jd) {
        ContactJacobian J;
        law.jacobian(u_at(t), z, false, J);
        for (int k = 0; k < m * m; ++k) Jd[k] = J.dz_dz[k];
      };
      // Absolute tolerance 1e-12 of the direction's amplitude: far below any state that matters.
      std::vector<double> atol(m);
      for (int d = 0; d < 3; ++d)
        for (int j = 0; j < chain_of(law, d).internal_count(); ++j)
          atol[law.offset(d) + j] = 1e-12 * std::abs(u0[d]);
      const auto t_start = std::chrono::steady_clock::now();
      CvodeRun run(p, z0, 0.0, 1e-8, atol);
      std::vector<double> ts;
      std::vector<std::vector<double>> fs(3);
      for (int k = 1; k <= kCycles * kSamplesPerCycle; ++k) {
        const double t = k * T / kSamplesPerCycle;
        const double* z = run.advance(t);
        if (k > (kCycles - 2) * kSamplesPerCycle) {  // the last two whole cycles
          const Vec3 f = law.force(u_at(t), z);
          ts.push_back(t);
          for (int d = 0; d < 3; ++d) fs[d].push_back(f[d]);
        }
      }
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
      double worst_abs = 0.0, worst_phase = 0.0, worst_cycle = 0.0;
      for (int d = 0; d < 3; ++d) {
        const std::complex<double> exact = chain_of(law, d).stiffness(w);
        const std::complex<double> k_fit = fit_sine(ts, fs[d], w) / u0[d];
        worst_abs = std::max(worst_abs, std::abs(std::abs(k_fit) / std::abs(exact) - 1.0));
        worst_phase = std::max(worst_phase, std::abs(phase_deg(k_fit) - phase_deg(exact)));
        // Successive cycles agree (no transient left): fit each of the two cycles alone.
        const std::size_t half = ts.size() / 2;
        const std::vector<double> t1(ts.begin(), ts.begin() + half),
            t2(ts.begin() + half, ts.end());
        const std::vector<double> f1(fs[d].begin(), fs[d].begin() + half),
            f2(fs[d].begin() + half, fs[d].end());
        const auto c1 = fit_sine(t1, f1, w), c2 = fit_sine(t2, f2, w);
        worst_cycle = std::max(worst_cycle, std::abs(c1 - c2) / std::abs(c2));
      }
      std::printf(
          "[verify_contact] sine %g Hz, %s: |k*| rel. error %.3e, phase error %.3e deg, "
          "cycle-to-cycle %.1e (%s, %.3f s)\n",
          f_Hz, name, worst_abs, worst_phase, worst_cycle, run.counters().line().c_str(), wall);
      INFO(name << " at " << f_Hz << " Hz");
      CHECK(worst_abs < 1e-4);
      CHECK(worst_phase < 0.01);
      CHECK(worst_cycle < 1e-4);
    }
  }
}
