// The pieces the sections of `vedem bench` (commands/bench.hpp) share: the bench specimen and
// law, the run's context (specimen, system, frequencies, what earlier sections measured), one
// CVODE point, the machine description and the writer of bench.json. Internal to the bench.
#pragma once

#include <chrono>
#include <complex>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vedem/commands/bench.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/integrate/cvode_integrator.hpp"
#include "vedem/specimen/laguerre_packing.hpp"
#include "vedem/specimen/specimen.hpp"
#include "vedem/system/bond_material.hpp"
#include "vedem/system/dem_system.hpp"

namespace vedem::bench {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

// The DSR strain amplitude of every bench point [-].
inline constexpr double kStrain = 5e-5;

// ---- machine.cpp
double load1();                            // the 1-minute load average (-1 when unknown)
std::string fmt(const char* f, double v);  // printf of one number
std::string load_tag();                    // " (load 1.23)"
std::vector<std::string> linked_blas();    // BLAS / LAPACK libraries mapped into this process
json machine_json();                       // CPU, cores, memory, BLAS, OS, compiler

// ---- points.cpp
// Seed 002's random Laguerre specimen; other particle counts keep the cell size (the cylinder's
// diameter and height scale with N^(1/3)).
Specimen seed002_specimen(int particles, PackingReport* report = nullptr);
BondMaterials seed002_bonds();  // M-0 at 30 C on every bond, delta 1.91, alpha 1
// CVODE, rtol 1e-6, with the tolerance scales of a plate test at `strain`. stored_factors false:
// the direct particle solve keeps no factors for reuse (CondensedOptions::factor_cache_bytes 0),
// so that it follows CVODE's gamma rule exactly as the amg one does (the two compared step by
// step).
IntegratorFactory bench_cvode_factory(LinearSolver ls, int max_order, double strain,
                                      ParticleSolver ps = ParticleSolver::direct,
                                      bool stored_factors = true);
double phase_deg(std::complex<double> plate_stiffness);  // arg in degrees
// Least-squares slope of log y over log x (NaN for fewer than 2 points).
double fitted_exponent(const std::vector<double>& x, const std::vector<double>& y);
// The 31 frequencies of a master-curve sweep: 0.01 .. 100 Hz, log-spaced (7.5 per decade).
std::vector<double> sweep_frequencies();
// phase_error_deg and modulus_error_rel of a point j against the exact answer (both with
// Gstar_Pa and phase_deg).
void add_errors(json& j, const json& exact);
// One time-domain DSR point at f [Hz] with CVODE and linear solver ls: wall, CPU, counters,
// |G*|, phase, peak memory; with exact, its errors.
// ps: the condensed solver's particle solve (direct CHOLMOD or amg).
json cvode_point(const DemSystem& sys, double f, LinearSolver ls, const json* exact,
                 ParticleSolver ps = ParticleSolver::direct, bool stored_factors = true);
// cvode_point (condensed) as a work item: its JSON text, or {"error": ...} (a work item must not
// throw on another rank); cvode_item_result reads it back and rethrows there.
std::string cvode_work_item(const DemSystem& sys, double f);
json cvode_item_result(const std::string& text, double f);

// The state of one bench run, shared by its sections.
struct Context {
  Context(const BenchOptions& o, json& r) : opt(o), report(r) {}
  const BenchOptions& opt;
  json& report;
  int particles = 3642;
  std::unique_ptr<Specimen> specimen;
  std::unique_ptr<DemSystem> sys;
  std::vector<double> freqs;
  json exact;  // per frequency: modulus, phase (frequency domain with inertia)
  double cholmod_factor_s = -1.0, klu_full_factor_s = -1.0;
  double explicit_step_s = -1.0, explicit_dt = -1.0;
  std::vector<double> cvode_wall;  // per freqs entry, -1 if not run
  bool root = true;                // rank 0 (or no MPI): the one that reports and writes
  void say(const std::string& s) const {
    if (opt.progress && root) opt.progress(s);
  }
  void save() const;  // bench.json, rewritten atomically (rank 0)
};

// The frequency-domain answers at c.freqs (with inertia), once.
void exact_answers(Context& c);

// ---- the sections (names as in commands/bench.hpp)
json section_frequency(Context& c);    // sections_frequency.cpp
json section_sweep(Context& c);        // sections_frequency.cpp
json section_scaling(Context& c);      // sections_frequency.cpp
json section_scaling_amg(Context& c);  // sections_amg.cpp
json section_solvers(Context& c);      // solvers.cpp
json section_cvode(Context& c);        // sections_time.cpp
json section_explicit(Context& c);     // sections_time.cpp
json section_creep(Context& c);        // sections_time.cpp
json section_cvode_sweep(Context& c);  // sections_time.cpp
json section_peer(Context& c);         // sections_peer.cpp
json section_accuracy(Context& c);     // sections_peer.cpp
json section_mscr(Context& c);         // sections_peer.cpp: MSCR, CVODE vs the density-scaled peer

// ---- write.cpp: DIR/bench.json, atomically.
void write_bench_json(const std::string& out_dir, const json& report);

}  // namespace vedem::bench
