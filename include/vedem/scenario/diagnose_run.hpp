// vedem::run_diagnose: what `vedem diagnose` does. Reads the measured data (DESIGN.md section 4
// CSV), runs the discrepancy analysis of diagnose/diagnose.hpp with the named baseline law and
// writes, in the output directory, only after the analysis has succeeded and each atomically:
//   diagnosis.json          the contract of DESIGN.md section 4: baseline {model, errors}, causes
//                           (ranked; the first is the named cause) with evidence, where and score
//                           (BIC gain), extended {model, errors}, gain (errors before/after per the
//                           seed 002 definitions and in degrees, BIC and chi2 before/after); plus
//                           the noise, the model-free checks, every step's hypotheses, errors per
//                           temperature, the inputs and the files written
//   report.md               a short report in words
//   points.csv              every point: measured, baseline and extended predictions, residuals
//   curves.csv              both laws' master curves at Tref (shear) on a fine grid
//   extended_material.toml  the extended law as a material file, when it has one (a shear GK law
//                           with its shift table; vertical shifts included)
//   *.png                   data vs baseline vs extended in |G*|, phase and Black space; residuals
//                           by reduced frequency and by temperature (gnuplot); with --dem also
//                           diagnose_error_budget.png (the budget below as bars, log scale)
//   error_budget.csv        with --dem: the budget, one row per part (|G*| %, phase deg)
// With --dem SCENARIO.toml (diagnosis.json "dem", report.md "DEM" section): the scenario's
// specimen, plates and DSR test (its [material] is not read: the law is the diagnosis'), with
// the fitted law in every bond (Model II, the scenario's alpha or 1). For the baseline law and
// again for the extended one:
//   delta   calibrate_delta at Tref, one quasi-static frequency-domain solve at the geometric mean
//           of the data's reduced frequency range;
//   DEM     per measured temperature T the bond law at T, bT G*_ref(aT w) (the law's own fitted
//           shifts), solved in the frequency domain with inertia (the scenario's [integrator]
//           inertia) at up to dem_frequencies_per_temperature log-spaced PHYSICAL frequencies of
//           that isotherm's shear points (inertia acts at the physical frequency), every point
//           then read through r = G*_DEM / G*_law interpolated in log f (ln|r| and arg r linear);
//           a point's DEM prediction is the law's prediction with its law part multiplied by r
//           (instrument inertia K and replicate factors kept as fitted).
//   budget  seed 002 errors (mean relative |G*| %, phase %, phase deg) over the same shear points:
//           model_form = law vs data; dem_homogenisation = DEM vs law; integration = the
//           scenario's time-domain integrator (cvode | explicit) vs the exact frequency-domain
//           answer at the lowest and highest physical frequency of the Tref isotherm (0 for
//           kind = "frequency", which is exact); signal_reading = the change between the last two
//           single cycles of those time-domain runs (the harmonic-fit floor), not measured for
//           kind = "frequency"; total = DEM vs data.
// Only DSR (torsion) scenarios and shear rows: axial rows are left out of the DEM comparison.
// Units: Pa, Hz, rad/s, deg, C.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vedem/diagnose/diagnose.hpp"

namespace vedem {

struct DiagnoseRunOptions {
  std::string data;  // CSV path
  diagnose::DiagnoseOptions diagnose;
  std::string dem_scenario;  // --dem: a DSR scenario (specimen, plates, test); empty: macro only
  int dem_frequencies_per_temperature = 10;  // DEM solves per isotherm (>= 2)
  std::string out_dir;
  bool plots = true;
  std::function<void(const std::string&)> progress;  // may be empty
};

// The DEM of one law (baseline or extended) over the data's shear points.
struct DemLawRun {
  std::string law;  // ExtendedModel::describe()
  double delta = 0.0, delta_spread = 0.0;
  int solves = 0;
  double wall_s = 0.0;
  calibrate::ErrorSummary model_form;   // law vs data
  calibrate::ErrorSummary dem_vs_law;   // DEM homogenisation
  calibrate::ErrorSummary dem_vs_data;  // total
  struct PerT {
    double T_C = 0.0;
    calibrate::ErrorSummary law_vs_data, dem_vs_data, dem_vs_law;
  };
  std::vector<PerT> per_temperature;
};

// Time-domain integration and signal reading, measured on the baseline's Tref isotherm.
struct DemIntegrationCheck {
  bool measured = false;
  std::string integrator, reason;
  std::vector<double> freq_Hz;
  calibrate::ErrorSummary error;            // time domain vs frequency-domain exact
  double max_cycle_amplitude_change = 0.0;  // relative, last two single cycles
  double max_cycle_phase_change_deg = 0.0;
  double wall_s = 0.0;
};

struct DemDiagnosis {
  std::string scenario;
  std::size_t particles = 0;
  double alpha = 1.0;
  bool inertia = true;
  DemLawRun baseline, extended;
  DemIntegrationCheck integration;
};

struct DiagnoseRun {
  diagnose::Diagnosis diagnosis;
  std::string data_description;
  std::vector<std::string> files;
  std::string plot_note;
  std::optional<DemDiagnosis> dem;  // with --dem
};

DiagnoseRun run_diagnose(const DiagnoseRunOptions& options);

}  // namespace vedem
