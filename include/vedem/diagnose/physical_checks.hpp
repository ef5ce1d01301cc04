// vedem::diagnose physical checks that need no model, on each frequency sweep (one modulus kind,
// one temperature, replicates averaged at equal frequency):
//   storage:      G' = |G*| cos(phi) must not fall with frequency for a passive material. Local
//   slope
//                 s = d ln G' / d ln w by least squares over `storage_window` adjacent points (3:
//                 an inertial fall starts at the very top of a sweep), its standard error from the
//                 noise of ln G' (sigma_lnG^2 + tan^2(phi) sigma_phi^2); a fall is s < -z_crit se.
//                 The signature of uncorrected inertia (G' - K w^2) at the top of the softest
//                 sweeps.
//   Booij-Thoone: phi ~ 90 deg * d log|G*| / d log w (first-order Kramers-Kronig); the local slope
//                 over `window` points gives phi_BT; reported as the rms and largest phi - phi_BT
//                 per sweep (a broad, smooth spectrum keeps it to a few degrees).
//   van Gurp-Palmen: phase against log10|G*| of adjacent isotherms (calibrate/van_gurp_palmen.hpp),
//                 judged against the noise of two interpolated curves: the rms difference of two
//                 noisy curves over m_o independent points has the z_crit upper bound
//                 sqrt(2) sigma_eff sqrt(1 + z_crit sqrt(2/m_o)), m_o = half the shorter isotherm,
//                 sigma_eff^2 = (sigma_phi^2 + (dphi/dlog10|G*| sigma_log10G)^2)/m + (interpolation
//                 error ~ second difference / 8)^2 for m replicates averaged; at least
//                 min_vgp_tolerance_deg.
//   plateau:      on the warmest sweep (the lowest reduced frequencies) the phase against log10 w
//   over
//                 its lower half; a liquid approaches 90 deg there (slope <= 0), an elastic network
//                 makes the phase fall toward low frequency (slope > z_crit se).
//   shear/axial:  with both kinds at equal T and w, ln(|E*|/|G*|) and phi_E - phi_G against log10
//   w:
//                 a ratio or phase difference that moves with frequency (slope beyond z_crit se).
#pragma once

#include <string>
#include <vector>

#include "vedem/calibrate/van_gurp_palmen.hpp"
#include "vedem/diagnose/extended_model.hpp"

namespace vedem::diagnose {

struct PhysicalCheckOptions {
  int window = 5;          // Booij-Thoone slopes
  int storage_window = 3;  // G' slopes
  double z_critical = 3.0;
  double min_vgp_tolerance_deg = 0.1;
  void validate() const;
};

struct StorageFall {
  double T_C = 0.0, f_lo_Hz = 0.0, f_hi_Hz = 0.0;
  double slope = 0.0, z = 0.0;  // most negative d ln G'/d ln w and its z in the segment
};

struct BooijThoone {
  double T_C = 0.0, rms_deg = 0.0, max_deg = 0.0;
};

struct PhysicalChecks {
  std::vector<StorageFall> storage_falls;  // empty: G' never falls beyond noise
  bool storage_ok = true;
  std::vector<BooijThoone> booij_thoone;
  double booij_thoone_rms_deg = 0.0;
  std::optional<calibrate::VgpCheck> vgp;  // two or more isotherms
  bool vgp_ok = true;
  double plateau_slope_deg_per_decade = 0.0, plateau_z = 0.0, plateau_T_C = 0.0;
  bool plateau = false;
  bool has_shear_and_axial = false;
  int shear_axial_matched = 0;
  double ratio_slope_per_decade = 0.0, ratio_z = 0.0, phase_diff_slope_deg = 0.0,
         phase_diff_z = 0.0;
  double ratio_mean = 0.0, phase_diff_mean_deg = 0.0;
  bool shear_axial_vary = false;
  int inertia_flagged_points = 0;  // phase > 90 deg in the data file
  std::vector<std::string> lines;  // one per check, words
};

// The van Gurp-Palmen check of the shear isotherms after vertical shifts (log10_bT per temperature
// T_C), at the tolerance of `checks` (the data's |G*| divided by bT).
calibrate::VgpCheck vgp_after_vertical(const std::vector<DataPoint>& points,
                                       const std::vector<double>& T_C,
                                       const std::vector<double>& log10_bT, double tolerance_deg);

PhysicalChecks physical_checks(const std::vector<DataPoint>& points, const NoiseModel& noise,
                               int replicates, int inertia_flagged_points,
                               const PhysicalCheckOptions& options = {});

}  // namespace vedem::diagnose
