// vedem::Scenario: the scenario file (TOML) that `vedem specimen` and `vedem simulate` read
// (docs/DESIGN.md section 4), as a plain struct with the defaults filled in. SI units throughout
// (m, kg/m^3, Pa, Pa s, s, Hz, degrees C).
//
//   [specimen]  kind = "cubic" | "random"; diameter_m, height_m, density_kg_m3 (both kinds);
//               cubic: radius_m, area = "circle" | "square", mass_basis = "sphere" | "cell";
//               random: particles, diameter_min_m, diameter_max_m (or radius_min_m, radius_max_m),
//               seed, packing_fraction, max_overlap_fraction, expansion_stages,
//               max_relaxation_iterations, max_placement_attempts (the packing's caps);
//               seeds = [s1, s2, ...] (instead of seed): an ensemble, the same test on one random
//               specimen per packing seed (the phases keep their own seed);
//               file = a specimen file written by `vedem specimen` (then it is read, not built;
//               the other keys are checked and echoed only);
//               [[specimen.phases]] name, volume_fraction, seed: particles given to phases other
//               than the matrix phase "mastic" (phase 0), which keeps the rest (one seed for all).
//   [material]  file (relative to the scenario's directory), delta, alpha (default: the material
//               file's [dem] values, else 1), tangential_file (Model I; then no alpha),
//               [[material.pairs]] phase_a, phase_b, file, delta, alpha, tangential_file: the law
//               of one phase pair (every pair not listed carries the [material] law);
//               friction_mu (Coulomb coefficient >= 0 of the bonds' tangential force; absent: no
//               friction) and slip_time_s (> 0; eta_slip = k_m,t x slip_time_s, the regularised
//               slip in cvode and explicit alike; absent: 1e-6 s in cvode, the rate-independent
//               return mapping in explicit) in either table, each its own (a pair does not inherit
//               them). Friction makes the system nonlinear: it needs a time-domain integrator
//               (cvode with linear_solver = "klu", or explicit) and, for dsr/uniaxial, [output] vtk
//               = false.
//               memory_strain (gamma_c > 0, in either table, each its own): the flow-memory
//               extension of the bonds' law (rheology/flow_memory_law.hpp, e.g. the constant of
//               data/mscr_constants.toml). Nonlinear like friction: cvode with linear_solver =
//               "klu" or explicit (mass_scale = "auto" is chosen on the bonds' linear law); for
//               dsr/uniaxial [output] vtk = false.
//   [test]      kind = "dsr" | "uniaxial" | "creep" | "relaxation" | "mscr"; temp_C, or
//               temperatures_C = [T1, T2, ...] (distinct; one set of work items per temperature;
//               not both);
//               dsr/uniaxial: freq_Hz (array), strain, cycles, ramp_cycles, samples_per_cycle;
//               creep: stress_Pa, duration_s, output_times_s, mode; relaxation: strain,
//               duration_s, output_times_s, mode (mode = "torsion" | "axial");
//               mscr (multiple stress creep and recovery, experiment/mscr_test.hpp): stresses_Pa
//               (distinct, default [100, 3200]), cycles (per stress, default 10), creep_s (1),
//               recovery_s (9), conditioning_cycles (0), ramp_s (1e-3, below creep_s and
//               recovery_s), samples_per_phase (16: curve samples per creep and per recovery
//               phase), mode (torsion only: T 350 is a shear test); no ensemble (seeds) yet.
//   [plates]    contact = "rigid" | "elastic"; elastic: wall_E_Pa, wall_delta, wall_alpha.
//   [integrator] kind = "cvode" | "explicit" | "frequency"; inertia, mass_scale (all kinds);
//               cvode: rtol, linear_solver = "klu" | "condensed" | "direct" | "amg" (direct
//               names condensed; amg solves its particle system iteratively), max_order;
//               explicit: safety.
//               rtol = "auto" (cvode) and mass_scale = "auto" (explicit) are chosen for the target
//               accuracy_deg (dsr, uniaxial; default 0.05) and accuracy_rel (optional; creep,
//               relaxation and mscr: default 1e-3), keys allowed only with an "auto" value.
//               mscr runs with cvode or explicit only (a time-domain test).
//   [output]    vtk, plots (booleans).
//   [run]       checkpoint_every_s: simulated time [s] between checkpoints of each time-domain
//               run (cvode/explicit dsr/uniaxial points, creep, relaxation); 0 (default): none.
// Every value is checked; unknown tables, unknown keys and keys the chosen kind does not use are
// errors. Messages read "<file>:<line>: [table] key = value must be <rule>".
//
// To add a key: a field with its default here, a line in the table's reader in scenario.cpp
// (its allowed-key list and its check), a line in scenario_to_json, and a test.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vedem/experiment/accuracy_target.hpp"
#include "vedem/io/material_file.hpp"
#include "vedem/rheology/mscr.hpp"
#include "vedem/specimen/cubic_array.hpp"
#include "vedem/specimen/laguerre_packing.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem {

// A phase other than the matrix: particles are drawn at random until their volume is
// volume_fraction of the specimen's (specimen/phases.hpp, assign_phases_random).
struct PhaseSpec {
  std::string name;              // no whitespace, not "mastic"
  double volume_fraction = 0.0;  // in (0, 1); the fractions of all phases sum to less than 1
  // The phases are drawn from one shuffled particle list: every phase has the seed of the first
  // (default 1); a phase giving another seed is an error.
  unsigned seed = 1;
};

struct SpecimenSpec {
  enum class Kind { cubic, random };
  Kind kind = Kind::cubic;
  CubicArrayOptions cubic;      // kind == cubic (diameter, height, density shared with random)
  RandomPackingOptions random;  // kind == random
  std::string file;             // as written in the scenario; empty: build the specimen
  std::string file_path;        // resolved against the scenario's directory
  std::vector<PhaseSpec> phases;
  // random, no file: the packing seeds of an ensemble (random.seed = seeds.front()); empty: one
  // specimen with random.seed.
  std::vector<unsigned> seeds;

  // "mastic" then the phases' names: index = Particle::phase.
  std::vector<std::string> phase_names() const;
};

// A material file named by the scenario, read through io/material_file.hpp.
struct MaterialRef {
  std::string file;  // as written in the scenario
  std::string path;  // resolved against the scenario's directory
  std::optional<io::MaterialFile>
      data;  // set by read_scenario (empty when materials are not loaded)
};

// How the contact law of a set of bonds follows from the macroscopic law(s).
struct ContactLawSpec {
  MaterialRef normal;                     // `file`
  std::optional<MaterialRef> tangential;  // `tangential_file` (Model I)
  double delta = 1.0;                     // contact = macro * A / L * delta
  double alpha = 1.0;                     // tangential / normal (Model II)
  std::optional<double> friction_mu;      // Coulomb coefficient of the bonds' tangential force
  std::optional<double> slip_time_s;      // eta_slip / k_m,t [s] (with friction_mu only)
  // The flow-memory extension of the bonds (rheology/flow_memory_law.hpp): gamma_c [-], the
  // bonds' memory displacement is gamma_c L (system/bond_material.hpp). Absent: linear bonds.
  std::optional<double> memory_strain;
  // Where delta and alpha came from: "scenario" | "material" (its [dem] table) | "default".
  std::string delta_source = "default", alpha_source = "default";
};

struct PairSpec {
  std::string phase_a, phase_b;  // names from SpecimenSpec::phase_names()
  ContactLawSpec law;
};

struct MaterialSpec {
  ContactLawSpec law;  // every pair not listed in `pairs`
  std::vector<PairSpec> pairs;
};

enum class TestKind { dsr, uniaxial, creep, relaxation, mscr };

// Creep, relaxation and mscr: histories read at output times from rest (integrator defaults and
// accuracy targets as histories: BDF order <= 2, accuracy_rel).
bool is_history_test(TestKind kind);

struct TestSpec {
  TestKind kind = TestKind::dsr;
  std::vector<double> freq_Hz;   // dsr, uniaxial: required, each positive
  double strain = 5e-5;          // dsr: shear strain amplitude, uniaxial: axial, relaxation: step
  std::optional<double> temp_C;  // default: the material's reference temperature
  // [test] temperatures_C = [T1, T2, ...] (instead of temp_C): the test at each temperature, as
  // separate work items (temp_C = the first); empty: one temperature, temp_C.
  std::vector<double> temperatures_C;
  int cycles = 3;       // steady cycles read per frequency (mscr: mscr.cycles)
  int ramp_cycles = 2;  // cycles of smoothly ramped amplitude before them
  int samples_per_cycle = 64;
  std::optional<double> stress_Pa;   // creep: required (shear stress, or axial with mode axial)
  std::optional<double> duration_s;  // creep, relaxation: required
  // creep, relaxation: increasing, in (0, duration_s]; default: default_output_times(duration_s).
  std::vector<double> output_times_s;
  bool output_times_default = true;     // output_times_s was filled in by the reader
  PlateMode mode = PlateMode::torsion;  // creep, relaxation; dsr, mscr: torsion, uniaxial: axial
  // mscr: the protocol (rheology/mscr.hpp defaults), its load ramp [s] and the curve's samples
  // per creep and per recovery phase (experiment/mscr_test.hpp MscrTestOptions).
  MscrProtocol mscr;
  double ramp_s = 1e-3;
  int samples_per_phase = 16;
};

// 21 log-spaced times from 1e-4 duration to duration (5 per decade), both included.
std::vector<double> default_output_times(double duration_s);

struct PlatesSpec {
  PlateBonding contact = PlateBonding::rigid;
  double wall_E_Pa = 0.0;  // elastic: required
  double wall_delta = 1.0;
  double wall_alpha = 1.0;
};

enum class IntegratorKind { cvode, explicit_verlet, frequency };
// klu: the full Jacobian; condensed (= "direct"): the condensed particle system by CHOLMOD; amg:
// the condensed particle system by multigrid-preconditioned CG (integrate/amg_solver.hpp).
enum class LinearSolverKind { klu, condensed, amg };

struct IntegratorSpec {
  IntegratorKind kind = IntegratorKind::cvode;
  double rtol = 1e-6;       // cvode (with rtol_auto: the one cvode_rtol_for chose)
  bool inertia = true;      // false (quasi-static) only with kind = frequency
  double mass_scale = 1.0;  // every mass and inertia times this (1 with mass_scale_auto)
  // rtol = "auto" (cvode): rtol from the accuracy target by experiment/accuracy_target.hpp.
  bool rtol_auto = false;
  // mass_scale = "auto" (explicit): every work item's scale chosen for the accuracy target on its
  // own frequency (or first output time) by experiment/mass_scale_choice.hpp.
  bool mass_scale_auto = false;
  // The targets of the "auto" values: phase [deg] (dsr, uniaxial) and relative |G*|, |E*|, J or
  // G(t) [-] (optional for dsr/uniaxial; default 1e-3 for creep and relaxation).
  double accuracy_deg = 0.05;
  std::optional<double> accuracy_rel;
  // The target as the rules take it: no phase for a history (creep, relaxation).
  AccuracyTarget accuracy(bool history) const;
  LinearSolverKind linear_solver = LinearSolverKind::klu;  // cvode
  int max_order = 5;    // cvode: BDF order limit, 1..5 (default 2 for creep and relaxation)
  double safety = 0.5;  // explicit: dt = safety * 2 / omega_max, in (0, 1]
};

struct OutputSpec {
  bool vtk = false;
  bool plots = false;
};

// How a run is carried out (not what it computes, except that checkpoints restart the integrator:
// experiment/plate_tests.hpp CheckpointPolicy).
struct RunSpec {
  double checkpoint_every_s = 0.0;  // simulated seconds between checkpoints; 0: none
};

struct Scenario {
  std::string source;    // the scenario file as given
  std::string base_dir;  // its directory (relative paths in it are resolved against this)
  SpecimenSpec specimen;
  MaterialSpec material;
  TestSpec test;
  PlatesSpec plates;
  IntegratorSpec integrator;
  OutputSpec output;
  RunSpec run;
};

// Names of the enum values as written in the file.
const char* specimen_kind_name(SpecimenSpec::Kind k);  // "cubic" | "random"
const char* test_kind_name(TestKind k);    // "dsr" | "uniaxial" | "creep" | "relaxation" | "mscr"
const char* plate_mode_name(PlateMode m);  // "torsion" | "axial"
const char* plate_bonding_name(PlateBonding b);      // "rigid" | "elastic"
const char* integrator_kind_name(IntegratorKind k);  // "cvode" | "explicit" | "frequency"
const char* linear_solver_name(LinearSolverKind k);  // "klu" | "condensed" | "amg"

struct ScenarioReadOptions {
  // Read every material file named (and check temp_C against its shift function, and fill in
  // delta and alpha from its [dem] table). false: only resolve the paths (for tests and tools
  // that do not need the laws).
  bool load_materials = true;
};

// Parses scenario text; `source` names it in messages and `base_dir` resolves relative paths.
Scenario parse_scenario(std::string_view text, const std::string& source,
                        const std::string& base_dir, const ScenarioReadOptions& options = {});
// Reads and parses a scenario file (base_dir = its directory). Throws vedem::Error.
Scenario read_scenario(const std::string& path, const ScenarioReadOptions& options = {});

// The scenario as JSON, every value with its default filled in (for summary.json "inputs").
nlohmann::json scenario_to_json(const Scenario& scenario);
// A macroscopic law as JSON: kind, Em_Pa, Cm_Pa_s (when present), kelvin [{E_Pa, C_Pa_s}].
nlohmann::json gk_model_to_json(const GKModel& model);

}  // namespace vedem
