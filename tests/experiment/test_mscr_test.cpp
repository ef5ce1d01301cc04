// The MSCR test on a DemSystem (experiment/mscr_test.hpp): the load history and its sample and
// restart times, the options' messages, and the linear case against the closed form.
// Linear case: every bond carries seed 002's Burgers law of M-0 at 30 C and the plates are rigidly
// bonded, so the quasi-static assembly is the macroscopic law times one geometric constant c
// (docs/DESIGN.md section 1; read from the frequency-domain solution without inertia, as
// verification/experiment/verify_creep.cpp does): the DEM strain under the ramped MSCR load is the
// law's ramped superposition (mscr_ramped_prediction) divided by c, R is the law's R and c Jnr the
// law's Jnr.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "../system/small_specimen.hpp"
#include "vedem/experiment/mscr_test.hpp"
#include "vedem/experiment/reference_cases.hpp"
#include "vedem/integrate/cvode_integrator.hpp"

using namespace vedem;

namespace {

// Seed 002 Table 4, M-0 at 30 C (examples/materials/seed002_M-0_30C_burgers.toml).
GKModel m0_burgers() { return GKModel::burgers(7.47e7, 2.53e6, 1.87e6, 1.87e6); }

// A shortened MSCR: 2 cycles per stress, 3 s of recovery.
MscrTestOptions short_mscr() {
  MscrTestOptions o;
  o.protocol.stresses_Pa = {100.0, 3200.0};
  o.protocol.cycles = 2;
  o.protocol.creep_s = 1.0;
  o.protocol.recovery_s = 3.0;
  o.samples_per_phase = 8;
  return o;
}

IntegratorFactory cvode(double rtol, double strain) {
  return [rtol, strain](const DemSystem& s, PlateInput in) {
    CvodeOptions o;
    o.rtol = rtol;
    o.max_order = 2;  // as for creep (A-stable BDF; scenario.hpp, verify_creep.cpp)
    return std::make_unique<CvodeIntegrator>(s, std::move(in), scales_for_plate_test(s, strain, o));
  };
}

// The cubic Burgers assembly of the linear-case tests: the law in every bond, the geometric
// constant c (read from the frequency-domain solution without inertia), the system with the
// loaded plate, and the tolerance scale from the smallest strain read (one creep phase at the
// lowest stress).
struct BurgersAssembly {
  GKModel law = m0_burgers();
  Specimen sp = small_cubic(2.4e-3, 2e-3);
  BondMaterials bonds = uniform_bonds(law);
  double c = frequency_point_exact(DemSystem(sp, bonds, SystemOptions{}), 1.0, false).modulus_Pa /
             law.modulus_abs_Pa(omega_from_hz(1.0));
  DemSystem loaded{sp, bonds, loaded_plate()};
  double strain_scale = 100.0 * law.creep_compliance(1.0) / c;
  static SystemOptions loaded_plate() {
    SystemOptions lo;
    lo.drive = PlateDrive::loaded;
    return lo;
  }
};

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace

TEST_CASE("MSCR load history: plateaus, readings at the ramps' starts, restart times",
          "[experiment][mscr]") {
  MscrTestOptions o = short_mscr();
  o.protocol.conditioning_cycles = 1;
  const MscrProtocol& p = o.protocol;  // 5 cycles: 100 (conditioning), 100, 100, 3200, 3200
  REQUIRE(p.total_cycles() == 5);
  for (int k = 0; k < p.total_cycles(); ++k) {
    const double tk = p.cycle_start_s(k);
    CHECK(mscr_stress_Pa(o, tk) == 0.0);  // not yet on
    CHECK(mscr_stress_Pa(o, tk + 0.5 * o.ramp_s) ==
          Approx(p.cycle_stress_Pa(k) * smooth_ramp(0.5 * o.ramp_s, o.ramp_s)).epsilon(1e-9));
    CHECK(mscr_stress_Pa(o, tk + 0.5) == p.cycle_stress_Pa(k));
    CHECK(mscr_stress_Pa(o, tk + p.creep_s) == Approx(p.cycle_stress_Pa(k)).epsilon(1e-12));
    CHECK(mscr_stress_Pa(o, tk + p.creep_s + 1.0) == 0.0);
  }
  CHECK(mscr_stress_Pa(o, 0.0) == 0.0);
  CHECK(mscr_stress_Pa(o, -1.0) == 0.0);
  CHECK(mscr_stress_Pa(o, p.duration_s() + 1.0) == 0.0);

  const auto t = mscr_sample_times(o);
  const std::size_t n = static_cast<std::size_t>(o.samples_per_phase);
  REQUIRE(t.size() == 2 * n * p.total_cycles());
  for (std::size_t i = 1; i < t.size(); ++i) CHECK(t[i] > t[i - 1]);
  for (int k = 0; k < p.total_cycles(); ++k) {
    const std::size_t base = 2 * n * static_cast<std::size_t>(k);
    CHECK(t[base] == Approx(p.cycle_start_s(k) + o.ramp_s).epsilon(1e-14));  // the ramp's end
    CHECK(t[base + n - 1] == p.cycle_start_s(k) + p.creep_s);                // ec, exactly
    CHECK(t[base + 2 * n - 1] == p.cycle_start_s(k + 1));                    // er, exactly
  }
  const auto r = mscr_restart_times(o);
  REQUIRE(r.size() == 2 * static_cast<std::size_t>(p.total_cycles()) - 1);
  CHECK(r.front() == p.creep_s);
  CHECK(r[1] == p.cycle_start_s(1));
  CHECK(r.back() == p.cycle_start_s(4) + p.creep_s);
}

TEST_CASE("MSCR options: messages name the field, the value and the rule", "[experiment][mscr]") {
  auto message = [](const MscrTestOptions& o) {
    try {
      o.validate();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  MscrTestOptions o = short_mscr();
  CHECK(message(o).empty());
  o.ramp_s = 1.0;  // = creep_s
  CHECK(contains(message(o), "ramp_s = 1 s must be positive and below creep_s = 1 s"));
  o.ramp_s = 0.0;
  CHECK(contains(message(o), "ramp_s = 0 s must be positive"));
  o = short_mscr();
  o.samples_per_phase = 1;
  CHECK(contains(message(o), "samples_per_phase = 1 must be an integer in [2, 10000]"));
  o = short_mscr();
  o.protocol.stresses_Pa = {100.0, -5.0};
  CHECK(contains(message(o), "stresses_Pa[1] = -5 must be positive"));

  // A prescribed plate cannot be loaded.
  const Specimen sp = small_cubic(1.2e-3, 0.8e-3);
  const DemSystem prescribed(sp, uniform_bonds(m0_burgers()), SystemOptions{});
  CHECK_THROWS_WITH(mscr_test(prescribed, short_mscr(), cvode(1e-4, 1e-5)),
                    Catch::Contains("an MSCR test needs a loaded plate"));
}

TEST_CASE(
    "the ramped prediction tends to T 350's ideal steps as the ramp shortens, linear and "
    "nonlinear",
    "[experiment][mscr]") {
  MscrTestOptions o = short_mscr();
  for (const bool nonlinear : {false, true}) {
    FlowMemoryLaw law;
    law.model = m0_burgers();
    if (nonlinear) law.memory_strain = 2e-3;  // strongly nonlinear at 3.2 kPa (flow 1.3e-3 / s)
    const MscrResult ideal = predict_mscr(law, o.protocol);
    double prev = 0.0;
    for (const double ramp : {1e-2, 1e-3, 1e-4}) {
      o.ramp_s = ramp;
      const MscrPrediction r = mscr_ramped_prediction(law, o);
      double d = 0.0;
      for (std::size_t i = 0; i < ideal.per_stress.size(); ++i) {
        d = std::max(d, std::abs(r.mscr.per_stress[i].R_fraction - ideal.per_stress[i].R_fraction));
        d = std::max(d, std::abs(r.mscr.per_stress[i].Jnr_1_Pa / ideal.per_stress[i].Jnr_1_Pa - 1));
      }
      INFO((nonlinear ? "nonlinear" : "linear") << ", ramp " << ramp << " s: largest change " << d);
      // The ramp delays each pulse by ramp_s / 2 on average: the change is O(ramp_s / creep_s)
      // and falls in proportion to the ramp.
      CHECK(d <= 2.0 * ramp / o.protocol.creep_s);
      if (prev > 0.0) CHECK(d < 0.2 * prev);
      prev = d;
    }
  }
  // Linear law through both paths: the superposition of ramp convolutions (exact) and the
  // exponential midpoint rule of the nonlinear path on the same law (memory_strain so large that
  // the law is linear to 1e-12 over this protocol) agree to the midpoint rule's error.
  o.ramp_s = 1e-3;
  FlowMemoryLaw lin;
  lin.model = m0_burgers();
  FlowMemoryLaw almost = lin;
  almost.memory_strain = 1e12;
  const MscrPrediction a = mscr_ramped_prediction(lin, o), b = mscr_ramped_prediction(almost, o);
  double worst = 0.0;
  for (std::size_t i = 0; i < a.strain.size(); ++i)
    worst = std::max(worst, std::abs(b.strain[i] / a.strain[i] - 1));
  INFO("midpoint path vs superposition: " << worst);
  CHECK(worst <= 1e-8);
}

TEST_CASE(
    "MSCR of the Burgers assembly by CVODE equals the closed-form ramped superposition over "
    "the geometric constant",
    "[experiment][mscr]") {
  const BurgersAssembly A;
  const GKModel& law = A.law;
  const double c = A.c;
  const DemSystem& loaded = A.loaded;
  const MscrTestOptions o = short_mscr();
  constexpr double kRtol = 1e-6;
  const double strain_scale = A.strain_scale;
  const MscrTestResult dem = mscr_test(loaded, o, cvode(kRtol, strain_scale));
  FlowMemoryLaw macro;
  macro.model = law;
  const MscrPrediction pred = mscr_ramped_prediction(macro, o);
  REQUIRE(dem.curve.size() == pred.strain.size() + 1);
  CHECK(dem.curve.front().strain == 0.0);
  double worst = 0.0, t_worst = 0.0;
  for (std::size_t i = 0; i < pred.strain.size(); ++i) {
    const HistoryPoint& p = dem.curve[i + 1];
    CHECK(p.t_s == pred.t_s[i]);
    const double e = std::abs(p.strain / (pred.strain[i] / c) - 1.0);
    if (e > worst) {
      worst = e;
      t_worst = p.t_s;
    }
  }
  // The bound: the global error of CVODE on this dissipative system is a small multiple of rtol
  // (creep: 6.6 rtol, verify_creep.cpp); 100 rtol leaves room for the restarts at each ramp.
  INFO("c = " << c << "; max |strain_DEM / (strain_ramped / c) - 1| = " << worst
              << " at t = " << t_worst << " s; " << dem.summary.one_line());
  CHECK(worst <= 100 * kRtol);
  // The check can fail: the same strains against the law with a 1e-3 different constant.
  CHECK(std::abs(dem.curve.back().strain / (pred.strain.back() / (1.001 * c)) - 1.0) > 100 * kRtol);

  // R and Jnr: the DEM's R is the law's (a ratio of strains), c Jnr the law's Jnr, to the same
  // bound; against T 350's ideal steps (predict_mscr) they differ by the ramp's delay, O(ramp_s /
  // creep_s) = 1e-3 (the previous test), and the bound is 2e-3.
  const MscrResult ideal = predict_mscr(macro, o.protocol);
  for (std::size_t i = 0; i < o.protocol.stresses_Pa.size(); ++i) {
    const auto& d = dem.mscr.per_stress[i];
    const auto& m = pred.mscr.per_stress[i];
    const auto& s = ideal.per_stress[i];
    INFO("stress " << d.stress_Pa << " Pa: R " << d.R_fraction << " (ramped law " << m.R_fraction
                   << ", ideal " << s.R_fraction << "), c Jnr " << c * d.Jnr_1_kPa()
                   << " 1/kPa (ramped law " << m.Jnr_1_kPa() << ", ideal " << s.Jnr_1_kPa() << ")");
    CHECK(std::abs(d.R_fraction - m.R_fraction) <= 100 * kRtol);
    CHECK(std::abs(c * d.Jnr_1_Pa / m.Jnr_1_Pa - 1.0) <= 100 * kRtol);
    CHECK(std::abs(d.R_fraction - s.R_fraction) <= 2e-3);
    CHECK(std::abs(c * d.Jnr_1_Pa / s.Jnr_1_Pa - 1.0) <= 2e-3);
  }
  CHECK(std::abs(dem.mscr.R_diff_fraction - pred.mscr.R_diff_fraction) <= 1e3 * kRtol);
  CHECK(std::abs(dem.mscr.Jnr_diff_fraction - pred.mscr.Jnr_diff_fraction) <= 1e3 * kRtol);
  WARN("MSCR (2 cycles per stress, 1 s + 3 s) of the Burgers assembly: c = "
       << c << ", max strain error " << worst << " at " << t_worst << " s; R "
       << dem.mscr.per_stress[0].R_fraction << " / " << dem.mscr.per_stress[1].R_fraction << "; "
       << dem.summary.one_line() << "; " << dem.wall_s << " s");
}

TEST_CASE(
    "MSCR by CVODE with the condensed solver: the restarts reuse stored factors, the strains "
    "stay those of the closed form",
    "[experiment][mscr]") {
  const BurgersAssembly A;
  const double c = A.c;
  const MscrTestOptions o = short_mscr();
  constexpr double kRtol = 1e-6;
  const double strain_scale = A.strain_scale;
  auto condensed = [&](double cache_bytes) {
    return [=](const DemSystem& s, PlateInput in) {
      CvodeOptions co;
      co.rtol = kRtol;
      co.max_order = 2;
      co.linear_solver = LinearSolver::condensed;
      co.condensed.factor_cache_bytes = cache_bytes;
      return std::make_unique<CvodeIntegrator>(s, std::move(in),
                                               scales_for_plate_test(s, strain_scale, co));
    };
  };
  const MscrTestResult kept =
      mscr_test(A.loaded, o, condensed(CondensedOptions{}.factor_cache_bytes));
  const MscrTestResult anew = mscr_test(A.loaded, o, condensed(0.0));
  FlowMemoryLaw macro;
  macro.model = A.law;
  const MscrPrediction pred = mscr_ramped_prediction(macro, o);
  REQUIRE(kept.curve.size() == pred.strain.size() + 1);
  double worst = 0.0;
  for (std::size_t i = 0; i < pred.strain.size(); ++i)
    worst = std::max(worst, std::abs(kept.curve[i + 1].strain / (pred.strain[i] / c) - 1.0));
  INFO("stored factors: " << kept.summary.one_line() << "; factoring anew: "
                          << anew.summary.one_line() << "; max strain error " << worst);
  // The same bound as the KLU run above (100 rtol): a stored factor within CVODE's own gamma
  // rule changes the Newton iterations, not the error test.
  CHECK(worst <= 100 * kRtol);
  // The 8 restarts (one per ramp) start from small steps each time, and the gammas of the
  // growing steps come back: stored factors are taken, and fewer are computed.
  CHECK(kept.summary.factor_reuses > 0);
  CHECK(kept.summary.factorizations < anew.summary.factorizations);
  CHECK(anew.summary.factor_reuses == 0);
}

TEST_CASE("MSCR with checkpoints: a resumed run equals the uninterrupted one",
          "[experiment][mscr]") {
  const Specimen sp = testing::small_specimen(3, 3, 4, true);
  const BondMaterials mats = testing::two_phase_materials();
  SystemOptions so;
  so.drive = PlateDrive::loaded;
  const DemSystem sys(sp, mats, so);
  MscrTestOptions o;
  o.protocol.stresses_Pa = {100.0, 200.0};
  o.protocol.cycles = 1;
  o.protocol.creep_s = 2e-2;
  o.protocol.recovery_s = 3e-2;
  o.samples_per_phase = 4;
  const IntegratorFactory make = cvode(1e-6, 1e-6);
  std::vector<TestCheckpoint> saved;
  CheckpointPolicy pol;
  pol.every_s = 0.03;  // in recovery, creep, recovery (on no ramp): 3 checkpoints
  pol.save = [&](const TestCheckpoint& k) { saved.push_back(k); };
  std::vector<TestProgress> reports;
  pol.progress = [&](const TestProgress& p) { reports.push_back(p); };
  pol.progress_every_s = 0.0;
  const MscrTestResult ref = mscr_test(sys, o, make, pol);
  REQUIRE(saved.size() == 3);
  CHECK(saved[0].test == "mscr");
  REQUIRE_FALSE(reports.empty());
  CHECK(reports.back().test == "mscr");
  CHECK(reports.back().end_s == o.protocol.duration_s());
  for (const TestCheckpoint& k : saved) {
    CheckpointPolicy again;
    again.every_s = pol.every_s;
    again.resume = &k;
    const MscrTestResult r = mscr_test(sys, o, make, again);
    REQUIRE(r.curve.size() == ref.curve.size());
    for (std::size_t i = 0; i < r.curve.size(); ++i)
      CHECK(r.curve[i].strain == ref.curve[i].strain);
    CHECK(r.summary.steps == ref.summary.steps);
    CHECK(r.mscr.per_stress[1].Jnr_1_Pa == ref.mscr.per_stress[1].Jnr_1_Pa);
  }
}
