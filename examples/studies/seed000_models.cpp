// Study: seed 000's questions with vedem. Uniaxial (tension-compression) complex modulus of a
// cubic-array cylinder whose bonds carry Burgers laws in the normal and in the shear direction:
//  1. Model I (separate normal and shear sets) vs Model II (the normal set used for shear too);
//  2. sensitivity of |E*| and phase to each of the 8 Burgers parameters of Model I
//     (normal Em, Cm, E1, C1 and shear Em, Cm, E1, C1): d ln|E*| / d ln p and d phase / d ln p
//     (deg per unit ln p), by central differences of +/- 5 % in p;
//  3. friction: the bonded assembly carries no friction (ContactLaw's friction acts only on unbonded
//     contacts, which this small-strain bonded system does not have), so its sensitivity is 0 by
//     construction; the study says so instead of printing zeros as a result.
// The sets: seed 000 calibrated its normal set on uniaxial and its shear set on shear tests of the
// same mixture; neither is in its text, so vedem takes seed 002's Burgers fit of M-0 at 30 C
// (Table 4) as the shear set and, for an incompressible isotropic material (E* = 3 G*), three times
// its springs and dashpots as the normal set. Every point is the exact steady state with inertia
// (frequency-domain solver). Specimen: a random Laguerre packing of 1000 particles in a 10 mm x
// 10 mm cylinder (specimen/laguerre_packing.hpp). Not a cubic array: under uniaxial load the bonds
// of a simple cubic lattice only stretch (no lateral coupling), so its shear set never works and
// Model I equals Model II identically (measured: ratio 1.000 at every frequency, shear
// sensitivities 0).
//   example_seed000_models [--out DIR]   -> OUT/seed000_models.json, OUT/seed000_models.md
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vedem/experiment/plate_tests.hpp"
#include "vedem/io/atomic_file.hpp"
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

std::vector<Point> sweep(const Specimen& sp, const Burgers& normal, const std::optional<Burgers>& shear, double delta) {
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

}  // namespace

int main(int argc, char** argv) {
  std::string out = "out/seed000_models";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) out = argv[++i];
    else {
      std::cerr << "example_seed000_models: unknown argument '" << a << "' (usage: [--out DIR])\n";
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
    std::cerr << "seed000_models: " << sp.particles.size() << " particles, " << sp.bonds.size() << " bonds\n";
    nlohmann::ordered_json j;
    j["study"] = "seed 000: Model I vs Model II, sensitivity to the 8 Burgers parameters";
    j["specimen"] = {{"kind", "random (Laguerre)"}, {"diameter_m", co.diameter_m}, {"height_m", co.height_m},
                     {"seed", co.seed}, {"particles", sp.particles.size()}, {"bonds", sp.bonds.size()}};
    j["freq_Hz"] = kFreq_Hz;
    const auto m1 = sweep(sp, normal, shear, delta);
    const auto m2 = sweep(sp, normal, std::nullopt, delta);
    std::ostringstream md;
    md << "## Model I (separate normal and shear sets) vs Model II (shear = normal)\n\n"
          "| f (Hz) | |E*| Model I (MPa) | |E*| Model II (MPa) | ratio II/I | phase I (deg) | phase II (deg) | "
          "macro phase, normal set (deg) |\n|---|---|---|---|---|---|---|\n";
    for (std::size_t k = 0; k < kFreq_Hz.size(); ++k) {
      const double w = omega_from_hz(kFreq_Hz[k]);
      md << "| " << kFreq_Hz[k] << " | " << fmt("%.2f", m1[k].E_Pa / 1e6) << " | " << fmt("%.2f", m2[k].E_Pa / 1e6)
         << " | " << fmt("%.3f", m2[k].E_Pa / m1[k].E_Pa) << " | " << fmt("%.2f", m1[k].phase_deg) << " | "
         << fmt("%.2f", m2[k].phase_deg) << " | " << fmt("%.2f", normal.model().phase_deg(w)) << " |\n";
      j["model_I"].push_back({{"freq_Hz", kFreq_Hz[k]}, {"Estar_Pa", m1[k].E_Pa}, {"phase_deg", m1[k].phase_deg}});
      j["model_II"].push_back({{"freq_Hz", kFreq_Hz[k]}, {"Estar_Pa", m2[k].E_Pa}, {"phase_deg", m2[k].phase_deg}});
    }
    // Sensitivity of Model I.
    const char* names[8] = {"normal Em", "normal Cm", "normal E1", "normal C1", "shear Em", "shear Cm", "shear E1", "shear C1"};
    md << "\n## Sensitivity of Model I: d ln|E*| / d ln p (and d phase / d ln p, deg)\n\n| parameter |";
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
    md << "| friction | not modelled: the bonded assembly has no sliding contacts (see the program's header) |\n";
    j["friction"] = "not modelled in the bonded small-strain assembly; no sensitivity is reported";
    std::filesystem::create_directories(out);
    io::write_file_atomic(out + "/seed000_models.json", j.dump(1) + "\n");
    io::write_file_atomic(out + "/seed000_models.md", md.str());
    std::cout << md.str();
  } catch (const std::exception& e) {
    std::cerr << "example_seed000_models: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
