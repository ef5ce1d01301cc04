// The hypothesis interface of the diagnosis (diagnose/hypotheses.hpp): the list and its flags,
// each test's applicability and absent signatures on hand-made steps, and the tools a test uses
// (evaluate_extension, with_kelvin_elements, where_of).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "vedem/diagnose/hypotheses.hpp"

using namespace vedem;
using namespace vedem::diagnose;

namespace {

const HypothesisTest& entry(const std::string& id) {
  const auto& list = model_hypotheses();
  const auto it =
      std::find_if(list.begin(), list.end(), [&](const HypothesisTest& t) { return t.id == id; });
  REQUIRE(it != list.end());
  return *it;
}

// A context with two temperatures and no points: enough for the tests that return before they
// look at the data (not applicable, or signature absent).
DiagnosisContext bare_context() {
  DiagnosisContext cx;
  cx.T_C = {10.0, 40.0};
  cx.checks.lines = {"storage: G' never falls", "shear/axial: one kind only"};
  return cx;
}

Step step_with(const ExtendedModel& m, bool within_noise) {
  Step st;
  st.current = m;
  st.residuals.within_noise = within_noise;
  return st;
}

ExtendedModel liquid_model() {
  ExtendedModel m;
  m.shear = GKModel::burgers(1e8, 1e6, 1e7, 1e6);
  m.T_C = {10.0, 40.0};
  m.log10_aT = {1.0, 0.0};
  m.log10_bT = {0.0, 0.0};
  m.ref_group = 1;
  return m;
}

}  // namespace

TEST_CASE("hypotheses: the list in its documented order, with its flags", "[diagnose]") {
  const auto& list = model_hypotheses();
  std::vector<std::string> ids;
  for (const auto& t : list) {
    ids.push_back(t.id);
    CHECK(t.test != nullptr);
  }
  CHECK(ids == std::vector<std::string>{"missing_retardation_modes", "no_terminal_flow",
                                        "tts_vertical_shift", "inertia", "normal_shear_mismatch",
                                        "thermorheological_complexity",
                                        "nonlinear_relative_shift"});
  // Only more retardation modes can be added again, and only they widen the law.
  for (const auto& t : list) {
    CHECK(t.repeatable == (t.id == "missing_retardation_modes"));
    CHECK(t.widens_law == (t.id == "missing_retardation_modes"));
    CHECK(t.simplification == (t.id == "no_terminal_flow"));
    CHECK(t.resize_axial == (t.id == "normal_shear_mismatch"));
    // Causes that change the spectrum themselves are not re-sized after them (the two mechanisms
    // get their spectra from their own fit: a one-chain re-size would undo the split; so would it
    // after their free shifts).
    CHECK(t.resize_shear ==
          (t.id != "missing_retardation_modes" && t.id != "no_terminal_flow" &&
           t.id != "thermorheological_complexity" && t.id != "nonlinear_relative_shift"));
  }
}

TEST_CASE("hypotheses: a test does not apply once the law holds its extension", "[diagnose]") {
  const DiagnosisContext cx = bare_context();
  ExtendedModel m = liquid_model();

  // Residuals within the noise: no misfit to place modes in.
  CHECK_FALSE(entry("missing_retardation_modes").test(cx, step_with(m, true)));

  ExtendedModel solid = m;
  solid.shear = GKModel::solid(1e8, m.shear.kelvin());
  CHECK_FALSE(entry("no_terminal_flow").test(cx, step_with(solid, false)));

  ExtendedModel vertical = m;
  vertical.vertical = true;
  CHECK_FALSE(entry("tts_vertical_shift").test(cx, step_with(vertical, false)));
  DiagnosisContext one_T = cx;
  one_T.T_C = {40.0};
  CHECK_FALSE(entry("tts_vertical_shift").test(one_T, step_with(m, false)));

  ExtendedModel inertia = m;
  inertia.inertia = true;
  CHECK_FALSE(entry("inertia").test(cx, step_with(inertia, false)));
  DiagnosisContext axial_only = cx;
  axial_only.primary = calibrate::ModulusKind::axial;
  CHECK_FALSE(entry("inertia").test(axial_only, step_with(m, false)));

  CHECK_FALSE(entry("normal_shear_mismatch").test(cx, step_with(m, false)));  // no axial rows
  ExtendedModel chains = m;
  chains.has_axial_rows = true;
  chains.axial = m.shear;
  CHECK_FALSE(entry("normal_shear_mismatch").test(cx, step_with(chains, false)));

  // Three isotherms and a van Gurp-Palmen check: only the second mechanism already present
  // (or a single isotherm) keeps the test from applying.
  DiagnosisContext three = cx;
  three.T_C = {10.0, 40.0, 70.0};
  three.checks.vgp = calibrate::VgpCheck{};
  ExtendedModel two = m;
  two.second = GKModel(std::nullopt, 1e4, {KelvinElement{1e5, 1e3}});
  CHECK_FALSE(entry("thermorheological_complexity").test(three, step_with(two, false)));
  CHECK_FALSE(entry("thermorheological_complexity").test(one_T, step_with(m, false)));
  ExtendedModel two_axial = two;  // axial rows beside a two-mechanism shear law
  two_axial.has_axial_rows = true;
  CHECK_FALSE(entry("normal_shear_mismatch").test(cx, step_with(two_axial, false)));
}

TEST_CASE("hypotheses: an absent signature is reported, not fitted", "[diagnose]") {
  DiagnosisContext cx = bare_context();
  std::vector<DataPoint> none;
  cx.points = &none;
  const ExtendedModel m = liquid_model();
  const Step st = step_with(m, false);

  cx.checks.plateau = false;
  cx.checks.plateau_T_C = 64.0;
  cx.checks.plateau_slope_deg_per_decade = -0.5;
  const auto ntf = entry("no_terminal_flow").test(cx, st);
  REQUIRE(ntf);
  CHECK_FALSE(ntf->signature);
  CHECK_FALSE(ntf->evaluated);
  CHECK_FALSE(ntf->fit);
  CHECK(ntf->evidence.find("phase on the warmest sweep (64 C) rises") == 0);

  cx.checks.vgp_ok = true;
  const auto tts = entry("tts_vertical_shift").test(cx, st);
  REQUIRE(tts);
  CHECK_FALSE(tts->signature);
  CHECK(tts->evidence == "one isotherm");  // no van Gurp-Palmen check in this context
  CHECK_FALSE(tts->fit);

  // G' never falls, nothing flagged, and no residual points for the weaker signature.
  const auto in = entry("inertia").test(cx, st);
  REQUIRE(in);
  CHECK_FALSE(in->signature);
  CHECK(in->evidence == cx.checks.lines.front());
  CHECK(in->signature_where.T_C.empty());
  CHECK_FALSE(in->fit);

  ExtendedModel with_axial = m;
  with_axial.has_axial_rows = true;
  cx.checks.shear_axial_vary = false;
  const auto nsm = entry("normal_shear_mismatch").test(cx, step_with(with_axial, false));
  REQUIRE(nsm);
  CHECK_FALSE(nsm->signature);
  CHECK(nsm->evidence == cx.checks.lines.back());
}

TEST_CASE("hypotheses: evaluate_extension keeps the best start and measures its gain",
          "[diagnose]") {
  // One isotherm of a Burgers law, exact: the true law as a start fits it to roundoff, a Maxwell
  // law cannot (its phase is 90 deg - atan(w tau) with one time only).
  const GKModel truth = GKModel::burgers(2e8, 5e6, 3e7, 4e5);
  std::vector<DataPoint> pts;
  for (int i = 0; i < 12; ++i) {
    DataPoint p;
    p.T_C = 20.0;
    p.omega_rad_s = std::pow(10.0, -1.0 + 3.0 * i / 11.0);
    const auto z = truth.modulus(p.omega_rad_s);
    p.modulus_Pa = std::abs(z);
    p.phase_deg = std::atan2(z.imag(), z.real()) * kDegPerRad;
    p.line = static_cast<std::size_t>(i + 2);
    pts.push_back(p);
  }
  DiagnosisContext cx;
  cx.points = &pts;
  cx.T_C = {20.0};
  cx.noise.sigma_lnG = 0.01;
  cx.noise.sigma_phase_rad = 0.002;
  ExtendedModel maxwell;
  maxwell.shear = GKModel::maxwell(2e8, 5e6);
  maxwell.T_C = {20.0};
  maxwell.log10_aT = {0.0};
  maxwell.log10_bT = {0.0};
  const ExtendedFit current = fit_extended(pts, maxwell, cx.noise, cx.options.fit_options);
  Step st;
  st.current = current.model;
  st.quality = current.quality;

  ExtendedModel burgers = maxwell;
  burgers.shear = truth;
  Hypothesis h;
  evaluate_extension(cx, st, h, {maxwell, burgers});
  REQUIRE(h.fit);
  CHECK(h.evaluated);
  CHECK(h.fit->model.shear.kelvin_count() == 1);  // the Burgers start won
  CHECK(h.delta_bic == st.quality.bic - h.fit->quality.bic);
  CHECK(h.delta_bic > 0);
  // The exact law leaves no excess: all of the Maxwell fit's excess chi2 is removed.
  CHECK(h.explained == 1.0);
}

TEST_CASE("hypotheses: with_kelvin_elements and where_of", "[diagnose]") {
  const GKModel law = GKModel::burgers(1e8, 1e6, 1e7, 1e6);
  const GKModel w = with_kelvin_elements(law, {1e-3, 10.0});
  REQUIRE(w.kelvin_count() == 3);
  CHECK(w.Em_Pa() == law.Em_Pa());
  CHECK(w.Cm_Pa_s() == law.Cm_Pa_s());
  for (std::size_t i = 1; i < 3; ++i) {
    const double tau = i == 1 ? 1e-3 : 10.0;
    const KelvinElement& k = w.kelvin()[i];
    CHECK(k.tau_s() == Approx(tau).epsilon(1e-14));  // C / E, two roundings
    CHECK(1.0 / k.E_Pa == Approx(0.05 * std::abs(law.compliance(1.0 / tau))).epsilon(1e-14));
  }

  ResidualAnalysis ra;
  auto band = [](double lo, double hi, bool sig) {
    Band b;
    b.axis = "reduced_freq_Hz";
    b.lo = lo;
    b.hi = hi;
    b.significant = sig;
    return b;
  };
  ra.frequency_bands = {band(0.01, 0.1, true), band(0.1, 1, true), band(1, 10, false),
                        band(10, 100, true)};
  Band t;
  t.axis = "T_C";
  t.lo = t.hi = 28.0;
  t.significant = true;
  ra.temperature_bands = {t};
  const Where wh = where_of(ra);
  REQUIRE(wh.reduced_freq_Hz.size() == 2);  // the adjacent significant bands merged
  CHECK(wh.reduced_freq_Hz[0] == std::pair<double, double>{0.01, 1});
  CHECK(wh.reduced_freq_Hz[1] == std::pair<double, double>{10, 100});
  CHECK(wh.T_C == std::vector<double>{28.0});
  CHECK(wh.freq_Hz.empty());
}
