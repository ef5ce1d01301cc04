#include "vedem/calibrate/memory_strain_fit.hpp"

#include <cmath>

#include "vedem/core/error.hpp"
#include "vedem/core/golden_section.hpp"

namespace vedem::calibrate {

double mscr_high_stress_misfit(const MscrResult& p, const MscrSummary& m, double high) {
  const MscrStressResult& r = p.at(high);
  const double eJ = std::log(r.Jnr_1_kPa() / m.Jnr_32) / 0.2;
  const double eR = (r.R_fraction - m.R_32) / 0.03;
  return eJ * eJ + eR * eR;
}

namespace {

// gamma_c minimising the summed misfit of the binders in `use` (indices), with their linear laws
// fixed; the extended prediction of each is recomputed per trial value (cheap: exact cycles).
double best_gamma(const std::vector<MscrBinderFit>& b, const std::vector<std::size_t>& use,
                  const MscrProtocol& protocol, double* objective) {
  const double high = protocol.stresses_Pa.back();
  const auto S = [&](double lg) {
    double s = 0.0;
    for (std::size_t i : use) {
      const FlowMemoryLaw law = b[i].prediction.extended_at(std::pow(10.0, lg));
      s += mscr_high_stress_misfit(predict_mscr(law, protocol), b[i].measured, high);
    }
    return s;
  };
  double best = -1.0, best_s = INFINITY;
  const int n = 41;
  for (int j = 0; j < n; ++j) {
    const double lg = -1.0 + 4.0 * j / (n - 1);
    const double s = S(lg);
    if (s < best_s) {
      best_s = s;
      best = lg;
    }
  }
  const double step = 4.0 / (n - 1);
  GoldenSectionOptions go;
  go.tolerance = 1e-4;
  const double lo = std::max(-1.0, best - step), hi = std::min(3.0, best + step);
  const GoldenSectionResult g = golden_section_minimise(S, lo, hi, go);
  double lg = g.x, s = g.f;
  if (best_s < s) {
    lg = best;
    s = best_s;
  }
  if (objective) *objective = s;
  return std::pow(10.0, lg);
}

}  // namespace

MemoryStrainFit fit_memory_strain(const Dataset& sweeps,
                                  const std::vector<MscrMeasurement>& measured,
                                  const MscrPredictionOptions& base,
                                  const std::function<void(const std::string&)>& progress) {
  MemoryStrainFit out;
  for (const std::string& m : mscr_materials(measured)) {
    MscrPredictionOptions o = base;
    o.material = m;
    o.memory_strain = 1.0;  // replaced below
    MscrBinderFit b;
    b.material = m;
    b.measured = summarise_mscr(measured, m);
    o.temp_C = b.measured.T_C;
    if (progress) progress("fitting the sweeps of " + m + " at " + format_value(o.temp_C) + " C");
    b.prediction = predict_mscr_from_sweeps(sweeps, o);
    out.binders.push_back(std::move(b));
  }
  if (out.binders.size() < 2)
    throw Error("fitting memory_strain needs MSCR data of at least 2 binders (got " +
                std::to_string(out.binders.size()) + ")");
  std::vector<std::size_t> all(out.binders.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  out.memory_strain = best_gamma(out.binders, all, base.protocol, &out.objective);
  for (auto& b : out.binders) {
    b.prediction.extended = b.prediction.extended_at(out.memory_strain);
    b.prediction.extended_result = predict_mscr(b.prediction.extended, base.protocol);
  }
  for (std::size_t i = 0; i < out.binders.size(); ++i) {
    std::vector<std::size_t> others;
    for (std::size_t j = 0; j < out.binders.size(); ++j)
      if (j != i) others.push_back(j);
    LeaveOneOut l;
    l.material = out.binders[i].material;
    l.memory_strain = best_gamma(out.binders, others, base.protocol, nullptr);
    l.predicted =
        predict_mscr(out.binders[i].prediction.extended_at(l.memory_strain), base.protocol);
    out.leave_one_out.push_back(l);
  }
  return out;
}

}  // namespace vedem::calibrate
