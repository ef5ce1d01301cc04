#include "vedem/diagnose/dem/law_run.hpp"

#include <chrono>
#include <cmath>
#include <complex>

#include "vedem/core/constants.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/diagnose/dem/bonds.hpp"
#include "vedem/diagnose/dem/frequencies.hpp"
#include "vedem/diagnose/dem/moduli.hpp"
#include "vedem/experiment/plate_tests.hpp"

namespace vedem::diagnose::dem {

void dem_points(const ExtendedModel& m, const std::vector<DataPoint>& points,
                calibrate::ModulusKind kind, int per_T, bool inertia, const SystemAt& system_at,
                DemLawRun& out) {
  calibrate::ErrorAccumulator form, hom, tot;
  for (std::size_t g = 0; g < m.T_C.size(); ++g) {
    std::vector<const DataPoint*> pts;
    std::vector<double> fs;
    for (const auto& p : points)
      if (static_cast<std::size_t>(p.group) == g) {
        pts.push_back(&p);
        fs.push_back(p.omega_rad_s / (2 * kPi));
      }
    if (pts.empty()) continue;
    const GKModel law = law_at(m, g, kind);
    const DemSystem sys = system_at(g);
    const std::vector<double> f = chosen_frequencies(fs, per_T);
    std::vector<std::complex<double>> r;
    for (double x : f) {
      const FrequencyPoint fp = frequency_point_exact(sys, x, inertia);
      r.push_back(complex_modulus(fp) / law.modulus(omega_from_hz(x)));
      ++out.solves;
    }
    calibrate::ErrorAccumulator fT, hT, tT;
    for (const DataPoint* p : pts) {
      const double fHz = p->omega_rad_s / (2 * kPi);
      const auto it = m.replicate_factor.find({p->rep, p->group});
      const double rf = it == m.replicate_factor.end() ? 1.0 : it->second;
      const std::complex<double> G_law = rf * law.modulus(p->omega_rad_s);
      const std::complex<double> macro = m.predict(*p);
      const std::complex<double> dem = macro + (ratio_at(f, r, fHz) - 1.0) * G_law;
      for (auto* a : {&form, &fT})
        a->add(p->modulus_Pa, std::abs(macro), p->phase_deg, arg_deg(macro));
      for (auto* a : {&tot, &tT}) a->add(p->modulus_Pa, std::abs(dem), p->phase_deg, arg_deg(dem));
      for (auto* a : {&hom, &hT})
        a->add(std::abs(macro), std::abs(dem), arg_deg(macro), arg_deg(dem));
    }
    out.per_temperature.push_back({m.T_C[g], fT.summary(), tT.summary(), hT.summary()});
  }
  out.model_form = form.summary();
  out.dem_vs_law = hom.summary();
  out.dem_vs_data = tot.summary();
}

DemLawRun dem_law_run(const Specimen& specimen, const SystemOptions& so, double alpha, bool inertia,
                      const ExtendedModel& m, const std::vector<DataPoint>& points,
                      calibrate::ModulusKind kind, int per_T) {
  const auto t0 = std::chrono::steady_clock::now();
  DemLawRun out;
  out.law = m.describe();
  const auto [lo, hi] = reduced_range(m, points);
  const BondDelta bd = bond_delta(specimen, so, alpha, m, kind, std::sqrt(lo * hi));
  out.delta = bd.delta;
  out.delta_spread = bd.spread;
  out.solves = 1;
  dem_points(
      m, points, kind, per_T, inertia,
      [&](std::size_t g) {
        return DemSystem(specimen, BondMaterials(bond_at(m, g, kind, out.delta, alpha)), so);
      },
      out);
  out.wall_s = seconds_since(t0);
  return out;
}

}  // namespace vedem::diagnose::dem
