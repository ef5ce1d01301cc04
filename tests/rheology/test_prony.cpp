// The exact GK -> Prony (generalized Maxwell) interconversion.
#include <catch2/catch.hpp>
#include <cmath>

#include "vedem/core/error.hpp"
#include "vedem/rheology/prony.hpp"
#include "wide_gk.hpp"

using namespace vedem;
using vedem::testing::wide_gk;

namespace {

// Seed 002 Table 2, M-0 at 30 C in SI: retardation times 1e-3 .. 1e5 s.
GKModel seed002_m0_30C() {
  const double k = 1e3;
  return GKModel::generalized_kelvin(3.4e5 * k, 3e3 * k,
                                     {{2.3e5 * k, 230 * k},
                                      {1.2e5 * k, 1.2e3 * k},
                                      {2.7e4 * k, 2.7e3 * k},
                                      {5.9e3 * k, 5.9e3 * k},
                                      {1.3e3 * k, 1.3e4 * k},
                                      {350 * k, 3.5e4 * k},
                                      {190 * k, 1.9e5 * k},
                                      {5.2 * k, 5.2e4 * k},
                                      {4.5e3 * k, 4.5e8 * k}});
}

// int_0^t G(t - s) J(s) ds in closed form (long double): every term is a product of exponentials.
long double convolution(const PronySeries& p, const GKModel& m, long double t) {
  const long double a = 1.0L / m.Em_Pa();
  const long double b = m.has_free_dashpot() ? 1.0L / m.Cm_Pa_s() : 0.0L;
  long double sum_c = 0.0L;
  for (const auto& k : m.kelvin()) sum_c += 1.0L / k.E_Pa;
  // int_0^t G(u) du and int_0^t G(u) (t - u) du
  long double I0 = p.G_e_Pa * t, I1 = p.G_e_Pa * t * t / 2.0L;
  for (const auto& e : p.elements) {
    const long double l = e.lambda_s, g = e.G_Pa, em1 = -std::expm1(-t / l);
    I0 += g * l * em1;
    I1 += g * l * (t - l * em1);
  }
  long double out = (a + sum_c) * I0 + b * I1;
  for (const auto& k : m.kelvin()) {
    const long double tau = k.tau_s(), c = 1.0L / k.E_Pa;
    long double Ik = p.G_e_Pa * tau * (-std::expm1(-t / tau));
    for (const auto& e : p.elements) {
      const long double l = e.lambda_s;
      Ik += e.G_Pa * (std::exp(-t / tau) - std::exp(-t / l)) / (1.0L / l - 1.0L / tau);
    }
    out -= c * Ik;
  }
  return out;
}

}  // namespace

TEST_CASE("Prony series of a Maxwell law is the law itself") {
  const auto p = to_prony(GKModel::maxwell(2e6, 4e3));
  REQUIRE(p.elements.size() == 1);
  CHECK(p.elements[0].G_Pa == Approx(2e6).epsilon(1e-14));
  CHECK(p.elements[0].lambda_s == Approx(2e-3).epsilon(1e-14));
  CHECK(p.G_e_Pa == 0.0);
}

TEST_CASE("Prony series reproduces G*(w) and the limits of the GK law") {
  for (const auto& m : {seed002_m0_30C(), wide_gk(false), wide_gk(true)}) {
    const auto p = to_prony(m);
    // A liquid has N + 1 relaxation times, a solid N.
    CHECK(p.elements.size() == m.kelvin_count() + (m.is_solid() ? 0u : 1u));
    // G(0+) = Em; G(inf) = equilibrium modulus. Root-finding to double resolution makes both exact
    // to a few ulps times the number of terms.
    CHECK(p.glassy_modulus_Pa() == Approx(m.Em_Pa()).epsilon(1e-12));
    CHECK(p.G_e_Pa == Approx(m.equilibrium_modulus_Pa()).margin(1e-9 * m.Em_Pa()));
    for (double lw = -9; lw <= 7; lw += 0.25) {
      const double w = std::pow(10.0, lw);
      const auto G = m.modulus(w), Gp = p.modulus(w);
      CHECK(std::abs(Gp - G) <= 1e-10 * std::abs(G));
    }
    for (const auto& e : p.elements) {
      CHECK(e.G_Pa > 0.0);
      CHECK(e.lambda_s > 0.0);
    }
  }
}

TEST_CASE("Prony G(t) and GK J(t) satisfy int_0^t G(t-s) J(s) ds = t within 1e-6") {
  for (const auto& m : {seed002_m0_30C(), wide_gk(false), wide_gk(true)}) {
    const auto p = to_prony(m);
    double worst = 0.0;
    for (double lt = -6; lt <= 5; lt += 0.5) {
      const long double t = std::pow(10.0L, static_cast<long double>(lt));
      worst = std::max(worst, static_cast<double>(std::abs(convolution(p, m, t) / t - 1.0L)));
    }
    INFO("kind " << m.kind() << " worst relative error " << worst);
    CHECK(worst < 1e-6);
  }
}

TEST_CASE("Prony conversion needs a free spring") {
  CHECK_THROWS_AS(to_prony(GKModel::kelvin_voigt(1e6, 1e3)), Error);
}
