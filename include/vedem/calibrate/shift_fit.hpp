// vedem::calibrate shift-function fits: WLF and Arrhenius fitted by least squares in log10 aT to
// free (model-free) shift factors, with the reference temperature held fixed.
//   WLF        log10 aT = -C1 (T - Tref) / (C2 + T - Tref)        C1 [-], C2 [C]; C2 + Tmin - Tref
//   > 0 Arrhenius  log10 aT = Ea / (R ln 10) (1/T - 1/Tref)           Ea [J/mol], T in K
// WLF is linear in C1 for a given C2: C1 has a closed form and C2 is found by a scan in
// ln(C2 - C2_min) followed by golden section (core/golden_section.hpp, 80 iterations on the
// bracketing scan step). Arrhenius is linear in Ea.
#pragma once

#include <string>
#include <vector>

#include "vedem/rheology/shift.hpp"

namespace vedem::calibrate {

struct ShiftFit {
  ShiftFunction function = ShiftFunction::none(0.0);
  std::vector<double> T_C, log10_aT_free, log10_aT_fit, residual;  // residual = fit - free
  double rms_residual = 0.0, max_abs_residual = 0.0;               // decades
  std::string text() const;  // "WLF C1 = 12.3, C2 = 145 C (Tref 46 C): rms residual 0.05 decades"
};

// Throws vedem::Error for fewer than 2 temperatures, mismatched sizes, or shifts that do not fall
// with temperature (no positive C1, C2 or Ea fits them).
ShiftFit fit_wlf(const std::vector<double>& T_C, const std::vector<double>& log10_aT,
                 double Tref_C);
ShiftFit fit_arrhenius(const std::vector<double>& T_C, const std::vector<double>& log10_aT,
                       double Tref_C);

}  // namespace vedem::calibrate
