// vedem::calibrate::fit_material: from measured frequency sweeps of one material to a fitted GK
// (or Burgers) law with its shift functions, the errors and every report behind them; and
// write_fit_outputs, the files `vedem fit` leaves behind. SI units: Pa, Pa s, rad/s, Hz, C.
// Steps: select material and replicates -> replicate analysis (scatter = noise estimate, and
// disagreeing replicates, scaled onto the reference or excluded, never averaged) -> master curve
// (model-free free shifts, optional vertical shifts) -> WLF and Arrhenius fitted to the free shifts
// -> van Gurp-Palmen check -> model fit on the reduced data (GK N chosen by BIC, or as asked) ->
// seed 002 errors per temperature and overall against the data at their own temperatures:
//   G*_pred(T, w) = bT(T) G*_model(aT(T) w)
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "vedem/calibrate/dataset.hpp"
#include "vedem/calibrate/fit_errors.hpp"
#include "vedem/calibrate/fit_model.hpp"
#include "vedem/calibrate/isotherm_grouping.hpp"
#include "vedem/calibrate/master_curve.hpp"
#include "vedem/calibrate/replicates.hpp"
#include "vedem/calibrate/shift_fit.hpp"
#include "vedem/calibrate/van_gurp_palmen.hpp"
#include "vedem/io/material_file.hpp"
#include "vedem/io/vertical_shift.hpp"

namespace vedem::calibrate {

struct FitOptions {
  std::string material;        // "" = the file's only material
  std::string model = "auto";  // "burgers" | "gk:N" (N Kelvin elements on the grid) | "gk" | "auto"
                               // ("gk" and "auto": N chosen by BIC, N = 1 being Burgers)
  std::optional<double> Tref_C;   // default: the middle measured temperature
  std::string shift = "free";     // "free" | "wlf" | "arrhenius" | "none" (single temperature)
  bool vertical = false;          // vertical shift factors (off by default)
  std::string objective = "log";  // "log" | "seed002" (eq 35)
  std::vector<int> replicates;    // the replicates to fit (empty: all)
  std::string replicate_policy = "scale";  // disagreeing replicates: "scale" | "exclude"
  std::string modulus;                     // "" (whatever the rows hold) | "shear" | "axial"
  int N_max = 0;                           // largest grid size tried by auto (0: automatic)
  // Refine the free shifts (and vertical shifts) jointly with the chosen model, minimising the
  // same objective (fit_model.hpp, refine_with_shifts). Off by default: the shifts then stay
  // model-free, and along a phase plateau a joint fit trades horizontal for vertical shift freely.
  bool refine_shifts = false;
  // TTS is acceptable when adjacent isotherms disagree in phase at equal |G*| by at most this
  // (rms, deg): the same practical bound as for replicates (ReplicateOptions::phase_tolerance_deg),
  // of the order of the repeatability of DSR phase angles.
  double vgp_tolerance_deg = 1.0;
  // Points whose temperatures differ by less than this form one isotherm, labelled by its mean
  // temperature (calibrate/isotherm_grouping.hpp: a chain of neighbours, refused when it spans
  // more than 2x the tolerance). Each point keeps its own T_C: WLF and Arrhenius shifts are
  // evaluated there; free (table) shifts and vertical shifts are one per isotherm. 0: every
  // distinct temperature is its own isotherm.
  double temp_tolerance_C = 1.0;
  ReplicateOptions replicate_options;
  MasterCurveOptions master_options;  // Tref_C and vertical are taken from the fields above
  ModelFitOptions model_options;      // objective is taken from the field above

  void validate() const;  // throws vedem::Error naming the field, its value and the rule
};

struct TemperatureErrors {
  double T_C = 0.0, log10_aT = 0.0, log10_bT = 0.0;
  ErrorSummary errors;
};

struct FitPoint {
  double T_C = 0.0;      // as measured
  double T_iso_C = 0.0;  // the label of its isotherm (the mean temperature of the isotherm)
  int rep = 1;
  std::size_t line = 0;  // in the data file
  double omega_rad_s = 0.0, aT = 1.0, bT = 1.0;
  double modulus_Pa = 0.0;  // as fitted (after any replicate scaling; see note)
  double phase_deg = 0.0;
  double modulus_fit_Pa = 0.0, phase_fit_deg = 0.0;
  bool used = true;
  std::string note;  // why a point was scaled or left out
};

struct ReplicateHandling {
  int rep = 0;
  double T_C = 0.0;
  double factor = 1.0;  // rep / reference
  std::string action;   // "scaled" | "excluded"
  std::string reason;
};

struct FitTimings {
  double replicates_s = 0, master_curve_s = 0, model_fit_s = 0, total_s = 0;
};

struct FitResult {
  std::string material, source, modulus;  // modulus: "shear" | "axial"
  FitOptions options;
  GKModel model = GKModel::maxwell(1.0, 1.0);
  ShiftFunction shift = ShiftFunction::none(0.0);
  std::optional<io::VerticalShift> vertical;
  std::optional<MasterCurve> master;  // absent for shift "none"
  std::optional<ShiftFit> wlf, arrhenius;
  std::string wlf_error, arrhenius_error;  // why a fit is absent
  std::optional<VgpCheck> vgp;
  ReplicateReport replicates;
  std::vector<ReplicateHandling> replicate_handling;
  IsothermGrouping isotherms;  // the fitted rows' temperatures grouped into isotherms
  // Set when the isotherms barely overlap (a pairwise match at the overlap limit, as for mixtures
  // tested 15-20 C apart over 2-3 decades): the shifts were then fitted jointly with the model
  // (refine_with_shifts) instead of by the pairwise overlap; says why.
  std::string joint_shift_reason;
  std::string model_choice;  // e.g. "gk N = 9 (auto, BIC)"
  SelectionReport selection;
  // With refine_shifts and N chosen by BIC: the same criterion evaluated on the joint fits (each
  // grid size fitted and then refined together with the shifts), scanned from the size chosen on
  // the model-free master curve up and down until 3 sizes fail to improve it. Empty otherwise.
  SelectionReport joint_selection;
  ModelFit fit;
  ErrorSummary overall;
  std::vector<TemperatureErrors> per_temperature;
  std::vector<FitPoint> points;
  std::vector<std::string> notes;
  FitTimings timings;

  std::string summary() const;         // human-readable report, a dozen lines
  const char* modulus_symbol() const;  // "|E*|" for axial data, "|G*|" for shear
};

FitResult fit_material(const Dataset& data, const FitOptions& options);

// The material file of a fit (model, shift, vertical shift, provenance with the overall errors).
io::MaterialFile to_material_file(const FitResult& result);

// Writes dir/material.toml, dir/fit.json and dir/fit_points.csv atomically (dir is created).
void write_fit_outputs(const FitResult& result, const std::string& dir);

}  // namespace vedem::calibrate
