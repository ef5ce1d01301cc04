// The bench specimen and law, one CVODE point and the other pieces the sections share
// (context.hpp).
#include <cmath>
#include <filesystem>

#include "commands/bench/context.hpp"
#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/experiment/reference_cases.hpp"
#include "vedem/integrate/frequency_solver.hpp"
#include "vedem/run/integrator_factory.hpp"
#include "vedem/run/integrator_json.hpp"
#include "vedem/run/thread_cpu.hpp"
#include "vedem/run/work_queue.hpp"
#include "vedem/specimen/laguerre_packing.hpp"

namespace vedem::bench {

Specimen seed002_specimen(int particles, PackingReport* report) {
  RandomPackingOptions po;
  if (particles != po.particles) {
    const double s = std::cbrt(static_cast<double>(particles) / po.particles);
    po.diameter_m *= s;
    po.height_m *= s;
    po.particles = particles;
  }
  return make_laguerre_packing(po, report);
}

double phase_deg(std::complex<double> plate_stiffness) {
  return std::arg(plate_stiffness) * kDegPerRad;
}

BondMaterials seed002_bonds() { return uniform_bonds(m0_30C(), 1.91, 1.0); }

IntegratorFactory bench_cvode_factory(LinearSolver ls, int max_order, double strain,
                                      ParticleSolver ps, bool stored_factors) {
  CvodeOptions base;
  base.rtol = 1e-6;
  base.linear_solver = ls;
  base.condensed.particle_solver = ps;
  if (!stored_factors) base.condensed.factor_cache_bytes = 0.0;
  base.max_order = max_order;
  return cvode_factory(base, strain);
}

double fitted_exponent(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() < 2) return std::nan("");
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double a = std::log(x[i]), b = std::log(y[i]);
    sx += a;
    sy += b;
    sxx += a * a;
    sxy += a * b;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

void exact_answers(Context& c) {
  if (!c.exact.is_null()) return;
  FrequencySolver fs(*c.sys, true);
  const double mf = modulus_factor(*c.sys);
  c.exact = json::array();
  for (double f : c.freqs) {
    const auto r = fs.solve(omega_from_hz(f));
    c.exact.push_back({{"freq_Hz", f},
                       {"Gstar_Pa", std::abs(r.plate_stiffness) * mf},
                       {"phase_deg", phase_deg(r.plate_stiffness)}});
  }
}

void add_errors(json& j, const json& exact) {
  j["phase_error_deg"] = j["phase_deg"].get<double>() - exact["phase_deg"].get<double>();
  j["modulus_error_rel"] = j["Gstar_Pa"].get<double>() / exact["Gstar_Pa"].get<double>() - 1.0;
}

json cvode_point(const DemSystem& sys, double f, LinearSolver ls, const json* exact,
                 ParticleSolver ps, bool stored_factors) {
  reset_peak_rss();
  const double cpu0 = thread_cpu_s();
  const FrequencyPoint p = frequency_point_time(
      sys, f, DynamicTestOptions{}, bench_cvode_factory(ls, 5, kStrain, ps, stored_factors));
  json j{{"freq_Hz", f},
         {"linear_solver", ls == LinearSolver::klu     ? "klu (full Jacobian, AMD)"
                           : ps == ParticleSolver::amg ? "condensed (amg: PETSc CG + GAMG)"
                                                       : "condensed (CHOLMOD)"},
         {"rtol", 1e-6},
         {"wall_s", p.wall_s},
         {"thread_cpu_s", thread_cpu_s() - cpu0},
         {"rank", process_world().rank},
         {"Gstar_Pa", p.modulus_Pa},
         {"phase_deg", p.phase_deg},
         {"steady", p.steady},
         {"peak_rss_bytes", peak_rss_bytes()},
         {"counters", integrator_summary_to_json(p.summary)},
         {"load_1min", load1()}};
  if (exact) add_errors(j, *exact);
  return j;
}

std::string cvode_work_item(const DemSystem& sys, double f) {
  try {
    return cvode_point(sys, f, LinearSolver::condensed, nullptr).dump();
  } catch (const std::exception& e) {
    return json{{"freq_Hz", f}, {"error", e.what()}}.dump();
  }
}

json cvode_item_result(const std::string& text, double f) {
  json j = json::parse(text);
  if (j.contains("error"))
    throw Error("bench: CVODE point at " + fmt("%g", f) +
                " Hz failed: " + j["error"].get<std::string>());
  return j;
}

std::vector<double> sweep_frequencies() {
  std::vector<double> f;
  for (int i = 0; i < 31; ++i) f.push_back(std::pow(10.0, -2.0 + 4.0 * i / 30.0));
  return f;
}

void Context::save() const {
  if (root) write_bench_json(opt.out_dir, report);
}

}  // namespace vedem::bench
