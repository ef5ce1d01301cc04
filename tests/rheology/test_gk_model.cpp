// Tests of the macroscopic GK family: closed forms, limits, validation, seed 002 Table 1.
#include <catch2/catch.hpp>
#include <cmath>

#include "vedem/core/error.hpp"
#include "vedem/rheology/gk_model.hpp"

using namespace vedem;

namespace {
// Seed 002 Table 3, M-0 at 50 C, converted from kPa and kPa s to SI.
GKModel seed002_m0_50C() {
  const double k = 1e3;
  return GKModel::generalized_kelvin(8.9e5 * k, 94 * k,
                                     {{2.4e5 * k, 2.4 * k},
                                      {1.9e5 * k, 19 * k},
                                      {4.7e4 * k, 47 * k},
                                      {1.2e4 * k, 120 * k},
                                      {2.3e3 * k, 230 * k},
                                      {640 * k, 640 * k},
                                      {170 * k, 1.7e3 * k},
                                      {3.4e4 * k, 3.4e6 * k},
                                      {0.52 * k, 520 * k}});
}
}  // namespace

TEST_CASE("Burgers compliance and creep agree with their closed forms") {
  const double Em = 3e8, Cm = 2e6, E1 = 1e8, C1 = 5e5;
  const auto b = GKModel::burgers(Em, Cm, E1, C1);
  CHECK(b.kind() == "burgers");
  for (double w : {1e-3, 1.0, 1e3}) {
    const std::complex<double> J =
        1.0 / Em + 1.0 / std::complex<double>(0, w * Cm) + 1.0 / std::complex<double>(E1, w * C1);
    CHECK(std::abs(b.compliance(w) - J) <= 1e-14 * std::abs(J));
    CHECK(std::abs(b.modulus(w) * b.compliance(w) - 1.0) < 1e-14);
    const double ph = b.phase_deg(w);
    CHECK(ph > 0.0);
    CHECK(ph < 90.0);
    // Compared as angles: tan is ill-conditioned near 90 deg.
    CHECK(ph == Approx(std::atan2(b.loss_Pa(w), b.storage_Pa(w)) * 180 / kPi).margin(1e-10));
  }
  for (double t : {1e-6, 1e-2, 1.0, 1e2}) {
    const double J = 1.0 / Em + t / Cm + (1.0 - std::exp(-t * E1 / C1)) / E1;
    CHECK(b.creep_compliance(t) == Approx(J).epsilon(1e-13));
  }
  // Limits: the free dashpot dominates at low frequency (phase -> 90), the spring at high (-> 0).
  CHECK(b.phase_deg(1e-9) > 89.9);
  CHECK(b.phase_deg(1e9) < 0.1);
  CHECK(b.glassy_modulus_Pa() == Em);
  CHECK(b.equilibrium_modulus_Pa() == 0.0);
}

TEST_CASE("named constructors give the expected kinds and limits") {
  CHECK(GKModel::maxwell(1e6, 1e3).kind() == "maxwell");
  const auto kv = GKModel::kelvin_voigt(1e6, 1e3);
  CHECK(kv.kind() == "kelvin");
  CHECK_FALSE(kv.has_free_spring());
  CHECK(kv.creep_compliance(1e9) == Approx(1e-6));
  const auto s = GKModel::solid(2e6, {{1e6, 1e3}, {3e6, 1e5}});
  CHECK(s.kind() == "solid_gk");
  CHECK(s.is_solid());
  CHECK(s.equilibrium_modulus_Pa() == Approx(1.0 / (0.5e-6 + 1e-6 + 1.0 / 3e6)));
  CHECK(s.modulus_abs_Pa(1e-12) == Approx(s.equilibrium_modulus_Pa()).epsilon(1e-9));
  CHECK(seed002_m0_50C().kind() == "gk");
  CHECK(seed002_m0_50C().parameter_count() == 20);
}

TEST_CASE("scaling and time scaling act as documented") {
  const auto m = seed002_m0_50C();
  const auto s = m.scaled(2.5);
  const auto t = m.time_scaled(100.0);
  for (double w : {1e-2, 1.0, 1e2}) {
    CHECK(std::abs(s.modulus(w) - 2.5 * m.modulus(w)) <= 1e-13 * std::abs(s.modulus(w)));
    CHECK(std::abs(t.modulus(w) - m.modulus(100.0 * w)) <= 1e-13 * std::abs(t.modulus(w)));
  }
}

TEST_CASE("seed 002 GK parameters at 50 C reproduce Table 1 |G*| at 10 Hz within 7 %") {
  // Table 1: M-0 3011 kPa. The transcription check in data/README.md gives 2812 kPa.
  const double G = seed002_m0_50C().modulus_abs_Pa(omega_from_hz(10.0));
  CHECK(G == Approx(2812e3).epsilon(0.005));
  CHECK(std::abs(G / 3011e3 - 1.0) < 0.07);
}

TEST_CASE("invalid parameters are rejected with the parameter, value and rule") {
  CHECK_THROWS_WITH(GKModel::burgers(-3.0, 1.0, 1.0, 1.0),
                    "Em_Pa = -3 must be positive and finite");
  CHECK_THROWS_WITH(GKModel::maxwell(1.0, std::nan("")), Catch::Contains("Cm_Pa_s = nan"));
  CHECK_THROWS_WITH(GKModel::generalized_kelvin(1.0, 1.0, {{1.0, 1.0}, {0.0, 1.0}}),
                    "kelvin[2].E_Pa = 0 must be positive and finite");
  CHECK_THROWS_WITH(GKModel::generalized_kelvin(1.0, 1.0, {{1.0, INFINITY}}),
                    Catch::Contains("kelvin[1].C_Pa_s = inf"));
  CHECK_THROWS_AS(GKModel(std::nullopt, std::nullopt, {}), Error);
  CHECK_THROWS_AS(GKModel::solid(1.0, {}).Cm_Pa_s(), Error);
  CHECK_THROWS_AS(GKModel::maxwell(1.0, 1.0).scaled(0.0), Error);
}
