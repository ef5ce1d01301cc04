#include "vedem/diagnose/dem/plateau_split.hpp"

#include <complex>

#include "vedem/diagnose/dem/moduli.hpp"
#include "vedem/rheology/gk_from_prony.hpp"
#include "vedem/rheology/prony.hpp"

namespace vedem::diagnose::dem {

PlateauSplit split_plateau(const GKModel& solid, const std::vector<double>& grid_Hz) {
  PlateauSplit s;
  s.G_e_Pa = solid.equilibrium_modulus_Pa();
  const PronySeries prony = to_prony(solid);
  s.liquid = to_gk(PronySeries{0.0, prony.elements});
  calibrate::ErrorAccumulator acc;
  for (double f : grid_Hz) {
    const double w = omega_from_hz(f);
    const std::complex<double> x = solid.modulus(w), y = s.G_e_Pa + s.liquid.modulus(w);
    acc.add(std::abs(x), std::abs(y), arg_deg(x), arg_deg(y));
  }
  s.error = acc.summary();
  return s;
}

}  // namespace vedem::diagnose::dem
