// The outputs of `vedem simulate` (commands/simulate.hpp) from plain results: results.csv,
// ensemble.csv and summary.json's "ensemble", the mscr tables, particles.vtk, contacts.vtk, the
// results plot, the batch summary.json and the item files. The writers format; what they write is
// computed by the study (study.hpp). Internal to the simulate command.
#pragma once

#include <array>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "vedem/run/plot.hpp"
#include "vedem/specimen/specimen.hpp"

namespace vedem::simulate_command {

enum class TableKind { dynamic, creep, relaxation };

// One result of a dsr / uniaxial point (modulus |G*| or |E*| [Pa], phases [deg]).
struct DynamicEntry {
  double freq_Hz = 0, modulus_Pa = 0, phase_deg = 0, macro_modulus_Pa = 0, macro_phase_deg = 0;
  double ratio_to_macro = 0, phase_minus_macro_deg = 0;
  std::string integrator;
  long steps = 0;
  double wall_s = 0;
  bool steady = true;
};

// One output time of a creep (J [1/Pa]) or relaxation (G [Pa]) run.
struct HistoryEntry {
  double t_s = 0, value = 0, macro_value = 0, ratio_to_macro = 0, strain = 0, stress_Pa = 0;
};

// One line of results.csv.
struct ResultRow {
  unsigned seed = 0;     // written with ResultsTable::seed_column
  double temp_C = 0;     // written with ResultsTable::temp_column
  DynamicEntry point;    // TableKind::dynamic
  HistoryEntry history;  // creep / relaxation
};

struct ResultsTable {
  TableKind kind = TableKind::dynamic;
  std::string modulus_key = "Gstar_Pa";  // "Gstar_Pa" or "Estar_Pa" (dynamic)
  bool seed_column = false, temp_column = false;
  std::vector<ResultRow> rows;
};

// An mscr run's tables (one item per temperature): per stress (results.csv), per cycle
// (mscr_cycles.csv) and the strain-time curve (mscr_curve.csv), the DEM beside the macroscopic
// law's response to the same ramped load ("macro": mscr_ramped_prediction). R [-], Jnr [1/kPa],
// strains [-], stresses [Pa], times [s].
struct MscrStressRow {
  double stress_Pa = 0, R_fraction = 0, Jnr_1_kPa = 0;
  double macro_R_fraction = 0, macro_Jnr_1_kPa = 0, Jnr_ratio_to_macro = 0;
};
struct MscrCycleRow {
  int cycle = 0;  // 1-based over all cycles, conditioning included
  double stress_Pa = 0;
  bool conditioning = false;
  double e0 = 0, ec = 0, er = 0, R_fraction = 0, Jnr_1_kPa = 0;
  double macro_e0 = 0, macro_ec = 0, macro_er = 0;
};
struct MscrCurveRow {
  double t_s = 0, strain = 0, stress_Pa = 0, macro_strain = 0;
};
struct MscrItemTables {
  double temp_C = 0;  // written with MscrTables::temp_column
  std::vector<MscrStressRow> stresses;
  std::vector<MscrCycleRow> cycles;
  std::vector<MscrCurveRow> curve;
};
struct MscrTables {
  bool temp_column = false;
  std::vector<MscrItemTables> items;
};
std::string mscr_results_csv(const MscrTables& t);  // results.csv of an mscr run
std::string mscr_cycles_csv(const MscrTables& t);
std::string mscr_curve_csv(const MscrTables& t);
// results.png of an mscr run: strain against time, DEM and macroscopic law, from mscr_curve.csv
// (one series per temperature with several), on a linear and a logarithmic strain axis.
PlotOutcome draw_mscr_plot(const std::string& dir, const std::vector<double>& temperatures_C,
                           const std::string& title);

// mean, standard deviation (n - 1 denominator; 0 for one), min, max.
struct Spread {
  double mean = 0, std = 0, min = 0, max = 0;
};

// One frequency (or output time) of one temperature over the specimens that finished it.
struct EnsembleRow {
  std::optional<double> temp_C;  // with several temperatures
  double x = 0;                  // freq_Hz (dynamic) or t_s
  std::vector<unsigned> seeds;   // the specimens
  Spread value;                  // |G*| (|E*|), or J / G
  Spread phase_deg;              // dynamic
  Spread delta_for_macro;        // dynamic with delta_scales
};

struct EnsembleTable {
  bool dynamic = true, temp_column = false, delta_scales = false;
  std::string value_key;  // "Gstar_Pa", "Estar_Pa", "J_1_Pa" or "G_Pa"
  double delta = 1.0;
  std::vector<EnsembleRow> rows;
};

std::string results_csv(const ResultsTable& table);
std::string ensemble_csv(const EnsembleTable& table);
nlohmann::json ensemble_json(const EnsembleTable& table);  // summary.json "ensemble"

// particles.vtk: every particle's phase, radius, displacement [m] and average stress [Pa]
// ({xx, yy, zz, xy, xz, yz}, written as a symmetric 3x3).
struct ParticleView {
  const Specimen* specimen = nullptr;
  std::vector<std::array<double, 3>> displacement_m;
  std::vector<std::array<double, 6>> stress_Pa;
  std::string title;
};
std::string particles_vtk(const ParticleView& view);

// contacts.vtk: every contact a line from particle i to particle j, or to its contact point for a
// wall contact; cell data wall (0/1), normal force [N] and force in the global frame [N].
struct ContactView {
  const Specimen* specimen = nullptr;
  std::vector<std::array<double, 3>> wall_points_m;        // the wall contacts' points, in order
  std::vector<std::pair<std::size_t, std::size_t>> lines;  // point indices
  std::vector<int> wall;
  std::vector<double> normal_force_N;
  std::vector<std::array<double, 3>> force_N;
  std::string title;
};
std::string contacts_vtk(const ContactView& view);

// The results plot (results.png) of results.csv: DEM vs macro law.
struct ResultsPlot {
  TableKind kind = TableKind::dynamic;
  bool axial = false;                  // |E*| instead of |G*|
  int lead_columns = 0;                // seed and temperature columns before the table's own
  std::vector<double> temperatures_C;  // with a temperature column: one series per temperature
  std::string title;                   // dynamic: the multiplot title
};
PlotOutcome draw_results_plot(const std::string& dir, const ResultsPlot& plot);

// The batch's DIR/summary.json: one entry per scenario and the totals.
struct BatchScenario {
  std::string scenario, name, out_dir, summary;
  nlohmann::json status, test, item_inputs, failed_items;
  std::size_t items = 0, finished = 0;
};
struct BatchSummary {
  std::string status;
  std::vector<BatchScenario> scenarios;
  std::size_t items = 0, finished = 0, failed = 0;
  int ranks = 1, threads = 1;
  bool mpi_built = false, resumed = false;
  double wall_s = 0;
};
// Writes it atomically and returns it.
nlohmann::json write_batch_summary(const std::string& path, const BatchSummary& batch);

// A finished item's file (DIR/items/<id>.json) and any other JSON file, atomically.
void write_json_file(const std::string& path, const nlohmann::json& j);

}  // namespace vedem::simulate_command
