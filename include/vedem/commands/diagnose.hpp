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
// the fitted law in every bond (Model II, the scenario's alpha or 1). A second --dem may give a
// uniaxial (tension-compression) scenario (diagnosis.json "dem_uniaxial", report.md "DEM,
// uniaxial", error_budget_uniaxial.csv): the same steps over the data's axial rows, with the
// model's axial law (c G*, or its separate chain) in place of the shear law. At most one scenario
// per kind; a uniaxial scenario needs axial rows and a dsr one shear rows (vedem::Error naming
// the scenario otherwise). A law with a separate axial chain (normal_shear_mismatch) takes seed
// 000's Model I bonds in both tests (a normal and a tangential law per bond):
//   direct      normal chains from the axial law E*, tangential chains from the shear law G*,
//               each k = X A / L delta with one delta (calibrated as below against the law of the
//               test's rows); the DEM mixes them as the packing does (bond_at in diagnose_run.cpp;
//               exact on a cubic array in uniaxial loading, not in torsion);
//   calibrated  (ModelICalibration, run when it succeeds, the direct run kept as
//               "extended_model_I_direct") bond laws N, T found on the scenario's own specimen so
//               that its quasi-static DEM is the shear law in torsion and the axial law in axial
//               loading: at 4 reduced frequencies per decade over all rows, the complex ratio
//               t / n that gives G*_DEM / E*_DEM = G* / E* (secant iteration, each step one torsion
//               and one axial solve), then n, t scaled to E*, then liquid GK fits (fit_gk) to the n
//               and t found; delta = 1. It fails, with the reason, when no passive bonds (phase
//               0-90 deg) give the ratio: a packing whose shear stiffness owes much to its normal
//               bonds cannot carry a |G*/E*| far below 1/3 (an isotropic material's bound).
// For the baseline law and again for the extended one:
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
// With a solid extended law (no_terminal_flow: no free dashpot, G_e = equilibrium_modulus_Pa)
// also the aggregate-phase DEM (diagnosis.json "dem" "extended_aggregate", DemAggregateRun): the
// plateau carried by an elastic aggregate skeleton instead of by every bond's law.
//   decomposition  G*_ext(w) = G_e + G*_L(w) exactly: the Prony series of the solid law
//                  (rheology/prony.hpp) without G_e is a liquid L (to_gk, gk_from_prony.hpp); its
//                  own error (G_e + L vs the extended law over the data's reduced range, 4 points
//                  per decade) is reported, round-off in practice.
//   specimen       the scenario's, its particles re-drawn into "mastic" and "aggregate"
//                  (assign_phases_random) at the aggregate volume fraction: the option, else the
//                  scenario's [[specimen.phases]] "aggregate" (fraction and seed), else 0.85
//                  (a dense-graded mixture's aggregate volume; see aggregate_choice).
//   bonds          mastic-mastic and mastic-aggregate: L; aggregate-aggregate: L in parallel with
//                  a spring E_a (the mastic film between two stones and their elastic contact;
//                  with_parallel_spring), all with delta = calibrate_delta of L on the specimen.
//                  With E_a -> 0 this is the one-law DEM of L, so the skeleton is the only change.
//   E_a            by linearity: the quasi-static DEM at f_0, low enough that |G*_L| <= 1e-6 G_e,
//                  with E = G_e gives c G_e, so E_a = G_e / c. c must be positive and the same to
//                  1e-3 at f_0 / 100 (a rigid skeleton's plateau); otherwise the skeleton does not
//                  percolate rigidly and the run is not made (done = false, with the reason).
//   interaction    with L0 = extended - G_e in the bonds, the quasi-static two-phase DEM equals
//                  G_e + G*_L0 only at the ends of the spectrum: where the mastic is stiff it holds
//                  the skeleton's non-affine modes, so the skeleton adds more than c E_a. Its size
//                  (two-phase DEM vs the extended law, 4 reduced frequencies per decade over the
//                  data's range) is reported as `interaction`.
//   mastic         then calibrated in the composite, as delta is for one phase: L_k+1 = the liquid
//                  GK fit (calibrate fit_gk) of L_k + G*_ext - G*_DEM,k on that grid, kept while
//                  it lowers the largest |G*_DEM / G*_ext - 1| (at most 6 times); it stops when
//                  the corrected modulus is no longer passive (phase outside (0, 90] deg: no
//                  mastic can undo a skeleton that stiff), and the run then uses the last law.
//   DEM            as for the laws above, read against the extended law (r = G*_DEM / G*_ext).
// The aggregate-phase DEM is run for a dsr scenario only.
// Units: Pa, Hz, rad/s, deg, C.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vedem/diagnose/diagnose.hpp"
#include "vedem/rheology/gk_model.hpp"

namespace vedem {

struct DiagnoseRunOptions {
  std::string data;  // CSV path
  diagnose::DiagnoseOptions diagnose;
  // --dem: scenarios (specimen, plates, test), at most one dsr and one uniaxial; dem_scenario
  // (when not empty) is one more, for callers that give one. None: macro only.
  std::vector<std::string> dem_scenarios;
  std::string dem_scenario;
  int dem_frequencies_per_temperature = 10;  // DEM solves per isotherm (>= 2)
  // Aggregate volume fraction of the aggregate-phase DEM, in (0, 1); empty: the scenario's
  // [[specimen.phases]] "aggregate", else 0.85 (see above).
  std::optional<double> dem_aggregate_fraction;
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

// The aggregate-phase DEM of a solid extended law (see above).
struct DemAggregateRun {
  bool done = false;        // the skeleton percolated and the DEM was run
  bool percolates = false;  // c > 0 and the same at f_0 and f_0 / 100
  std::string reason;       // why not, when !done
  double volume_fraction = 0.0, volume_fraction_achieved = 0.0;
  std::string fraction_source;  // "--dem-aggregate-fraction" | "scenario" | "default"
  unsigned seed = 1;
  int aggregate_particles = 0, skeleton_bonds = 0;
  double skeleton_coordination = 0.0;  // 2 x skeleton bonds / aggregate particles
  double G_e_Pa = 0.0;                 // the extended law's equilibrium modulus (at bT = 1)
  GKModel mastic_law = GKModel::maxwell(1.0, 1.0);    // L (calibrated in the composite when done)
  GKModel skeleton_law = GKModel::maxwell(1.0, 1.0);  // L in parallel with E_a (when done)
  calibrate::ErrorSummary decomposition;              // G_e + L0 vs the extended law
  // Quasi-static two-phase DEM vs the extended law on the calibration grid: with L0 (the
  // skeleton-mastic interaction) and with the calibrated mastic law.
  calibrate::ErrorSummary interaction, mastic_calibration;
  int mastic_iterations = 0;
  std::string mastic_note;
  double calibration_freq_Hz = 0.0;  // f_0 (reduced)
  double c = 0.0, c_check = 0.0;     // at f_0 and f_0 / 100
  double E_a_Pa = 0.0;               // G_e / c
  DemLawRun run;                     // errors against the data and the extended law; delta of L
};

// Model I bonds calibrated on one specimen for a law with a separate axial chain (see above).
struct ModelICalibration {
  bool done = false;
  std::string note;  // how it ended
  int grid_points = 0, solves = 0;
  double wall_s = 0.0;
  GKModel normal = GKModel::maxwell(1.0, 1.0), tangential = GKModel::maxwell(1.0, 1.0);
  calibrate::ErrorSummary normal_fit, tangential_fit;  // GK fits to the bond moduli found
  double alpha_min = 0.0, alpha_max = 0.0;             // |t / n| over the grid
  // The calibrated bonds' quasi-static DEM on the grid: torsion vs the shear law, axial loading vs
  // the axial law.
  calibrate::ErrorSummary shear, axial;
};

struct DemDiagnosis {
  std::string scenario;
  bool axial = false;  // a uniaxial scenario, compared with axial rows (else dsr, shear rows)
  std::string bonds_baseline, bonds_extended;  // Model I or II, in words
  std::size_t particles = 0;
  double alpha = 1.0;
  bool inertia = true;
  DemLawRun baseline, extended;
  DemIntegrationCheck integration;
  std::optional<DemAggregateRun> aggregate;  // with a solid extended law
  // With a separate axial chain: Model I calibrated on the specimen (when done, `extended` is its
  // run and `extended_direct` the direct mapping's).
  std::optional<ModelICalibration> model_I;
  std::optional<DemLawRun> extended_direct;
};

struct DiagnoseRun {
  diagnose::Diagnosis diagnosis;
  std::string data_description;
  std::vector<std::string> files;
  std::string plot_note;
  std::optional<DemDiagnosis> dem;           // with a dsr --dem scenario
  std::optional<DemDiagnosis> dem_uniaxial;  // with a uniaxial --dem scenario
};

DiagnoseRun run_diagnose(const DiagnoseRunOptions& options);

}  // namespace vedem
