// Study: seed 000's questions with vedem. Uniaxial (tension-compression) complex modulus of a
// cubic-array cylinder whose bonds carry Burgers laws in the normal and in the shear direction:
//  1. Model I (separate normal and shear sets) vs Model II (the normal set used for shear too);
//  2. sensitivity of |E*| and phase to each of the 8 Burgers parameters of Model I
//     (normal Em, Cm, E1, C1 and shear Em, Cm, E1, C1): d ln|E*| / d ln p and d phase / d ln p
//     (deg per unit ln p), by central differences of +/- 5 % in p;
//  3. friction: |E*| and phase against the Coulomb coefficient mu of the bonds (Model I sets), mu
//  in
//     {0, 0.1, 0.3, 1, 3} and bonded (no friction). A frictional bond's tangential force is capped
//     at mu max(0, -f_n): none in tension, mu |f_n| in compression (DemSystem with friction_mu; the
//     bonds carry no pre-stress, so every normal force comes from the test itself). Friction makes
//     the system nonlinear, so these points are time-domain runs: the explicit integrator (velocity
//     Verlet, the rate-independent Coulomb return mapping), 2 ramped + 3 steady cycles at 10 Hz,
//     read by the harmonic fit of the last 2 (the fundamental of a response that has harmonics),
//     masses scaled by 100 to allow a 10x longer step (the specimen's first resonance, ~8 kHz
//     unscaled, drops to ~0.8 kHz; the inertia effect at 10 Hz is measured below with the exact
//     solver, mass-scaled, inertia on vs off). The bonded run with the same integrator checks the
//     time-domain reading against the exact frequency-domain point. Small strain: the geometry
//     is never updated (DemSystem's assumption), so the result does not depend on the amplitude
//     (the model is positively homogeneous of degree 1 in it).
// The sets: seed 000 calibrated its normal set on uniaxial and its shear set on shear tests of the
// same mixture; neither is in its text, so vedem takes seed 002's Burgers fit of M-0 at 30 C
// (Table 4) as the shear set and, for an incompressible isotropic material (E* = 3 G*), three times
// its springs and dashpots as the normal set. Every point is the exact steady state with inertia
// (frequency-domain solver). Specimen: a random Laguerre packing of 1000 particles in a 10 mm x
// 10 mm cylinder (specimen/laguerre_packing.hpp). Not a cubic array: under uniaxial load the bonds
// of a simple cubic lattice only stretch (no lateral coupling), so its shear set never works and
// Model I equals Model II identically (measured: ratio 1.000 at every frequency, shear
// sensitivities 0).
//   example_seed000_models [--out DIR] [--friction-only] [--friction-particles N] [--mu M1,M2,...]
//     -> OUT/seed000_models.json, OUT/seed000_models.md (parts 1-2), OUT/seed000_friction.json,
//        OUT/seed000_friction.md (part 3); --friction-only runs part 3 alone, --friction-particles
//        packs the same cylinder with N larger particles for it, --mu sets its coefficients.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "vedem/experiment/plate_tests.hpp"
#include "vedem/integrate/explicit_integrator.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/run/integrator_factory.hpp"
#include "vedem/specimen/laguerre_packing.hpp"

using namespace vedem;

namespace {

struct Burgers {
  double Em, Cm, E1, C1;  // Pa, Pa s
  GKModel model() const { return GKModel::burgers(Em, Cm, E1, C1); }
};

const std::vector<double> kFreq_Hz{0.1, 1.0, 10.0, 100.0};

struct Point {
  double E_Pa, phase_deg;
};

std::vector<Point> sweep(const Specimen& sp, const Burgers& normal,
                         const std::optional<Burgers>& shear, double delta) {
  SystemOptions so;
  so.mode = PlateMode::axial;
  const BondMaterial m = shear ? BondMaterial{normal.model(), shear->model(), delta, 1.0}
                               : BondMaterial{normal.model(), std::nullopt, delta, 1.0};
  const DemSystem sys(sp, BondMaterials(m), so);
  std::vector<Point> out;
  for (double f : kFreq_Hz) {
    const FrequencyPoint p = frequency_point_exact(sys, f, /*inertia=*/true);
    out.push_back({p.modulus_Pa, p.phase_deg});
  }
  return out;
}

std::string fmt(const char* f, double v) {
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// Part 3: the sensitivity to the friction coefficient (see the header).
void friction_study(const Specimen& sp, const Burgers& normal, const Burgers& shear, double delta,
                    const std::string& out, const std::vector<double>& mus) {
  const double f_Hz = 10.0, mass_scale = 100.0;
  SystemOptions so;
  so.mode = PlateMode::axial;
  so.mass_scale = mass_scale;
  DynamicTestOptions dt;
  dt.strain = 1e-4;
  const IntegratorFactory verlet = explicit_factory(ExplicitOptions{});
  nlohmann::ordered_json j;
  j["study"] = "seed 000: sensitivity of |E*| and phase to the bonds' Coulomb friction coefficient";
  j["specimen"] = {{"particles", sp.particles.size()}, {"bonds", sp.bonds.size()}};
  j["test"] = {{"kind", "uniaxial"},
               {"freq_Hz", f_Hz},
               {"strain", dt.strain},
               {"ramp_cycles", dt.ramp_cycles},
               {"steady_cycles", dt.steady_cycles},
               {"fit_cycles", dt.fit_cycles}};
  j["integrator"] = {{"kind", "explicit (velocity Verlet, Coulomb return mapping)"},
                     {"mass_scale", mass_scale}};
  const BondMaterial bonded{normal.model(), shear.model(), delta, 1.0};
  const DemSystem lin(sp, BondMaterials(bonded), so);
  const FrequencyPoint exact = frequency_point_exact(lin, f_Hz, true);
  const FrequencyPoint exact_qs = frequency_point_exact(lin, f_Hz, false);
  j["bonded_exact"] = {{"Estar_Pa", exact.modulus_Pa},
                       {"phase_deg", exact.phase_deg},
                       {"quasi_static_Estar_Pa", exact_qs.modulus_Pa},
                       {"quasi_static_phase_deg", exact_qs.phase_deg}};
  std::cerr << "seed000_models: friction: bonded exact |E*| " << exact.modulus_Pa / 1e6
            << " MPa, phase " << exact.phase_deg << " deg\n";
  std::ostringstream md;
  md << "## Sensitivity to the friction coefficient (uniaxial, " << f_Hz << " Hz, Model I sets)\n\n"
     << "Specimen: " << sp.particles.size() << " particles, " << sp.bonds.size()
     << " bonds. Explicit "
     << "integrator (Coulomb return mapping), masses x" << mass_scale << ", strain " << dt.strain
     << ", " << dt.ramp_cycles << " ramped + " << dt.steady_cycles << " steady cycles, the last "
     << dt.fit_cycles << " read. Bonded, exact (frequency domain, same masses): |E*| = "
     << fmt("%.3f", exact.modulus_Pa / 1e6) << " MPa, phase " << fmt("%.3f", exact.phase_deg)
     << " deg (quasi-static: " << fmt("%.3f", exact_qs.modulus_Pa / 1e6) << " MPa, "
     << fmt("%.3f", exact_qs.phase_deg) << " deg).\n\n"
     << "| mu | |E*| (MPa) | |E*| / bonded | phase (deg) | phase - bonded (deg) | last-cycle "
        "change (amplitude, phase deg) | "
        "steps | wall (s) |\n|---|---|---|---|---|---|---|---|\n";
  auto run = [&](const std::optional<double>& mu) {
    BondMaterial m = bonded;
    m.friction_mu = mu;
    const DemSystem sys(sp, BondMaterials(m), so);
    const FrequencyPoint p = frequency_point_time(sys, f_Hz, dt, verlet);
    const std::string label = mu ? fmt("%g", *mu) : std::string("bonded");
    md << "| " << label << " | " << fmt("%.3f", p.modulus_Pa / 1e6) << " | "
       << fmt("%.4f", p.modulus_Pa / exact.modulus_Pa) << " | " << fmt("%.3f", p.phase_deg) << " | "
       << fmt("%+.3f", p.phase_deg - exact.phase_deg) << " | "
       << fmt("%.1e", p.cycle_amplitude_change) << ", " << fmt("%.1e", p.cycle_phase_change_deg)
       << " | " << p.summary.steps << " | " << fmt("%.0f", p.wall_s) << " |\n";
    j["points"].push_back(
        {{"friction_mu", mu ? nlohmann::ordered_json(*mu) : nlohmann::ordered_json("bonded")},
         {"Estar_Pa", p.modulus_Pa},
         {"phase_deg", p.phase_deg},
         {"ratio_to_bonded_exact", p.modulus_Pa / exact.modulus_Pa},
         {"cycle_amplitude_change", p.cycle_amplitude_change},
         {"cycle_phase_change_deg", p.cycle_phase_change_deg},
         {"steady", p.steady},
         {"steps", p.summary.steps},
         {"dt_s", p.summary.dt_s},
         {"wall_s", p.wall_s}});
    std::cerr << "seed000_models: friction " << label << ": |E*| " << p.modulus_Pa / 1e6
              << " MPa, phase " << p.phase_deg << " deg, " << p.summary.steps << " steps, "
              << p.wall_s << " s\n";
    std::filesystem::create_directories(out);
    io::write_file_atomic(out + "/seed000_friction.json", j.dump(1) + "\n");
    io::write_file_atomic(out + "/seed000_friction.md", md.str());
  };
  run(std::nullopt);
  for (double mu : mus) run(mu);
  std::cout << md.str();
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = "out/seed000_models";
  bool friction_only = false;
  int friction_particles = 0;  // 0: the study's specimen
  std::vector<double> mus{0.0, 0.1, 0.3, 1.0, 3.0};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc)
      out = argv[++i];
    else if (a == "--friction-only")
      friction_only = true;
    else if (a == "--friction-particles" && i + 1 < argc)
      friction_particles = std::stoi(argv[++i]);
    else if (a == "--mu" && i + 1 < argc) {
      mus.clear();
      std::stringstream ss(argv[++i]);
      for (std::string item; std::getline(ss, item, ',');) mus.push_back(std::stod(item));
    } else {
      std::cerr
          << "example_seed000_models: unknown argument '" << a
          << "' (usage: [--out DIR] [--friction-only] [--friction-particles N] [--mu M1,M2,...])\n";
      return 1;
    }
  }
  try {
    RandomPackingOptions co;
    co.diameter_m = 10e-3;
    co.height_m = 10e-3;
    co.particles = 1000;
    co.diameter_min_m = 1.0e-3;  // equivalent cell diameters around (6 V / (pi N))^(1/3) = 1.14 mm
    co.diameter_max_m = 1.2e-3;
    const Specimen sp = make_laguerre_packing(co);
    const Burgers shear{7.47e7, 2.53e6, 1.87e6, 1.87e6};  // seed 002 Table 4, M-0 at 30 C (SI)
    const Burgers normal{3 * shear.Em, 3 * shear.Cm, 3 * shear.E1, 3 * shear.C1};
    const double delta = 1.0;
    std::cerr << "seed000_models: " << sp.particles.size() << " particles, " << sp.bonds.size()
              << " bonds\n";
    // Part 3 on the same cylinder packed with fewer, larger particles when asked (a cheaper
    // explicit run: fewer contacts and a longer critical step).
    auto friction_specimen = [&]() {
      if (friction_particles <= 0) return sp;
      RandomPackingOptions fo = co;
      fo.particles = friction_particles;
      const double scale = std::cbrt(static_cast<double>(co.particles) / friction_particles);
      fo.diameter_min_m = co.diameter_min_m * scale;
      fo.diameter_max_m = co.diameter_max_m * scale;
      return make_laguerre_packing(fo);
    };
    if (friction_only) {
      friction_study(friction_specimen(), normal, shear, delta, out, mus);
      return 0;
    }
    nlohmann::ordered_json j;
    j["study"] = "seed 000: Model I vs Model II, sensitivity to the 8 Burgers parameters";
    j["specimen"] = {{"kind", "random (Laguerre)"},      {"diameter_m", co.diameter_m},
                     {"height_m", co.height_m},          {"seed", co.seed},
                     {"particles", sp.particles.size()}, {"bonds", sp.bonds.size()}};
    j["freq_Hz"] = kFreq_Hz;
    const auto m1 = sweep(sp, normal, shear, delta);
    const auto m2 = sweep(sp, normal, std::nullopt, delta);
    std::ostringstream md;
    md << "## Model I (separate normal and shear sets) vs Model II (shear = normal)\n\n"
          "| f (Hz) | |E*| Model I (MPa) | |E*| Model II (MPa) | ratio II/I | phase I (deg) | "
          "phase II (deg) | "
          "macro phase, normal set (deg) |\n|---|---|---|---|---|---|---|\n";
    for (std::size_t k = 0; k < kFreq_Hz.size(); ++k) {
      const double w = omega_from_hz(kFreq_Hz[k]);
      md << "| " << kFreq_Hz[k] << " | " << fmt("%.2f", m1[k].E_Pa / 1e6) << " | "
         << fmt("%.2f", m2[k].E_Pa / 1e6) << " | " << fmt("%.3f", m2[k].E_Pa / m1[k].E_Pa) << " | "
         << fmt("%.2f", m1[k].phase_deg) << " | " << fmt("%.2f", m2[k].phase_deg) << " | "
         << fmt("%.2f", normal.model().phase_deg(w)) << " |\n";
      j["model_I"].push_back(
          {{"freq_Hz", kFreq_Hz[k]}, {"Estar_Pa", m1[k].E_Pa}, {"phase_deg", m1[k].phase_deg}});
      j["model_II"].push_back(
          {{"freq_Hz", kFreq_Hz[k]}, {"Estar_Pa", m2[k].E_Pa}, {"phase_deg", m2[k].phase_deg}});
    }
    // Sensitivity of Model I.
    const char* names[8] = {"normal Em", "normal Cm", "normal E1", "normal C1",
                            "shear Em",  "shear Cm",  "shear E1",  "shear C1"};
    md << "\n## Sensitivity of Model I: d ln|E*| / d ln p (and d phase / d ln p, deg)\n\n| "
          "parameter |";
    for (double f : kFreq_Hz) md << " " << f << " Hz |";
    md << "\n|---|";
    for (std::size_t k = 0; k < kFreq_Hz.size(); ++k) md << "---|";
    md << "\n";
    const double h = 0.05;
    for (int p = 0; p < 8; ++p) {
      auto perturbed = [&](double factor) {
        Burgers n = normal, s = shear;
        double* v[8] = {&n.Em, &n.Cm, &n.E1, &n.C1, &s.Em, &s.Cm, &s.E1, &s.C1};
        *v[p] *= factor;
        return sweep(sp, n, s, delta);
      };
      const auto up = perturbed(1 + h), dn = perturbed(1 - h);
      const double dlnp = std::log((1 + h) / (1 - h));
      md << "| " << names[p] << " |";
      nlohmann::ordered_json jp;
      jp["parameter"] = names[p];
      for (std::size_t k = 0; k < kFreq_Hz.size(); ++k) {
        const double sE = std::log(up[k].E_Pa / dn[k].E_Pa) / dlnp;
        const double sP = (up[k].phase_deg - dn[k].phase_deg) / dlnp;
        md << " " << fmt("%.3f", sE) << " (" << fmt("%.2f", sP) << ") |";
        jp["dlnE_dlnp"].push_back(sE);
        jp["dphase_deg_dlnp"].push_back(sP);
      }
      md << "\n";
      j["sensitivity"].push_back(jp);
      std::cerr << "seed000_models: sensitivity to " << names[p] << " done\n";
    }
    md << "| friction | see seed000_friction.md (a time-domain study: friction makes the system "
          "nonlinear) |\n";
    j["friction"] = "see seed000_friction.json";
    std::filesystem::create_directories(out);
    io::write_file_atomic(out + "/seed000_models.json", j.dump(1) + "\n");
    io::write_file_atomic(out + "/seed000_models.md", md.str());
    std::cout << md.str();
    friction_study(friction_specimen(), normal, shear, delta, out, mus);
  } catch (const std::exception& e) {
    std::cerr << "example_seed000_models: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
