// Leave-one-isotherm-out cross-validation (diagnose/cross_validation.hpp) on data generated from a
// known truth (cases.hpp): the truth's own law predicts the held-out isotherms to about the noise,
// a law too narrow for the spectrum does not, and an isotherm whose removal leaves a gap in
// reduced frequency is not held out.
#include <catch2/catch.hpp>
#include <cmath>

#include "cases.hpp"
#include "vedem/diagnose/cross_validation.hpp"

using namespace vedem;
using namespace vedem::diagnose;

namespace {

// The generated points as the diagnosis sees them, and the truth as an ExtendedModel (its own WLF
// shifts; reference group 46 C).
struct Setup {
  std::vector<DataPoint> pts;
  ExtendedModel truth;
  NoiseModel noise;
};

Setup setup(const testing::CaseSpec& c) {
  const testing::Generated g = testing::generate(c);
  Setup s;
  for (const auto& m : g.data.points) {
    DataPoint p;
    p.T_C = m.T_C;
    p.rep = m.rep;
    p.omega_rad_s = m.omega_rad_s;
    p.modulus_Pa = m.modulus_Pa;
    p.phase_deg = m.phase_deg;
    p.group = static_cast<int>(std::find(c.temps.begin(), c.temps.end(), m.T_C) - c.temps.begin());
    s.pts.push_back(p);
  }
  s.truth.shear = c.truth;
  s.truth.T_C = c.temps;
  for (double T : c.temps) s.truth.log10_aT.push_back(std::log10(c.shift.aT(T)));
  s.truth.log10_bT.assign(c.temps.size(), 0.0);
  s.truth.ref_group = 2;  // 46 C
  s.noise.sigma_lnG = 0.01 * c.noise_G_pct;
  s.noise.sigma_phase_rad = c.noise_phase_deg * kPi / 180.0;
  return s;
}

}  // namespace

TEST_CASE("cross-validation: the truth predicts unseen temperatures, a narrow law does not",
          "[diagnose]") {
  testing::CaseSpec c;  // binder law, 10/28/46/64 C, 16 frequencies over 3 decades, 2 replicates
  const Setup s = setup(c);
  const CrossValidation cv = leave_one_isotherm_out(s.pts, s.truth, s.noise);
  INFO(cv.text());
  REQUIRE(cv.done);
  // 28 C bridges 10 C and 46 C (their shifts are 2.5 and 1.8 decades from it, the sweeps 3 decades
  // wide): without it the others leave a gap of 1.3 decades, so it is not held out. 10, 46 and 64 C
  // are.
  CHECK(cv.skipped_T_C == std::vector<double>{28.0});
  CHECK(cv.folds.size() == 3);
  CHECK(cv.n >= 3 * 3);
  // The truth refitted to three isotherms predicts the fourth to about the noise: chi2 per term
  // near 1. The refit's own parameter scatter adds to it (the prediction variance exceeds the noise
  // variance), so the bound is 3 per term; the spread of chi2 over 2n terms is sqrt(2/(2n)) ~ 0.1.
  const double per_term = cv.chi2 / (2.0 * cv.n);
  CHECK(per_term > 0.5);
  CHECK(per_term < 3.0);
  // Burgers (one Kelvin element) cannot carry a spectrum 7 decades wide: it misses every held-out
  // isotherm by far more than the noise, judged on the same points (frame = the truth).
  ExtendedModel narrow = s.truth;
  narrow.shear = GKModel::burgers(8e8, 1e6, 1e7, 1e4);
  const ExtendedFit nf = fit_extended(s.pts, narrow, s.noise);
  const CrossValidation cn = leave_one_isotherm_out(s.pts, nf.model, s.noise, {}, &s.truth);
  INFO(cn.text());
  REQUIRE(cn.done);
  CHECK(cn.n == cv.n);
  CHECK(cn.chi2 > 100.0 * cv.chi2);
}

TEST_CASE("cross-validation: one temperature cannot be held out", "[diagnose]") {
  testing::CaseSpec c;
  c.temps = {46.0};
  const testing::Generated g = testing::generate(c);
  std::vector<DataPoint> pts;
  for (const auto& m : g.data.points) {
    DataPoint p;
    p.T_C = m.T_C;
    p.omega_rad_s = m.omega_rad_s;
    p.modulus_Pa = m.modulus_Pa;
    p.phase_deg = m.phase_deg;
    pts.push_back(p);
  }
  ExtendedModel m;
  m.shear = c.truth;
  m.T_C = {46.0};
  m.log10_aT = {0.0};
  m.log10_bT = {0.0};
  NoiseModel nz;
  nz.sigma_lnG = 0.005;
  nz.sigma_phase_rad = 0.1 * kPi / 180.0;
  const CrossValidation cv = leave_one_isotherm_out(pts, m, nz);
  CHECK(!cv.done);
  CHECK(cv.reason == "one temperature");
}
