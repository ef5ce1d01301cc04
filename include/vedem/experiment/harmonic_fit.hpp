// vedem::fit_harmonic: least-squares reading of a steady cycle.
//   x(t) ~ a + b t + c sin(w t) + d cos(w t) = a + b t + A sin(w t + phi)
// with A = sqrt(c^2 + d^2), phi = atan2(d, c) [rad]. The offset and drift absorb slow transients
// (long relaxation times, free-dashpot creep). Units follow the signal.
#pragma once

#include <vector>

namespace vedem {

struct HarmonicFit {
  double offset = 0.0, drift = 0.0;  // a, b
  double sin_coef = 0.0, cos_coef = 0.0;
  double amplitude = 0.0;
  double phase_rad = 0.0;
  double residual_rms = 0.0;
};

// Throws vedem::Error with fewer than 5 samples or sizes that differ.
HarmonicFit fit_harmonic(const std::vector<double>& t_s, const std::vector<double>& x,
                         double omega_rad_s);

}  // namespace vedem
