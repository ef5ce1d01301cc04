// vedem::calibrate error measures of a fit, as seed 002 defines them (its eqs 38-39), plus the
// phase error in degrees:
//   err_|G*| = mean_i | |G*|_meas,i - |G*|_fit,i | / |G*|_meas,i * 100          [%]
//   err_phi  = mean_i | phi_meas,i - phi_fit,i | / phi_meas,i * 100              [%]
//   err_phi_deg = mean_i | phi_meas,i - phi_fit,i |                               [deg]
#pragma once

#include <string>

namespace vedem::calibrate {

struct ErrorSummary {
  int n = 0;
  double Gstar_pct = 0.0;      // mean relative error of |G*|
  double phase_pct = 0.0;      // mean relative error of the phase
  double phase_deg = 0.0;      // mean absolute phase error
  double max_Gstar_pct = 0.0;  // largest relative |G*| error
  double max_phase_deg = 0.0;  // largest absolute phase error
  // "|G*| 1.23 % (max 4.5 %), phase 2.1 % / 0.45 deg (max 1.2 deg), n = 217"; `symbol` names the
  // modulus ("|E*|" for axial data).
  std::string text(const char* symbol = "|G*|") const;
};

class ErrorAccumulator {
 public:
  void add(double modulus_meas_Pa, double modulus_fit_Pa, double phase_meas_deg,
           double phase_fit_deg);
  ErrorSummary summary() const;

 private:
  int n_ = 0;
  double sG_ = 0.0, sP_ = 0.0, sD_ = 0.0, mG_ = 0.0, mD_ = 0.0;
};

}  // namespace vedem::calibrate
