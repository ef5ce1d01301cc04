// Benchmark: the frequency-domain solver (frequency_solver.hpp) on seed 002's Laguerre specimen
// (M-0 at 30 C, 9-element GK, delta 1.91, alpha 1, rigid plates, inertia on): construction and, per
// frequency, assembly / factorization / solve time, GMRES iterations and residual, for the Krylov
// method and (unless --krylov-only) the direct LU, and the relative difference of their answers.
//   bench_frequency_domain [--particles N] [--krylov-only] [--reuse] [--freq f1,f2,...]
// (--reuse: FrequencySolverOptions::reuse_factor, the factor of P kept while GMRES converges with
// it)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "../verification/experiment/cases.hpp"
#include "vedem/integrate/frequency_solver.hpp"
#include "vedem/specimen/laguerre_packing.hpp"

using namespace vedem;

namespace {
std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2e", v);
  return b;
}
}  // namespace

int main(int argc, char** argv) {
  RandomPackingOptions po;
  bool krylov_only = false, reuse = false;
  std::vector<double> freqs{0.01, 0.1, 1.0, 10.0, 100.0};
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--particles") && i + 1 < argc)
      po.particles = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--krylov-only"))
      krylov_only = true;
    else if (!std::strcmp(argv[i], "--reuse"))
      reuse = true;
    else if (!std::strcmp(argv[i], "--freq") && i + 1 < argc) {
      freqs.clear();
      std::stringstream ss(argv[++i]);
      for (std::string t; std::getline(ss, t, ',');) freqs.push_back(std::atof(t.c_str()));
    } else {
      std::fprintf(stderr,
                   "usage: bench_frequency_domain [--particles N] [--krylov-only] [--reuse] "
                   "[--freq f1,f2,...]\n");
      return 2;
    }
  }
  if (po.particles != 3642) {  // same cell size: scale the cylinder volume with N
    const double s = std::cbrt(po.particles / 3642.0);
    po.diameter_m *= s;
    po.height_m *= s;
  }
  const Specimen sp = make_laguerre_packing(po);
  const DemSystem sys(sp, verification::uniform(verification::m0_30C(), 1.91, 1.0),
                      SystemOptions{});
  std::printf("%zu particles, %d free, %lld dof\n", sp.particles.size(), sys.free_particles(),
              (long long)sys.dof());
  std::vector<FrequencyMethod> methods{FrequencyMethod::krylov};
  if (!krylov_only) methods.push_back(FrequencyMethod::lu);
  std::vector<std::complex<double>> first;
  for (FrequencyMethod m : methods) {
    FrequencySolverOptions o;
    o.method = m;
    o.reuse_factor = reuse;
    const auto t0 = std::chrono::steady_clock::now();
    FrequencySolver fs(sys, true, o);
    std::printf("%s: construction %.3f s, %lld nonzeros\n",
                m == FrequencyMethod::lu ? "lu" : "krylov",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                (long long)fs.matrix_nonzeros());
    for (std::size_t k = 0; k < freqs.size(); ++k) {
      const auto r = fs.solve(2 * M_PI * freqs[k]);
      double diff = 0.0;
      if (m == FrequencyMethod::krylov)
        first.push_back(r.plate_stiffness);
      else
        diff = std::abs(r.plate_stiffness - first[k]) / std::abs(first[k]);
      std::printf(
          "  %g Hz: R = %.12e %+.12e i, phase %.9f deg, %s%s %d it, residual %.2e, assemble %.3f "
          "factor %.3f solve "
          "%.3f total %.3f s, factor nnz %.3g%s\n",
          freqs[k], r.plate_stiffness.real(), r.plate_stiffness.imag(),
          std::arg(r.plate_stiffness) * 180 / M_PI, r.method.c_str(),
          r.factor_reused ? " (factor reused)" : "", r.iterations, r.relative_residual,
          r.assemble_s, r.factor_s, r.solve_s, r.wall_s, r.factor_nonzeros,
          m == FrequencyMethod::lu ? (", |R_lu - R_krylov| / |R| = " + fmt(diff)).c_str() : "");
    }
  }
}
