// Verification: the MSCR test (experiment/mscr_test.hpp) of the bonded Burgers assembly against the
// closed form. Every contact carries the same Burgers law, the plates are rigidly bonded, so the
// quasi-static assembly is the macroscopic law times one geometric constant c (docs/DESIGN.md
// section 1; read from the frequency-domain solution without inertia, as verify_creep.cpp does).
// Under the ramped MSCR load tau(t) = sum_k s_k (r(t - t_k) - r(t - t_k - creep_s)) the DEM strain
// is then the law's ramped superposition divided by c,
//   gamma_DEM(t) = sum_k s_k (J_r(t - t_k) - J_r(t - t_k - creep_s)) / c,
// J_r the ramp convolution of the closed-form Burgers compliance (experiment/ramp_convolution.hpp),
// so R_DEM = R_law and c Jnr_DEM = Jnr_law for the same ramped load, and against T 350's ideal
// steps (predict_mscr) they differ by the ramp's delay, O(ramp_s / creep_s).
// Set-up: verify_creep.cpp's 1838-state cubic specimen and CVODE settings (rtol 1e-6, BDF order
// <= 2, ramp 1e-3 s), the law seed 002 Table 4 gives M-0 at 30 C (its Maxwell time 0.034 s and
// retardation time 1 s make R about 0.47), T 350 timing (1 s creep, 9 s recovery) with one
// conditioning cycle and 2 cycles at each of 0.1 and 3.2 kPa (50 s).
//   expected: |gamma_DEM / (gamma_r / c) - 1| <= 100 rtol at every sample (16 per phase, from the
//   ramp's end on; the creep case's global error is 6.6 rtol, the restarts at each ramp add a few
//   rtol at most); |R_DEM - R_r| <= 100 rtol, |c Jnr_DEM / Jnr_r - 1| <= 100 rtol; against the
//   ideal steps |R_DEM - R_ideal| and |c Jnr_DEM / Jnr_ideal - 1| <= 2 ramp_s / creep_s = 2e-3.
//   A 0.1 % error in c must break the first bound.
//   Measured: c = 0.2215, max strain error 1.5e-5 (at the first sample, the end of the first
//   ramp), R 0.47042 / 0.47040 at 0.1 / 3.2 kPa (ramped law 0.47042, ideal steps 0.47063): |dR|
//   2.0e-6, |dJnr| 3.9e-8 against the ramped law, 2.1e-4 and 3.9e-8 against the ideal steps (the
//   ramp delays creep and recovery alike, so the unrecovered flow strain does not see it); 8332
//   steps, 6.6 s.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "cases.hpp"
#include "vedem/experiment/mscr_test.hpp"

using namespace vedem;
using namespace vedem::verification;

TEST_CASE(
    "MSCR of the Burgers assembly equals the closed-form ramped superposition over the "
    "geometric constant") {
  const GKModel law = GKModel::burgers(7.47e7, 2.53e6, 1.87e6, 1.87e6);
  const Specimen sp = small_cubic(2.4e-3, 2e-3);
  const DemSystem prescribed(sp, uniform(law), SystemOptions{});
  const double c = frequency_point_exact(prescribed, 1.0, /*inertia=*/false).modulus_Pa /
                   law.modulus_abs_Pa(omega_from_hz(1.0));
  SystemOptions lo;
  lo.drive = PlateDrive::loaded;
  const DemSystem loaded(sp, uniform(law), lo);

  MscrTestOptions o;
  o.protocol.stresses_Pa = {100.0, 3200.0};
  o.protocol.cycles = 2;
  o.protocol.conditioning_cycles = 1;
  o.protocol.creep_s = 1.0;
  o.protocol.recovery_s = 9.0;
  o.ramp_s = 1e-3;
  constexpr double kRtol = 1e-6;
  CvodeOptions base;
  base.rtol = kRtol;
  base.max_order = 2;
  // tolerance scales from the smallest strain read: one creep phase at the lowest stress
  const CvodeOptions co =
      scales_for_plate_test(loaded, 100.0 * law.creep_compliance(o.protocol.creep_s) / c, base);
  const MscrTestResult dem = mscr_test(loaded, o, cvode_factory(co));

  FlowMemoryLaw macro;
  macro.model = law;
  const MscrPrediction r = mscr_ramped_prediction(macro, o);
  REQUIRE(dem.curve.size() == r.strain.size() + 1);
  double worst = 0.0, t_worst = 0.0, worst_c = 0.0;
  for (std::size_t i = 0; i < r.strain.size(); ++i) {
    const double g = dem.curve[i + 1].strain;
    const double e = std::abs(g / (r.strain[i] / c) - 1.0);
    if (e > worst) {
      worst = e;
      t_worst = r.t_s[i];
    }
    worst_c = std::max(worst_c, std::abs(g / (r.strain[i] / (1.001 * c)) - 1.0));
  }
  INFO("c = " << c << ": max |gamma_DEM / (gamma_r / c) - 1| = " << worst << " at t = " << t_worst
              << " s; with c 0.1 % off " << worst_c << "; " << dem.summary.one_line());
  CHECK(worst <= 100 * kRtol);
  CHECK(worst_c > 100 * kRtol);

  const MscrResult ideal = predict_mscr(macro, o.protocol);
  double dR = 0.0, dJ = 0.0, dR_ideal = 0.0, dJ_ideal = 0.0;
  for (std::size_t i = 0; i < o.protocol.stresses_Pa.size(); ++i) {
    const auto& d = dem.mscr.per_stress[i];
    dR = std::max(dR, std::abs(d.R_fraction - r.mscr.per_stress[i].R_fraction));
    dJ = std::max(dJ, std::abs(c * d.Jnr_1_Pa / r.mscr.per_stress[i].Jnr_1_Pa - 1.0));
    dR_ideal = std::max(dR_ideal, std::abs(d.R_fraction - ideal.per_stress[i].R_fraction));
    dJ_ideal = std::max(dJ_ideal, std::abs(c * d.Jnr_1_Pa / ideal.per_stress[i].Jnr_1_Pa - 1.0));
  }
  INFO("R, Jnr against the ramped law: " << dR << ", " << dJ << "; against ideal steps: "
                                         << dR_ideal << ", " << dJ_ideal);
  CHECK(dR <= 100 * kRtol);
  CHECK(dJ <= 100 * kRtol);
  CHECK(dR_ideal <= 2e-3);
  CHECK(dJ_ideal <= 2e-3);
  WARN("MSCR (1 + 2 x 2 cycles, 1 s + 9 s), Burgers assembly: c = "
       << c << ", max strain error " << worst << " at " << t_worst << " s; R "
       << dem.mscr.per_stress[0].R_fraction << " / " << dem.mscr.per_stress[1].R_fraction
       << " (law " << r.mscr.per_stress[0].R_fraction << ", ideal "
       << ideal.per_stress[0].R_fraction << "); |dR| " << dR << ", |dJnr| " << dJ
       << "; against ideal steps " << dR_ideal << ", " << dJ_ideal << "; " << dem.summary.one_line()
       << "; " << dem.wall_s << " s");
}
