// vedem::calibrate seed 002 comparison: the GK master curves of seed 002 (Tables 2 and 3, converted
// from kPa and kPa s to Pa and Pa s) treated as measured data over each master curve's frequency
// range (30 C: 1e-5 to 178.2 Hz; 50 C: 4e-4 to 7962.1 Hz; 10 points per decade), fitted with
// vedem's GK (N by BIC) and Burgers, and set beside seed 002 Table 6. Errors are the seed 002 ones
// (mean relative error of |G*| and of phase, %), over the whole range and over f > 2 Hz, the
// frequencies Table 6 covers. Table 6 itself compares DEM simulations with laboratory data, so it
// bounds what a DEM built on a fitted law can reach, not the fit alone; the seed's own Burgers
// (Table 4) against its GK curve is given as the fit-level counterpart of Table 6's Burgers
// columns.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "vedem/calibrate/dataset.hpp"
#include "vedem/calibrate/fit_errors.hpp"
#include "vedem/rheology/gk_model.hpp"

namespace vedem::calibrate {

struct Seed002Case {
  std::string mastic;  // "M-0" ... "M-20"
  double Tref_C = 0.0;
  GKModel gk = GKModel::maxwell(1.0, 1.0);  // Tables 2-3, SI
  std::optional<GKModel> burgers;           // Table 4, SI (absent where the source is unreadable)
  double f_lo_Hz = 0.0, f_hi_Hz = 0.0;      // the master curve's range
};

// The seed's GK master curve of case c as measured data at its Tref: 10 points per decade over
// [f_lo_Hz, f_hi_Hz], both ends included (line = index + 1).
std::vector<Measurement> seed002_curve_points(const Seed002Case& c);

// Reads data/seed002_gk_params.csv and data/seed002_burgers_params.csv under data_dir.
std::vector<Seed002Case> read_seed002_cases(const std::string& data_dir);

struct Seed002Row {
  std::string mastic;
  double Tref_C = 0.0;
  int gk_N = 0;                                        // elements of vedem's GK fit
  ErrorSummary gk_all, gk_above_2Hz;                   // vedem GK vs the seed GK curve
  ErrorSummary burgers_all, burgers_above_2Hz;         // vedem Burgers vs the seed GK curve
  std::optional<ErrorSummary> seed_burgers_above_2Hz;  // seed Table 4 Burgers vs the seed GK curve
  // Seed 002 Table 6 (DEM vs laboratory, f > 2 Hz), %:
  std::optional<double> t6_gk_Gstar, t6_gk_phase, t6_burgers_Gstar, t6_burgers_phase;
  double seconds = 0.0;  // both fits
};

// objective: "log" | "seed002".
std::vector<Seed002Row> seed002_comparison(const std::string& data_dir,
                                           const std::string& objective = "log");
std::string format_seed002_table(const std::vector<Seed002Row>& rows);

}  // namespace vedem::calibrate
