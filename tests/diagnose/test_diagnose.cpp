// The diagnosis run blind on data with one effect hidden (cases.hpp): the named cause, where it
// is, and the gain the truth implies; two null cases; every case at two noise levels.
// The gain bound: the extended model cannot be expected to beat the truth itself against the same
// noisy data, and with a few parameters more than the truth's effect it overfits a little; its
// error must come within 25 % of the truth's own (the spread of a mean absolute error over
// ~128-256 points is ~5-7 %, so 25 % is several standard deviations, yet far below the baseline
// misfits, which are 3x to 100x the noise here).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <iostream>

#include "cases.hpp"
#include "vedem/core/error.hpp"
#include "vedem/diagnose/diagnose.hpp"

using namespace vedem;
using namespace vedem::diagnose;

namespace {

struct Noise {
  const char* name;
  double G_pct, phase_deg;
};
const Noise kNoise[] = {{"low noise (0.5 %, 0.1 deg)", 0.5, 0.1},
                        {"high noise (2 %, 0.4 deg)", 2.0, 0.4}};

Diagnosis run(const testing::CaseSpec& c, const std::string& model, testing::Generated* g) {
  *g = testing::generate(c);
  DiagnoseOptions o;
  o.model = model;
  Diagnosis d = diagnose::diagnose(g->data, o);
  std::cout << d.summary() << "truth: " << g->truth_errors.text() << "\n\n";
  return d;
}

// The extended model reaches the truth's own error, and the baseline-to-extended factor is the one
// the truth implies (baseline error / truth error), within the 25 % stated above.
void check_gain(const Diagnosis& d, const testing::Generated& g) {
  const auto& before = d.baseline.quality.errors;
  const auto& after = d.extended_quality.errors;
  const auto& truth = g.truth_errors;
  CHECK(after.Gstar_pct <= 1.25 * truth.Gstar_pct);
  CHECK(after.phase_deg <= 1.25 * truth.phase_deg);
  CHECK(before.Gstar_pct / after.Gstar_pct >= before.Gstar_pct / truth.Gstar_pct / 1.25);
  CHECK(d.extended_residuals.within_noise);
  // and the named cause was also confirmed by the held-out temperatures (a model cause, with at
  // least two temperatures that can be held out)
  const Cause& c = d.causes.front();
  if (c.id != "replicate_inconsistency") {
    CHECK(c.cv_done);
    if (c.id == "no_terminal_flow")  // a simplification: not worse by more than one parameter's
      CHECK(c.cv_after <= c.cv_before + std::log(2.0 * d.baseline.quality.n));  // BIC price
    else
      CHECK(c.cv_after < c.cv_before);
  }
}

// The binder law split into a fast and a slow mechanism, the slow one shifted relative to the
// fast by log10 d = slope x + curvature x^2 (x = (T - 46 C) / 10 C), at noise level n.
testing::CaseSpec two_mechanisms(double slope, double curvature, const Noise& n) {
  testing::CaseSpec c;
  c.truth = testing::fast_mechanism();
  c.second = testing::slow_mechanism();
  c.second_slope_per_10C = slope;
  c.second_curvature = curvature;
  c.noise_G_pct = n.G_pct;
  c.noise_phase_deg = n.phase_deg;
  return c;
}

}  // namespace

TEST_CASE("diagnose: null case, GK data with a GK baseline -> none", "[diagnose]") {
  for (const auto& n : kNoise) {
    INFO(n.name);
    testing::CaseSpec c;
    c.noise_G_pct = n.G_pct;
    c.noise_phase_deg = n.phase_deg;
    testing::Generated g;
    const Diagnosis d = run(c, "gk", &g);
    REQUIRE(!d.causes.empty());
    CHECK(d.causes.front().id == "none");
    CHECK(d.causes.size() == 1);
    CHECK(d.baseline.quality.errors.Gstar_pct <= 1.25 * g.truth_errors.Gstar_pct);
    CHECK(d.baseline.quality.errors.phase_deg <= 1.25 * g.truth_errors.phase_deg);
  }
}

TEST_CASE("diagnose: null case, Burgers data with a Burgers baseline -> none", "[diagnose]") {
  for (const auto& n : kNoise) {
    INFO(n.name);
    testing::CaseSpec c;
    c.truth = GKModel::burgers(1e7, 1e5, 1e4, 1e3);  // phase 11-87 deg over 28-64 C
    c.temps = {28, 46, 64};
    c.noise_G_pct = n.G_pct;
    c.noise_phase_deg = n.phase_deg;
    testing::Generated g;
    const Diagnosis d = run(c, "burgers", &g);
    REQUIRE(!d.causes.empty());
    CHECK(d.causes.front().id == "none");
    CHECK(d.causes.size() == 1);
  }
}

TEST_CASE("diagnose: a broad spectrum behind a Burgers baseline -> missing_retardation_modes",
          "[diagnose]") {
  for (const auto& n : kNoise) {
    INFO(n.name);
    testing::CaseSpec c;
    c.noise_G_pct = n.G_pct;
    c.noise_phase_deg = n.phase_deg;
    testing::Generated g;
    const Diagnosis d = run(c, "burgers", &g);
    REQUIRE(!d.causes.empty());
    CHECK(d.causes.front().id == "missing_retardation_modes");
    CHECK(!d.causes.front().where.reduced_freq_Hz.empty());
    CHECK(d.extended.shear.kelvin_count() >= 4);
    check_gain(d, g);
  }
}

TEST_CASE("diagnose: an elastic network (solid) behind a GK baseline -> no_terminal_flow",
          "[diagnose]") {
  for (const auto& n : kNoise) {
    INFO(n.name);
    testing::CaseSpec c;
    c.truth = testing::solid_law();
    c.noise_G_pct = n.G_pct;
    c.noise_phase_deg = n.phase_deg;
    testing::Generated g;
    const Diagnosis d = run(c, "gk", &g);
    REQUIRE(!d.causes.empty());
    CHECK(d.causes.front().id == "no_terminal_flow");
    // where: the lowest reduced frequencies, i.e. the warmest sweep
    CHECK(d.causes.front().where.T_C == std::vector<double>{64.0});
    CHECK(d.extended.shear.is_solid());
    check_gain(d, g);
  }
}

TEST_CASE("diagnose: isotherms that need vertical shifts -> tts_vertical_shift", "[diagnose]") {
  for (const auto& n : kNoise) {
    INFO(n.name);
    testing::CaseSpec c;
    c.vertical_slope = -0.004;  // log10 bT = -0.004 (T - 46): x1.39 at 10 C, x0.85 at 64 C
    c.noise_G_pct = n.G_pct;
    c.noise_phase_deg = n.phase_deg;
    testing::Generated g;
    const Diagnosis d = run(c, "gk", &g);
    REQUIRE(!d.causes.empty());
    CHECK(d.causes.front().id == "tts_vertical_shift");
    // where: every isotherm but the reference (the middle one, 28 C); the factors recovered
    const double Tref = d.extended.T_C[static_cast<std::size_t>(d.extended.ref_group)];
    std::vector<double> away;
    for (double T : c.temps)
      if (T != Tref) away.push_back(T);
    CHECK(d.causes.front().where.T_C == away);
    REQUIRE(d.extended.vertical);
    for (std::size_t i = 0; i < d.extended.T_C.size(); ++i) {
      // bT relative to Tref, within 4 of its standard errors (the fit's covariance, which holds
      // the trade of bT with aT along the phase)
      const double se = d.extended_fit.log10_bT_se[i];
      INFO("T " << d.extended.T_C[i] << " log10 bT " << d.extended.log10_bT[i] << " +- " << se);
      CHECK(std::abs(d.extended.log10_bT[i] - (-0.004 * (d.extended.T_C[i] - Tref))) <
            4.0 * se + 1e-9);
      CHECK(se < 0.02);  // and the factors are determined (a few % at most)
    }
    check_gain(d, g);
  }
}

TEST_CASE("diagnose: uncorrected instrument inertia -> inertia", "[diagnose]") {
  for (const auto& n : kNoise) {
    INFO(n.name);
    testing::CaseSpec c;
    c.inertia_Pa_s2 = 65.0;  // K w^2 = 6.5e5 Pa at 100 rad/s, against G' = 8e5 Pa at 64 C
    c.noise_G_pct = n.G_pct;
    c.noise_phase_deg = n.phase_deg;
    testing::Generated g;
    const Diagnosis d = run(c, "gk", &g);
    REQUIRE(!d.causes.empty());
    CHECK(d.causes.front().id == "inertia");
    // where: the softest sweep, at its highest frequencies
    const auto& w = d.causes.front().where;
    REQUIRE(!w.T_C.empty());
    CHECK(w.T_C.front() == 64.0);
    REQUIRE(!w.freq_Hz.empty());
    CHECK(w.freq_Hz.front().second == Approx(100.0 / (2 * kPi)).epsilon(1e-6));
    REQUIRE(d.extended.inertia);
    // K recovered within 4 standard errors (relative, from the fit's covariance)
    INFO("K " << d.extended.inertia_Pa_s2 << " Pa s^2 +- "
              << 100 * d.extended_fit.inertia_relative_se << " %");
    CHECK(std::abs(std::log(d.extended.inertia_Pa_s2 / 65.0)) <
          4.0 * d.extended_fit.inertia_relative_se);
    check_gain(d, g);
  }
}

TEST_CASE("diagnose: shear and axial rows from different chains -> normal_shear_mismatch",
          "[diagnose]") {
  for (const auto& n : kNoise) {
    INFO(n.name);
    testing::CaseSpec c;
    // Axial: the binder's springs x3 (an incompressible material) but its dashpots x6: retardation
    // times twice as long, so |E*|/|G*| and the phase difference change with frequency.
    const GKModel b = testing::binder_law();
    std::vector<KelvinElement> k = b.kelvin();
    for (auto& e : k) {
      e.E_Pa *= 3.0;
      e.C_Pa_s *= 6.0;
    }
    const GKModel ax(3.0 * b.Em_Pa(), 6.0 * b.Cm_Pa_s(), k);
    c.axial = [ax](double w) { return ax.modulus(w); };
    c.noise_G_pct = n.G_pct;
    c.noise_phase_deg = n.phase_deg;
    testing::Generated g;
    const Diagnosis d = run(c, "gk", &g);
    REQUIRE(!d.causes.empty());
    CHECK(d.causes.front().id == "normal_shear_mismatch");
    CHECK(d.extended.axial.has_value());
    check_gain(d, g);
  }
}

TEST_CASE("diagnose: one replicate off by a geometry factor -> replicate_inconsistency first",
          "[diagnose]") {
  for (const auto& n : kNoise) {
    INFO(n.name);
    testing::CaseSpec c;
    c.rep_factor = {1.0, 1.25};  // a gap error of 25 % on replicate 2
    c.noise_G_pct = n.G_pct;
    c.noise_phase_deg = n.phase_deg;
    testing::Generated g;
    const Diagnosis d = run(c, "gk", &g);
    REQUIRE(!d.causes.empty());
    CHECK(d.causes.front().id == "replicate_inconsistency");
    CHECK(d.causes.front().where.T_C == c.temps);
    CHECK(d.causes.size() == 1);  // nothing else is wrong
    check_gain(d, g);
  }
}

TEST_CASE("diagnose: options are checked", "[diagnose]") {
  DiagnoseOptions o;
  o.model = "maxwell";
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("model = 'maxwell'"));
  o = DiagnoseOptions{};
  o.noise_Gstar_pct = 1.0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("both"));
  o.noise_phase_deg = -1.0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("noise_phase_deg"));
}

TEST_CASE("diagnose: one replicate only, noise from the residuals' second differences",
          "[diagnose]") {
  for (const auto& n : kNoise) {
    INFO(n.name);
    testing::CaseSpec c;
    c.reps = 1;
    c.noise_G_pct = n.G_pct;
    c.noise_phase_deg = n.phase_deg;
    testing::Generated g;
    // the broad spectrum behind a Burgers baseline is still found ...
    const Diagnosis d = run(c, "burgers", &g);
    CHECK(d.noise.source.find("second differences") != std::string::npos);
    // ... with a noise estimate of the right size: MAD of second differences over ~56 of them
    // has a relative spread of ~20 %; a factor 1.6 either way is 2.5 of those
    CHECK(std::expm1(d.noise.sigma_lnG) * 100 == Approx(n.G_pct).epsilon(0.6));
    CHECK(d.noise.sigma_phase_rad * 180 / kPi == Approx(n.phase_deg).epsilon(0.6));
    REQUIRE(!d.causes.empty());
    CHECK(d.causes.front().id == "missing_retardation_modes");
    check_gain(d, g);
    // and the same data with the truth's own law family as baseline: nothing
    const Diagnosis d0 = run(c, "gk", &g);
    REQUIRE(!d0.causes.empty());
    CHECK(d0.causes.front().id == "none");
  }
}

TEST_CASE("diagnose: a stated noise model is used as given", "[diagnose]") {
  for (const auto& n : kNoise) {
    INFO(n.name);
    testing::CaseSpec c;
    c.vertical_slope = -0.004;
    c.noise_G_pct = n.G_pct;
    c.noise_phase_deg = n.phase_deg;
    const testing::Generated g = testing::generate(c);
    DiagnoseOptions o;
    o.model = "gk";
    o.noise_Gstar_pct = n.G_pct;
    o.noise_phase_deg = n.phase_deg;
    const Diagnosis d = diagnose::diagnose(g.data, o);
    CHECK(d.noise.source == "stated noise model");
    CHECK(d.noise.sigma_phase_rad == Approx(n.phase_deg * kPi / 180));
    REQUIRE(!d.causes.empty());
    CHECK(d.causes.front().id == "tts_vertical_shift");
  }
}

TEST_CASE("diagnose: noise-free null cases (the baseline's own law, no noise) -> none",
          "[diagnose]") {
  // Exact data: replicates agree to the last bit, so there is no replicate scatter and the
  // second differences of a smoother's residuals are roundoff. What is significant must then be
  // judged against what the data and the fit can resolve (diagnose.hpp, the resolution floor).
  SECTION("GK data, GK baseline") {
    testing::CaseSpec c;
    c.noise_G_pct = 0.0;
    c.noise_phase_deg = 0.0;
    testing::Generated g;
    const Diagnosis d = run(c, "gk", &g);
    REQUIRE(!d.causes.empty());
    CHECK(d.causes.front().id == "none");
    CHECK(d.causes.size() == 1);
  }
  SECTION("Burgers data, Burgers baseline") {
    testing::CaseSpec c;
    c.truth = GKModel::burgers(1e7, 1e5, 1e4, 1e3);
    c.temps = {28, 46, 64};
    c.noise_G_pct = 0.0;
    c.noise_phase_deg = 0.0;
    testing::Generated g;
    const Diagnosis d = run(c, "burgers", &g);
    REQUIRE(!d.causes.empty());
    CHECK(d.causes.front().id == "none");
    CHECK(d.causes.size() == 1);
  }
}

TEST_CASE("diagnose: inertia too small to make G' fall -> inertia", "[diagnose]") {
  for (const auto& n : kNoise) {
    INFO(n.name);
    testing::CaseSpec c;
    // K w^2 = 1e5 Pa at 100 rad/s, an eighth of G' = 8e5 Pa at 64 C: G' still rises with
    // frequency (its slope ~1.5 drops by ~0.3), but the phase at the top of the 64 C sweep rises
    // by up to 2 deg, 5 to 20 times the phase noise.
    c.inertia_Pa_s2 = 10.0;
    c.noise_G_pct = n.G_pct;
    c.noise_phase_deg = n.phase_deg;
    testing::Generated g;
    const Diagnosis d = run(c, "gk", &g);
    CHECK(d.checks.storage_ok);  // the strong signature is absent by construction
    REQUIRE(!d.causes.empty());
    CHECK(d.causes.front().id == "inertia");
    const auto& w = d.causes.front().where;
    REQUIRE(!w.T_C.empty());
    CHECK(w.T_C.front() == 64.0);  // the softest sweep ...
    REQUIRE(!w.freq_Hz.empty());
    CHECK(w.freq_Hz.front().second == Approx(100.0 / (2 * kPi)).epsilon(1e-6));  // ... at its top
    REQUIRE(d.extended.inertia);
    INFO("K " << d.extended.inertia_Pa_s2 << " Pa s^2 +- "
              << 100 * d.extended_fit.inertia_relative_se << " %");
    CHECK(std::abs(std::log(d.extended.inertia_Pa_s2 / 10.0)) <
          4.0 * d.extended_fit.inertia_relative_se);
    check_gain(d, g);
  }
}

TEST_CASE("diagnose: two mechanisms with their own shifts -> thermorheological_complexity",
          "[diagnose]") {
  // The binder law's slower half shifts 0.3 decades per 10 C further than its faster half:
  // log10 d = 0.3 (T - 46) / 10, so at 10 C it is 1.08 decades slower relative to the first, at
  // 64 C 0.54 faster. The isotherms then differ in shape in the van Gurp-Palmen plane.
  for (const auto& n : kNoise) {
    INFO(n.name);
    const testing::CaseSpec c = two_mechanisms(0.3, 0.0, n);
    testing::Generated g;
    const Diagnosis d = run(c, "gk", &g);
    REQUIRE(!d.causes.empty());
    CHECK(d.causes.front().id == "thermorheological_complexity");
    REQUIRE(d.extended.second);
    // The relative slope comes back in size, within 4 of its standard errors (the fit's
    // covariance), and resolved from one mechanism (|slope| > 3 se). Its sign names which mechanism
    // the fit calls
    // the second: J_A(aT w) + J_B(aT d w) is the same law as J_B(aT' w) + J_A(aT' w / d) with
    // aT' = aT d, so the data fix |slope| only (the free spring, frequency-independent, does not
    // tell the mechanisms apart).
    const double se = d.extended_fit.d2_slope_se;
    INFO("slope " << d.extended.d2_slope_per_10C << " +- " << se);
    CHECK(std::abs(std::abs(d.extended.d2_slope_per_10C) - 0.3) < 4.0 * se);
    CHECK(std::abs(d.extended.d2_slope_per_10C) > 3.0 * se);
    // a relative shift linear in T: the free shifts are not asked for (the null case of
    // nonlinear_relative_shift)
    for (const Cause& k : d.causes) CHECK(k.id != "nonlinear_relative_shift");
    CHECK(!d.extended.d2_free());
    check_gain(d, g);
  }
}

TEST_CASE("diagnose: a relative shift curved in T -> nonlinear_relative_shift", "[diagnose]") {
  // The same two mechanisms at six temperatures, the slow one shifted by log10 d = 0.4 x + 0.05 x^2
  // (x = (T - 46 C) / 10 C): -0.79, -0.67, -0.41, 0, 0.55, 1.25 decades at 10 .. 70 C, up to 0.3
  // decades from the best line through 46 C. The linear relative shift is named first; its free
  // form must then be named, and come back within 4 standard errors at every isotherm. At the high
  // noise level (2 %, 0.4 deg) the free shifts' standard errors at the warm end reach ~0.5-2
  // decades, and a held-out end isotherm's shift, extrapolated from its two neighbours, is off by
  // more than the line's: the held-out temperatures do not confirm the free form there (measured:
  // chi2 1424 -> 2158), so it must be evaluated with its BIC gain but not named.
  for (const auto& n : kNoise) {
    INFO(n.name);
    testing::CaseSpec c = two_mechanisms(0.4, 0.05, n);
    c.temps = {10, 22, 34, 46, 58, 70};
    testing::Generated g;
    const Diagnosis d = run(c, "gk", &g);
    REQUIRE(!d.causes.empty());
    CHECK(d.causes[0].id == "thermorheological_complexity");
    if (n.G_pct > 1.0) {
      const Hypothesis* h = nullptr;
      for (const auto& st : d.steps)
        for (const auto& x : st.hypotheses)
          if (x.id == "nonlinear_relative_shift") h = &x;
      REQUIRE(h != nullptr);
      CHECK(h->signature);
      CHECK(h->delta_bic > 10.0);
      CHECK(!h->cv_agrees);
      for (const Cause& k : d.causes) CHECK(k.id != "nonlinear_relative_shift");
      continue;
    }
    REQUIRE(d.causes.size() >= 2);
    CHECK(d.causes[1].id == "nonlinear_relative_shift");
    REQUIRE(d.extended.d2_free());
    // |log10 d| per isotherm against the truth (the sign only names which mechanism is the
    // second, as in the linear case: all signs flip together)
    // the free shifts are relative to the diagnosis' reference isotherm
    const auto truth_d = [](double T) {
      const double x = (T - 46.0) / 10.0;
      return 0.4 * x + 0.05 * x * x;
    };
    const double T_ref = c.temps[static_cast<std::size_t>(d.extended.ref_group)];
    const double sign = d.extended.log10_d2_free.front() < 0 ? 1.0 : -1.0;
    for (std::size_t k = 0; k < c.temps.size(); ++k) {
      const double truth = truth_d(c.temps[k]) - truth_d(T_ref);
      const double se = d.extended_fit.log10_d2_se[k];
      INFO(c.temps[k] << " C: log10 d " << d.extended.log10_d2_free[k] << " +- " << se << ", truth "
                      << truth);
      CHECK(std::abs(sign * d.extended.log10_d2_free[k] - truth) <= 4.0 * se + 1e-9);
    }
    check_gain(d, g);
  }
}
