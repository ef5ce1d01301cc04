// vedem::run_bench: what `vedem bench [--quick] [--out DIR]` does (issue 8). Benchmarks, not tests:
// they measure and report, nothing passes or fails. Specimen: seed 002's random Laguerre specimen
// (8 x 2 mm, 3642 particles; --quick: 500 particles of the same cell size), seed 002's 9-element GK
// law of M-0 at 30 C on every bond (delta 1.91, alpha 1), rigid plates, DSR at strain 5e-5.
// Sections (all in a full run; --quick runs the subset named below on the 500-particle specimen):
//   frequency  frequency-domain solve (GMRES + CHOLMOD, frequency_solver.hpp) per frequency 0.01,
//              0.1, 1, 10, 100 Hz: wall, assembly / factor / solve split, iterations, residual; the
//              complex LU at 1 Hz beside it. It is the reference the time-domain errors are read
//              against (with inertia).
//   cvode      one time-domain DSR point per frequency (2 ramp + 3 steady cycles, CVODE BDF rtol
//   1e-6,
//              condensed linear solver): wall, steps, factorizations, RHS evaluations, peak
//              resident memory of the run, |G*| and phase error vs the frequency-domain answer. KLU
//              on the full Jacobian at 1 Hz on the 500-particle specimen (measured), and for the
//              seed 002 one projected from the condensed run's factorization count and the measured
//              KLU factor time (the KLU run would take ~30 min there; the JSON says "projected").
//   explicit   velocity Verlet at its stability limit (safety 0.9 of 2 / w_max): cost per step
//              measured over a few hundred steps, times the steps a point needs
//              (5 periods / dt): projected wall time, and speedup_at_equal_accuracy = explicit
//              time / CVODE time per frequency. The explicit error at its stability limit is far
//              below 0.05 deg (9e-8 deg measured on the small cubic specimen), so no larger
//              explicit step reaches 0.05 deg: its time at 0.05 deg is the stability-limited one;
//              CVODE's time is taken at rtol 1e-6, whose measured error must be <= 0.05 deg
//              (reported as implicit_meets_accuracy; a conservative ratio, a looser rtol would be
//              cheaper).
//   creep      1e4 s of creep (loaded plate, 1 kPa, ramp 1e-3 s), CVODE condensed, BDF order <= 2:
//              steps and wall, vs the explicit steps 1e4 s / dt and their projected time.
//   peer       (full: 0.01, 0.1, 1, 10, 100 Hz; quick: 1 and 100 Hz) equal accuracy, side by side:
//              CVODE (condensed) at rtol = "auto" against explicit Verlet (safety 0.9) at the
//              automatic mass scale, both for 0.05 deg and 0.1 % |G*| against the frequency-domain
//              answer at the physical masses; the explicit side measured at 0.01, 1 and 100 Hz
//              (quick: 100 Hz) and projected elsewhere from the mean measured cost per step (each
//              measured point also projected from the others: projection_agreement); the
//              physical-density explicit figures beside them (projected, labelled); creep
//              1e-3 .. 1e4 s (CVODE at the automatic rtol, checked against rtol / 10; explicit at
//              its automatic scale, projected from 2000 measured steps). Not in the quick set.
//   accuracy   (full: 100, 1, 0.01 Hz; quick: 100 Hz) error against wall time of one DSR point:
//              CVODE at rtol 3e-4 .. 1e-6, explicit at 1/4, 1, 4, 16 times the automatic mass
//              scale (0.01 Hz: 16 and 64 times only; below that a run takes hours);
//              DIR/accuracy_<f>Hz.csv and, with gnuplot, .png. Not in the quick set.
//   solvers    the Newton matrix I - gamma J at gamma = 1e-3 s: KLU on the full Jacobian (AMD),
//              and the condensed SPD matrix S (condensed_solver.hpp) by KLU (AMD, COLAMD) and
//              CHOLMOD supernodal (AMD, METIS nested dissection): analyse, factor, solve times and
//              factor nonzeros (fill); which BLAS is linked.
//   scaling    specimens of about 500, 3642, 15000, 60000 particles (quick: 500, 3642) of the same
//   cell
//              size: frequency-domain time per point and peak memory, CVODE condensed time per 1 Hz
//              point up to 15000 particles (60000: frequency domain and condensed factorization
//              only, said so), fitted exponents t ~ N^p, factor fill.
//   scaling_amg specimens of 3642, 15000, 60000 particles (or --scaling-particles): the
//              frequency-domain 1 Hz point with CHOLMOD's factor (up to 60000) and with the
//              multigrid preconditioner, GMRES iterations over 1e-4..1e4 Hz (first size); the
//              condensed matrix S by CHOLMOD (up to 60000) and by CG + GAMG
//              (integrate/amg_solver.hpp): set-up, refresh, solve, iterations, memory; the CVODE
//              1 Hz point with amg up to --scaling-cvode-max (default 15000), with direct up to
//              15000; the S solves up to --scaling-solves-max (default: every count); the
//              packing's time split into sphere packing and tessellation.
//   sweep      (full only; run before scaling) a 31-point sweep 0.01 .. 100 Hz in the frequency
//   domain
//              (P factored at every frequency, and with FrequencySolverOptions::reuse_factor), and
//              the CVODE sweep time projected from the cvode section's per-point times.
//   cvode_sweep (full only) the same 31 points in the time domain, each a cvode-section point,
//              measured: the sweep's wall time against the 5-minute target (issue 8), per point
//              wall, CPU, steps, rank, and the |G*| and phase errors vs the frequency domain.
// MPI (`mpirun -n N vedem bench ...`): the cvode and cvode_sweep sections' points are work items
// (run/work_queue.hpp, lowest frequency first) spread over the ranks; every other section runs
// on rank 0 alone while the other ranks wait; rank 0 writes the same bench.json as a serial run
// (the results are the same; the timings are of whichever rank ran the point, named in "rank").
// Without MPI or with one rank everything runs in this process, one point after another.
// Every measurement records the 1-minute load average (getloadavg) beside it: timings taken while
// other jobs run are not reference timings. Output: DIR/bench.json (machine: CPU, cores, memory,
// BLAS, OS; version; options; each section; status "running" / "complete"), rewritten atomically
// after each section so a killed run keeps the finished ones, and DIR/summary.json (listing
// bench.json) at the end; a table on the progress callback. The directory follows
// run/output_dir.hpp: a previous run (summary.json, or a bench.json alone) is refused unless
// overwrite (--overwrite), and a bench that fails (throws) removes what it wrote.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vedem {

struct BenchOptions {
  bool quick = false;
  std::string out_dir;
  // Replace a previous run in out_dir (run/output_dir.hpp); without it a directory holding one
  // (summary.json, or a bench.json) is refused.
  bool overwrite = false;
  // Sections to run (names above); empty: all of the mode.
  std::vector<std::string> sections;
  // Particle counts of the scaling section (empty: 500, 3642, 15000, 60000; quick: 500, 3642).
  std::vector<int> scaling_particles;
  // Largest particle count of the scaling section that gets a CVODE point (-1: 15000; quick: 500).
  int scaling_cvode_max_particles = -1;
  // Largest particle count of the scaling_amg section that gets the condensed-matrix solves
  // (particle_solves; -1: every count). Their multigrid needs more memory than the frequency point.
  int scaling_solves_max_particles = -1;
  // Particles of the bench specimen (0: 3642; quick: 500), same cell size; small values for tests.
  int specimen_particles = 0;
  std::function<void(const std::string&)> progress;  // one line per measurement (may be empty)
  // Throws vedem::Error (run/option_error.hpp form) for an empty out_dir, an unknown section, a
  // particle count below 50 or a scaling_cvode_max_particles or scaling_solves_max_particles
  // below -1.
  void validate() const;
};

struct BenchRun {
  nlohmann::json report;  // as written to DIR/bench.json
  double wall_s = 0.0;
};

// Validates the options, then runs the sections.
BenchRun run_bench(const BenchOptions& options);

// Resident-memory helpers (Linux /proc): the peak resident set size of this process [bytes] since
// the last reset, and the reset (writes 5 to /proc/self/clear_refs; a no-op where not allowed).
double peak_rss_bytes();
void reset_peak_rss();

}  // namespace vedem
