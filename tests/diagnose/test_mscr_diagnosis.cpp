// The MSCR diagnosis on generated data: each test hides one effect of known size in the sweeps or
// in the MSCR results and requires the diagnosis to name it (and a linear, consistent material to
// give `none`).
#include <catch2/catch.hpp>
#include <cmath>

#include "../calibrate/synthetic.hpp"
#include "vedem/diagnose/mscr_diagnosis.hpp"

using namespace vedem;
using namespace vedem::calibrate;

namespace {

// A binder at 64 C: the smooth-spectrum binder law of synthetic.hpp moved to a free-dashpot
// viscosity of 3000 Pa s (Jnr(0.1 kPa) ~ 0.3 1/kPa, like the TFHRC lanes).
GKModel binder_64C() { return testing::binder_truth().time_scaled(1e-4); }
const ShiftFunction kShift = ShiftFunction::wlf(64.0, 10.0, 100.0);

// Sweeps at 46..82 C: replicate 1 at every temperature, 2 and 3 at 58..82 (the TFHRC layout);
// replicate 1's |G*| times f1 at 58..82. A deterministic jitter of 0.3 % |G*| and 0.05 deg per
// point and replicate stands for the measurement noise. dphase_deg_per_C != 0 makes the material
// thermorheologically complex: each isotherm's phase offset by dphase (T - 64 C), so adjacent
// isotherms lie 12 |dphase| apart at equal |G*| (the TFHRC sweeps show 1.3-2.1 deg, the warmer
// one higher; the tests lower it, since this binder's 82 C phase is within 0.3 deg of 90).
Dataset sweeps(double f1 = 1.0, double dphase_deg_per_C = 0.0) {
  Dataset d;
  d.source = "generated";
  const GKModel truth = binder_64C();
  const auto add = [&](int rep, const std::vector<double>& Ts, double f) {
    for (double T : Ts)
      for (int i = 0; i < 31; ++i) {
        Measurement m;
        m.material = "gen";
        m.rep = rep;
        m.T_C = T;
        m.omega_rad_s = std::pow(10.0, -1.0 + 0.1 * i);
        const double wr = kShift.aT(T) * m.omega_rad_s;
        const double j = std::sin(1.7 * i + 2.3 * rep + 0.11 * T);
        m.modulus_Pa = f * truth.modulus_abs_Pa(wr) * (1.0 + 0.003 * j);
        m.phase_deg = truth.phase_deg(wr) + 0.05 * j + dphase_deg_per_C * (T - 64.0);
        m.line = d.points.size() + 2;
        d.points.push_back(m);
      }
  };
  add(1, {46}, 1.0);
  add(1, {58, 70, 82}, f1);
  add(2, {58, 70, 82}, 1.0);
  add(3, {58, 70, 82}, 1.0);
  return d;
}

// "Measured" MSCR results of three replicates from a law, with 1 % replicate scatter.
MscrSummary measured_from(const FlowMemoryLaw& law) {
  const MscrResult r = predict_mscr(law, MscrProtocol{});
  std::vector<MscrMeasurement> rows;
  for (int rep = 1; rep <= 3; ++rep) {
    const double f = 1.0 + 0.01 * (rep - 2);
    MscrMeasurement m;
    m.material = "gen";
    m.rep = rep;
    m.T_C = 64.0;
    m.R_01 = r.at(100).R_fraction * f;
    m.R_32 = r.at(3200).R_fraction * f;
    m.Jnr_01 = r.at(100).Jnr_1_kPa() / f;
    m.Jnr_32 = r.at(3200).Jnr_1_kPa() / f;
    rows.push_back(m);
  }
  return summarise_mscr(rows, "gen");
}

MscrPredictionOptions options() {
  MscrPredictionOptions o;
  o.material = "gen";
  o.temp_C = 64.0;
  o.memory_strain = 3.3;
  return o;
}

bool has_cause(const diagnose::MscrDiagnosis& d, const std::string& id) {
  for (const auto& c : d.causes)
    if (c.id == id) return true;
  return false;
}

}  // namespace

TEST_CASE("MSCR diagnosis: a linear, consistent material gives no cause") {
  const FlowMemoryLaw truth{binder_64C(), {}, {}};
  const auto d = diagnose::diagnose_mscr(sweeps(), options(), measured_from(truth));
  REQUIRE(d.causes.size() == 1u);
  CHECK(d.causes[0].id == "none");
  // The prediction from the sweeps reproduces the generating law's MSCR values.
  const MscrResult t = predict_mscr(truth, MscrProtocol{});
  CHECK(d.baseline.linear_result.at(100).Jnr_1_kPa() ==
        Approx(t.at(100).Jnr_1_kPa()).epsilon(0.05));
  CHECK(d.baseline.linear_result.at(100).R_fraction == Approx(t.at(100).R_fraction).margin(0.01));
}

TEST_CASE("MSCR diagnosis finds a hidden stress-dependent viscosity") {
  // sigma_t = 8 kPa: Jnr at 3.2 kPa about 40 % above the linear value, recovery nearly unchanged.
  const FlowMemoryLaw truth{binder_64C(), {}, 8000.0};
  const auto d = diagnose::diagnose_mscr(sweeps(), options(), measured_from(truth),
                                         diagnose::MscrDiagnoseOptions{false});
  REQUIRE_FALSE(d.causes.empty());
  CHECK(d.causes[0].id == "stress_dependent_viscosity");
  CHECK(d.causes[0].evidence_agrees);
  CHECK_FALSE(has_cause(d, "flow_memory_loss"));
  // The matched thinning stress comes back within 10 % of the hidden one.
  CHECK(d.thinning_stress_Pa == Approx(8000.0).epsilon(0.1));
  // Model-free: the extra flow shows up in the creep strain, d(e1/s)/dJnr near 1.
  CHECK(d.split_ratio > 0.8);
}

TEST_CASE("MSCR diagnosis finds a hidden flow-induced memory loss") {
  const FlowMemoryLaw truth{binder_64C(), 1.5, {}};
  const auto d = diagnose::diagnose_mscr(sweeps(), options(), measured_from(truth),
                                         diagnose::MscrDiagnoseOptions{false});
  REQUIRE_FALSE(d.causes.empty());
  CHECK(d.causes[0].id == "flow_memory_loss");
  CHECK(d.causes[0].evidence_agrees);
  CHECK_FALSE(has_cause(d, "stress_dependent_viscosity"));
  // The extension with the shipped constant (3.3, not the hidden 1.5) still lowers the misfit.
  REQUIRE(d.causes[0].error_after);
  CHECK(*d.causes[0].error_after < *d.causes[0].error_before);
  // Model-free split: as the memory law predicts it once matched to Jnr_diff (the data came
  // from that law, so only the 1 % replicate scatter and the fit separate the two), far from the
  // ~1 of a stress-thinning dashpot.
  CHECK(d.split_ratio == Approx(d.split_ratio_memory).epsilon(0.05));
  CHECK(d.split_ratio < 0.85);
}

TEST_CASE("MSCR diagnosis finds an inconsistent replicate among the sweeps") {
  // Replicate 1 is 1.6x too soft at 58..82 C; it is the reference (most temperatures).
  const FlowMemoryLaw truth{binder_64C(), {}, {}};
  const auto d = diagnose::diagnose_mscr(sweeps(1.0 / 1.6), options(), measured_from(truth));
  REQUIRE_FALSE(d.causes.empty());
  CHECK(d.causes[0].id == "replicate_inconsistency");
  CHECK_THAT(d.causes[0].where, Catch::Contains("replicate 1"));
  CHECK(d.causes[0].evidence_agrees);
  REQUIRE(d.baseline.outliers.size() == 1u);
  CHECK(d.baseline.replicates_used == std::vector<int>{2, 3});
  // Keeping replicate 1 as the reference would move Jnr by about the factor 1.6.
  bool seen = false;
  for (const auto& s : d.sensitivities)
    if (s.what.find("scaled onto the reference replicate 1") != std::string::npos) {
      seen = true;
      CHECK(s.dJnr_01_pct == Approx(60.0).margin(12.0));
    }
  CHECK(seen);
  // Without it the prediction meets the generating law.
  const MscrResult t = predict_mscr(truth, MscrProtocol{});
  CHECK(d.baseline.linear_result.at(100).Jnr_1_kPa() ==
        Approx(t.at(100).Jnr_1_kPa()).epsilon(0.05));
  CHECK_FALSE(has_cause(d, "stress_dependent_viscosity"));
  CHECK_FALSE(has_cause(d, "flow_memory_loss"));
}

TEST_CASE("MSCR prediction: the isotherm window follows the van Gurp-Palmen check") {
  // A thermorheologically simple binder keeps every isotherm; the same binder with its
  // isotherms 1.8 deg apart in phase at equal |G*| (beyond the 1 deg tolerance) is fitted to the
  // two that bracket 64 C only, and the diagnosis reports the other window's effect.
  const MscrPredictionOptions o = options();
  const MscrPrediction simple = predict_mscr_from_sweeps(sweeps(), o);
  CHECK_FALSE(simple.bracketed);
  CHECK(simple.fit.per_temperature.size() == 4u);
  CHECK_THAT(simple.window_reason, Catch::Contains("every isotherm"));
  const FlowMemoryLaw truth{binder_64C(), {}, {}};
  const auto d = diagnose::diagnose_mscr(sweeps(1.0, -0.15), o, measured_from(truth));
  CHECK(d.baseline.bracketed);
  REQUIRE(d.baseline.fit.per_temperature.size() == 2u);
  CHECK(d.baseline.fit.per_temperature[0].T_C == Approx(58.0));
  CHECK(d.baseline.fit.per_temperature[1].T_C == Approx(70.0));
  CHECK_THAT(d.baseline.window_reason, Catch::Contains("van Gurp-Palmen"));
  bool other = false;
  for (const auto& s : d.sensitivities) other = other || s.kind == "window";
  CHECK(other);
  // Asked for explicitly, each window is used whatever the check says.
  MscrPredictionOptions all = o;
  all.isotherms = MscrPredictionOptions::Isotherms::all;
  CHECK_FALSE(predict_mscr_from_sweeps(sweeps(1.0, -0.15), all).bracketed);
  MscrPredictionOptions br = o;
  br.isotherms = MscrPredictionOptions::Isotherms::bracket;
  CHECK(predict_mscr_from_sweeps(sweeps(), br).bracketed);
}
