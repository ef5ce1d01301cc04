// Study: seed 001's questions with vedem. A cubic-array cylinder (10 mm x 15 mm) of spheres under a
// uniaxial tension-compression sweep, every bond carrying ONE constant Burgers set for all
// frequencies (seed 001's calibration choice), for several ball radii (the "ball density"):
//   - the Burgers set: vedem's fit (calibrate::fit_material, model burgers, free shifts) to the
//     real DSR data of TFHRC PTF lane 1, replicate 1, over its whole master curve at 46 C; the
//     uniaxial law is E* = 3 G* (incompressible isotropic binder; seed 001's mixture data are not
//     in its text), and alpha = 1 (Model II);
//   - radii 1, 0.75, 0.5, 0.375 mm (91 to 2420 particles; r = 0.25 mm, 8500 particles, costs
//   minutes
//     per frequency-domain point with the direct LU on this machine and is left out);
//   - per radius: particles, bonds, the geometric constant c = |E*|_DEM / |E*|_macro at delta = 1
//     and so the delta that calibrates it (delta = 1/c), the DEM |E*| and phase with inertia at
//     0.1..1000 Hz against the macroscopic law, and the internal stress distribution at the peak of
//     a 10 Hz cycle of strain amplitude 1e-4: axial particle stress sigma_zz of the particles not
//     bonded to a plate, mean, coefficient of variation, 5/50/95 % quantiles, over the nominal
//     stress |E*| 1e-4 (experiment/steady_state.hpp, DemSystem::particle_stress).
//   example_seed001_ball_density [--data DIR] [--out DIR]
//     -> OUT/seed001_ball_density.json, OUT/seed001_ball_density.md
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "vedem/calibrate/fit_material.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/experiment/steady_state.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/specimen/cubic_array.hpp"

using namespace vedem;

namespace {

std::string fmt(const char* f, double v) {
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

GKModel times3(const GKModel& g) {
  std::vector<KelvinElement> k;
  for (const auto& e : g.kelvin()) k.push_back({3 * e.E_Pa, 3 * e.C_Pa_s});
  return GKModel::generalized_kelvin(3 * g.Em_Pa(), 3 * g.Cm_Pa_s(), k);
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  return i + 1 < v.size() ? v[i] + (pos - i) * (v[i + 1] - v[i]) : v.back();
}

}  // namespace

int main(int argc, char** argv) {
  std::string data_dir = "data", out = "out/seed001_ball_density";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc)
      out = argv[++i];
    else if (a == "--data" && i + 1 < argc)
      data_dir = argv[++i];
    else {
      std::cerr << "example_seed001_ball_density: unknown argument '" << a
                << "' (usage: [--data DIR] [--out DIR])\n";
      return 1;
    }
  }
  try {
    calibrate::FitOptions fo;
    fo.material = "ptf-lane-1";
    fo.replicates = {1};
    fo.model = "burgers";
    fo.Tref_C = 46.0;
    const calibrate::FitResult fit = calibrate::fit_material(
        calibrate::read_dataset(data_dir + "/tfhrc_ptf_binders_lanes1-5.csv"), fo);
    const GKModel shear = fit.model, law = times3(shear);
    std::cerr << "seed001_ball_density: Burgers fit of lane 1 at 46 C: " << fit.overall.text()
              << "\n";
    nlohmann::ordered_json j;
    j["study"] =
        "seed 001: one constant Burgers set, uniaxial sweep, ball density, internal stresses";
    j["burgers_fit"] = {{"data", "TFHRC PTF lane 1, replicate 1, Tref 46 C"},
                        {"Em_Pa", shear.Em_Pa()},
                        {"Cm_Pa_s", shear.Cm_Pa_s()},
                        {"E1_Pa", shear.kelvin()[0].E_Pa},
                        {"C1_Pa_s", shear.kelvin()[0].C_Pa_s},
                        {"Gstar_err_pct", fit.overall.Gstar_pct},
                        {"phase_err_deg", fit.overall.phase_deg},
                        {"uniaxial", "E* = 3 G*"}};
    const std::vector<double> freqs{0.1, 1.0, 10.0, 100.0, 1000.0};
    j["freq_Hz"] = freqs;
    std::ostringstream md;
    md << "Burgers set fitted to TFHRC lane 1 (46 C, whole master curve): Em "
       << fmt("%.3g", shear.Em_Pa()) << " Pa, Cm " << fmt("%.3g", shear.Cm_Pa_s()) << " Pa s, E1 "
       << fmt("%.3g", shear.kelvin()[0].E_Pa) << " Pa, C1 " << fmt("%.3g", shear.kelvin()[0].C_Pa_s)
       << " Pa s; fit error " << fit.overall.text() << ". Uniaxial law E* = 3 G*.\n\n"
       << "| r (mm) | particles | bonds | c = DEM/macro at delta 1 | delta | phase DEM - macro at "
          "1000 Hz (deg) "
          "| |E*| DEM/macro at 1000 Hz | mean sigma_zz / nominal | sigma_zz CV | q05 / mean | q95 "
          "/ mean |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|\n";
    std::filesystem::create_directories(out);
    for (double r : {1.0e-3, 0.75e-3, 0.5e-3, 0.375e-3}) {
      CubicArrayOptions co;
      co.diameter_m = 10e-3;
      co.height_m = 15e-3;
      co.radius_m = r;
      co.mass_basis = CubicArrayOptions::MassBasis::cell;
      const Specimen sp = make_cubic_array(co);
      SystemOptions so;
      so.mode = PlateMode::axial;
      const DemSystem unit(sp, BondMaterials(BondMaterial{law, std::nullopt, 1.0, 1.0}), so);
      const double w10 = omega_from_hz(10.0);
      const double c =
          frequency_point_exact(unit, 10.0, false).modulus_Pa / law.modulus_abs_Pa(w10);
      const double delta = 1.0 / c;
      const DemSystem sys(sp, BondMaterials(BondMaterial{law, std::nullopt, delta, 1.0}), so);
      nlohmann::ordered_json jr;
      jr["radius_m"] = r;
      jr["particles"] = sp.particles.size();
      jr["bonds"] = sp.bonds.size();
      jr["geometric_constant"] = c;
      jr["delta"] = delta;
      double last_dphase = 0.0, last_ratio = 0.0;
      for (double f : freqs) {
        const FrequencyPoint p = frequency_point_exact(sys, f, /*inertia=*/true);
        const double w = omega_from_hz(f);
        last_dphase = p.phase_deg - law.phase_deg(w);
        last_ratio = p.modulus_Pa / law.modulus_abs_Pa(w);
        jr["sweep"].push_back({{"freq_Hz", f},
                               {"Estar_Pa", p.modulus_Pa},
                               {"phase_deg", p.phase_deg},
                               {"macro_Estar_Pa", law.modulus_abs_Pa(w)},
                               {"macro_phase_deg", law.phase_deg(w)}});
      }
      // Internal stresses at the peak of a 10 Hz cycle, strain amplitude 1e-4.
      const double strain = 1e-4, s0 = plate_amplitude(sys, strain);
      const SteadyStateSnapshot snap = steady_state_snapshot(sys, w10, true, s0);
      const auto sig = sys.particle_stress(snap.y.data(), s0);
      std::vector<double> szz;
      for (std::size_t i = 0; i < sp.particles.size(); ++i)
        if (sys.free_index(static_cast<int>(i)) >= 0) szz.push_back(sig[i][2]);
      double mean = 0.0, var = 0.0;
      for (double v : szz) mean += v / szz.size();
      for (double v : szz) var += (v - mean) * (v - mean) / szz.size();
      const double nominal =
          modulus_factor(sys) * snap.plate_stiffness.real() * strain;  // Re(E*) strain at the peak
      const double cv = std::sqrt(var) / std::abs(mean);
      jr["stress_10Hz"] = {{"strain", strain},
                           {"free_particles", szz.size()},
                           {"mean_szz_Pa", mean},
                           {"nominal_stress_Pa", nominal},
                           {"cv", cv},
                           {"q05_Pa", quantile(szz, 0.05)},
                           {"q50_Pa", quantile(szz, 0.5)},
                           {"q95_Pa", quantile(szz, 0.95)}};
      j["radii"].push_back(jr);
      md << "| " << r * 1e3 << " | " << sp.particles.size() << " | " << sp.bonds.size() << " | "
         << fmt("%.4f", c) << " | " << fmt("%.3f", delta) << " | " << fmt("%.3g", last_dphase)
         << " | " << fmt("%.5f", last_ratio) << " | " << fmt("%.4f", mean / nominal) << " | "
         << fmt("%.3g", cv) << " | " << fmt("%.3f", quantile(szz, 0.05) / mean) << " | "
         << fmt("%.3f", quantile(szz, 0.95) / mean) << " |\n";
      // Finished radii are kept: both files are rewritten after every radius.
      io::write_file_atomic(out + "/seed001_ball_density.json", j.dump(1) + "\n");
      io::write_file_atomic(out + "/seed001_ball_density.md", md.str());
      std::cerr << "seed001_ball_density: r = " << r * 1e3 << " mm, " << sp.particles.size()
                << " particles, c = " << c << ", stress CV " << cv << "\n";
    }
    std::cout << md.str();
  } catch (const std::exception& e) {
    std::cerr << "example_seed001_ball_density: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
