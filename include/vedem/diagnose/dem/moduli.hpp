// vedem::diagnose::dem complex moduli: the DEM's answers as complex numbers, so that they can be
// divided by a law's X*(w) and compared with it.
//   arg_deg(z)          = atan2(Im z, Re z) in degrees (the phase angle of a modulus)
//   complex_modulus(fp) = |X*| exp(i phase) of a frequency point [Pa]
// Units: Pa, deg.
#pragma once

#include <cmath>
#include <complex>

#include "vedem/core/constants.hpp"
#include "vedem/experiment/plate_tests.hpp"

namespace vedem::diagnose::dem {

inline double arg_deg(std::complex<double> z) {
  return std::atan2(z.imag(), z.real()) / kRadPerDeg;
}

inline std::complex<double> complex_modulus(const FrequencyPoint& fp) {
  return std::polar(fp.modulus_Pa, fp.phase_deg * kRadPerDeg);
}

}  // namespace vedem::diagnose::dem
