// to_gk (Prony -> GK) and with_parallel_spring (gk_from_prony.hpp): the round trip GK -> Prony ->
// GK reproduces the complex modulus of liquids and solids over the law's whole spectrum; a spring
// in parallel adds exactly E to G*; the solid's equilibrium compliance sums to 1/G_e; bad input
// is named.
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>

#include "vedem/core/error.hpp"
#include "vedem/rheology/gk_from_prony.hpp"
#include "wide_gk.hpp"

using namespace vedem;
using Catch::Matchers::Contains;
using vedem::testing::wide_gk;

namespace {

// max over w = 1e-8 .. 1e8 rad/s (4 per decade) of |G*_a / G*_b - 1|.
double max_relative_difference(const std::function<std::complex<double>(double)>& a,
                               const std::function<std::complex<double>(double)>& b) {
  double m = 0.0;
  for (int i = 0; i <= 64; ++i) {
    const double w = std::pow(10.0, -8.0 + 0.25 * i);
    m = std::max(m, std::abs(a(w) / b(w) - 1.0));
  }
  return m;
}

}  // namespace

TEST_CASE("to_gk: GK -> Prony -> GK reproduces the law, liquid and solid", "[rheology][prony]") {
  for (bool solid : {false, true}) {
    INFO((solid ? "solid" : "liquid"));
    const GKModel m = wide_gk(solid);
    const GKModel back = to_gk(to_prony(m));
    CHECK(back.is_solid() == solid);
    CHECK(back.kelvin_count() == m.kelvin_count());
    CHECK(back.Em_Pa() == Approx(m.Em_Pa()).epsilon(1e-12));
    if (!solid) CHECK(back.Cm_Pa_s() == Approx(m.Cm_Pa_s()).epsilon(1e-9));
    // Both conversions find their poles by bisection to the resolution of doubles; the residues
    // then carry the conditioning of the partial fractions over 8 decades of times (measured
    // 7e-16 liquid, 9e-16 solid here); 1e-9 leaves room for wider or denser spectra.
    const double d = max_relative_difference([&](double w) { return back.modulus(w); },
                                             [&](double w) { return m.modulus(w); });
    CHECK(d < 1e-9);
  }
}

TEST_CASE("with_parallel_spring: G* + E exactly, a liquid becomes a solid with G_e = E",
          "[rheology][prony]") {
  const GKModel L = wide_gk(false);
  const double E = 2.5e4;  // well below the glassy modulus, as an aggregate skeleton's plateau
  const GKModel A = with_parallel_spring(L, E);
  CHECK(A.is_solid());
  CHECK(A.kelvin_count() == L.kelvin_count() + 1);
  CHECK(A.equilibrium_modulus_Pa() == Approx(E).epsilon(1e-9));
  // The equilibrium compliance 1/Em + sum 1/E_k is 1/G_e (J*(0) = 1/G*(0)).
  double J0 = 1.0 / A.Em_Pa();
  for (const auto& k : A.kelvin()) J0 += 1.0 / k.E_Pa;
  CHECK(J0 * E == Approx(1.0).epsilon(1e-9));
  const double d = max_relative_difference([&](double w) { return A.modulus(w); },
                                           [&](double w) { return E + L.modulus(w); });
  CHECK(d < 1e-9);
  // A solid plus a spring: the plateau adds.
  const GKModel S = wide_gk(true);
  const GKModel S2 = with_parallel_spring(S, E);
  CHECK(S2.equilibrium_modulus_Pa() == Approx(S.equilibrium_modulus_Pa() + E).epsilon(1e-9));
  CHECK(max_relative_difference([&](double w) { return S2.modulus(w); },
                                [&](double w) { return E + S.modulus(w); }) < 1e-9);
  // E = 0 is the law itself.
  CHECK(max_relative_difference([&](double w) { return with_parallel_spring(L, 0.0).modulus(w); },
                                [&](double w) { return L.modulus(w); }) < 1e-9);
}

TEST_CASE("to_gk and with_parallel_spring: bad input is named", "[rheology][prony]") {
  CHECK_THROWS_WITH(to_gk(PronySeries{-1.0, {{1.0, 1.0}}}), Contains("G_e_Pa"));
  CHECK_THROWS_WITH(to_gk(PronySeries{0.0, {{1.0, 0.0}}}), Contains("elements[1].lambda_s"));
  CHECK_THROWS_WITH(to_gk(PronySeries{0.0, {}}), Contains("G_e_Pa > 0 or an element"));
  CHECK_THROWS_WITH(with_parallel_spring(wide_gk(false), -1.0), Contains("E_Pa = -1"));
}
