// Benchmark: one time-domain DSR point with CVODE on seed 002's Laguerre specimen (M-0 at 30 C,
// GK9, delta 1.91, alpha 1, rigid plates; 2 ramp + 3 steady cycles), for profiling (perf record).
// Prints wall and CPU time (the process), counters and the error against the frequency-domain
// answer.
//   bench_cvode_point [--particles N] [--freq f] [--klu | --amg] [--rtol r] [--eps-lin e]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>

#include "vedem/experiment/plate_tests.hpp"
#include "vedem/experiment/reference_cases.hpp"
#include "vedem/integrate/cvode_integrator.hpp"
#include "vedem/run/integrator_factory.hpp"
#include "vedem/specimen/laguerre_packing.hpp"

using namespace vedem;

int main(int argc, char** argv) {
  RandomPackingOptions po;
  double f = 1.0, rtol = 1e-6;
  LinearSolver ls = LinearSolver::condensed;
  bool amg = false;
  double eps_lin = 0.0;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--particles") && i + 1 < argc)
      po.particles = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--freq") && i + 1 < argc)
      f = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--rtol") && i + 1 < argc)
      rtol = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--klu"))
      ls = LinearSolver::klu;
    else if (!std::strcmp(argv[i], "--amg"))
      amg = true;
    else if (!std::strcmp(argv[i], "--eps-lin") && i + 1 < argc)
      eps_lin = std::atof(argv[++i]);
    else {
      std::fprintf(stderr,
                   "usage: bench_cvode_point [--particles N] [--freq f] [--klu | --amg] [--rtol r] "
                   "[--eps-lin e]\n");
      return 2;
    }
  }
  if (po.particles != 3642) {  // same cell size
    const double s = std::cbrt(po.particles / 3642.0);
    po.diameter_m *= s;
    po.height_m *= s;
  }
  const Specimen sp = make_laguerre_packing(po);
  const DemSystem sys(sp, uniform_bonds(m0_30C(), 1.91, 1.0), SystemOptions{});
  const FrequencyPoint ex = frequency_point_exact(sys, f, true);
  CvodeOptions base;
  base.rtol = rtol;
  base.linear_solver = ls;
  if (amg) base.condensed.particle_solver = ParticleSolver::amg;
  base.linear_tolerance_factor = eps_lin;
  const DynamicTestOptions dyn;
  // CPU time of the process (all threads, BLAS too) over the point: the load-independent cost
  // when other jobs share the cores.
  timespec c0{}, c1{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
  const FrequencyPoint p = frequency_point_time(sys, f, dyn, cvode_factory(base, dyn.strain));
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
  const double cpu_s = static_cast<double>(c1.tv_sec - c0.tv_sec) +
                       1e-9 * static_cast<double>(c1.tv_nsec - c0.tv_nsec);
  double load[1] = {-1.0};
  getloadavg(load, 1);
  std::printf(
      "%zu particles, %lld states, %g Hz, %s: %.2f s wall, %.2f s CPU (load %.2f), %s; phase error "
      "%.3e deg, "
      "|G*| error %.3e\n",
      sp.particles.size(), (long long)sys.state_size(), f,
      ls == LinearSolver::klu ? "klu" : (amg ? "amg" : "condensed"), p.wall_s, cpu_s, load[0],
      p.summary.one_line().c_str(), p.phase_deg - ex.phase_deg, p.modulus_Pa / ex.modulus_Pa - 1.0);
  return 0;
}
