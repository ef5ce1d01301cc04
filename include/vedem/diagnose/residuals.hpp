// vedem::diagnose residual analysis: the size and the structure of a fit's misfit, judged against
// the noise. Per point (extended_model.hpp): d_G = ln|X*_pred / X*_meas|, d_phi [rad], and the
// standardised z_G = d_G / sigma_lnG, z_phi = d_phi / sigma_phi.
//   size:       chi2_c = sum z_c^2 against its expectation n - k/2 per component c; the misfit is
//               beyond the noise when chi2_c exceeds it by more than z_crit standard deviations,
//               sqrt(2 (n - k/2) + 2 (n - k/2)^2 / dof_noise) (the chi2 spread plus that of a noise
//               estimated with dof_noise degrees of freedom).
//   structure:  Wald-Wolfowitz runs of one sign along frequency within each sweep (one replicate at
//               one temperature), summed over the sweeps: with independent noise the count of runs
//               has mean sum (1 + 2 n+ n- / n) and variance sum 2 n+ n- (2 n+ n- - n) / (n^2
//               (n-1)); too few runs (z < -z_crit) is misfit that follows frequency. A residual
//               within z_crit resolution floors of zero (NoiseModel::resolution_*) has no sign
//               and is left out of the runs (exact data: roundoff signs are not structure).
//   where:      mean residual in bands of reduced frequency (whole decades of aT f, merged to at
//               least min_band_points) and per temperature, significant when |mean z| sqrt(n_b) >
//               z_crit.
#pragma once

#include <string>
#include <vector>

#include "vedem/diagnose/extended_model.hpp"

namespace vedem::diagnose {

struct ResidualOptions {
  double z_critical = 3.0;
  int min_band_points = 6;
  void validate() const;
};

struct PointResidual {
  double T_C = 0.0;
  int rep = 1;
  std::size_t line = 0;
  calibrate::ModulusKind kind = calibrate::ModulusKind::shear;
  double freq_Hz = 0.0, reduced_freq_Hz = 0.0;
  double modulus_Pa = 0.0, modulus_fit_Pa = 0.0, phase_deg = 0.0, phase_fit_deg = 0.0;
  double d_lnG = 0.0, d_phase_deg = 0.0, z_G = 0.0, z_phase = 0.0;
};

struct Band {
  std::string axis;           // "reduced_freq_Hz" | "T_C"
  double lo = 0.0, hi = 0.0;  // reduced frequency range [Hz] or the temperature (lo = hi) [C]
  int n = 0;
  double mean_dG_pct = 0.0;         // 100 (exp(mean d_G) - 1): model over data, %
  double mean_dphase_deg = 0.0;     // model minus data
  double z_G = 0.0, z_phase = 0.0;  // mean z times sqrt(n)
  bool significant = false;
};

struct ResidualAnalysis {
  std::vector<PointResidual> points;
  int n = 0, k = 0;
  double chi2_G = 0.0, chi2_phase = 0.0, expected = 0.0, allowance = 0.0;  // per component
  double runs_z_G = 0.0, runs_z_phase = 0.0;
  bool size_beyond_noise = false, structured = false;
  bool within_noise = true;  // neither
  std::vector<Band> frequency_bands, temperature_bands;
  std::string symbol = "|G*|";  // of the modulus: "|E*|" for axial rows only
  std::string text;             // two or three lines
  // The significant bands as {"reduced_freq_Hz": [[lo, hi], ...], "T_C": [...]} text.
  std::string where() const;
};

ResidualAnalysis analyse_residuals(const std::vector<DataPoint>& points, const ExtendedModel& model,
                                   const NoiseModel& noise, const ResidualOptions& options = {});

}  // namespace vedem::diagnose
