#include "vedem/calibrate/mscr_prediction.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "vedem/core/error.hpp"

namespace vedem::calibrate {

MscrConstants read_mscr_constants(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(path + ": cannot open the MSCR constants file");
  std::ostringstream s;
  s << f.rdbuf();
  toml::table root;
  try {
    root = toml::parse(s.str(), path);
  } catch (const toml::parse_error& e) {
    throw Error(path + ":" + std::to_string(e.source().begin.line) +
                ": TOML syntax: " + std::string(e.description()));
  }
  MscrConstants c;
  c.source = path;
  const auto v = root["memory_strain"].value<double>();
  if (!v)
    throw Error(path + ": key 'memory_strain' (a number, the memory strain gamma_c) is missing");
  if (!(*v > 0.0 && std::isfinite(*v)))
    throw Error(path + ": memory_strain = " + format_value(*v) + " must be positive and finite");
  c.memory_strain = *v;
  c.fitted_on = root["fitted_on"].value_or(std::string());
  for (const auto& [k, node] : root) {
    const std::string key(k.str());
    if (key != "memory_strain" && key != "fitted_on" && key != "fit")
      throw Error(path + ": unknown key '" + key +
                  "' (allowed: memory_strain, fitted_on, [fit] with the fit's record)");
    (void)node;
  }
  return c;
}

void MscrPredictionOptions::validate() const {
  protocol.validate();
  require_finite("temp_C", temp_C);
  if (!(memory_strain > 0.0 && std::isfinite(memory_strain)))
    throw Error("memory_strain = " + format_value(memory_strain) +
                " must be positive and finite (the shipped constant gamma_c)");
  for (double T : exclude_T_C) require_finite("exclude_T_C", T);
}

namespace {

Dataset without_isotherms(const Dataset& d, const std::vector<double>& T, double tol) {
  if (T.empty()) return d;
  Dataset out = d;
  out.points.clear();
  for (const auto& m : d.points) {
    bool drop = false;
    for (double x : T) drop = drop || std::abs(m.T_C - x) < tol;
    if (!drop) out.points.push_back(m);
  }
  if (out.points.empty()) throw Error("leaving out the isotherms leaves no data");
  return out;
}

}  // namespace

FlowMemoryLaw MscrPrediction::extended_at(double gamma_cr) const {
  if (!(gamma_cr > 0.0 && std::isfinite(gamma_cr)))
    throw Error("memory_strain = " + format_value(gamma_cr) + " must be positive and finite");
  FlowMemoryLaw law = linear;
  if (memory_scale > 0.0) law.memory_strain = gamma_cr * memory_scale;
  return law;
}

namespace {

// The isotherms outside the window that brackets temp_C (MscrPredictionOptions::Isotherms).
std::vector<double> outside_bracket(const std::vector<double>& Ts, double temp_C, double tol) {
  double lo = -INFINITY, hi = INFINITY;
  for (double T : Ts) {
    if (T <= temp_C + tol) lo = std::max(lo, T);
    if (T >= temp_C - tol) hi = std::min(hi, T);
  }
  if (std::abs(hi - lo) <= tol) {  // temp_C is measured: it and its two neighbours
    const double at = lo;
    for (double T : Ts) {
      if (T < at - tol) lo = T;
      if (T > at + tol && hi <= at + tol) hi = T;
    }
    lo = std::min(lo, at);
  }
  std::vector<double> drop;
  for (double T : Ts)
    if (T < lo - tol || T > hi + tol) drop.push_back(T);
  return drop;
}

MscrPrediction predict_in_window(const Dataset& sweeps, const MscrPredictionOptions& opt,
                                 bool bracket) {
  MscrPrediction p;
  const double tol = std::max(opt.fit.temp_tolerance_C, 0.5);
  std::vector<double> drop = opt.exclude_T_C;
  if (bracket) {
    const std::vector<double> out = outside_bracket(
        sweeps.select(opt.material, opt.replicates).temperatures(), opt.temp_C, tol);
    drop.insert(drop.end(), out.begin(), out.end());
  }
  p.bracketed = bracket;
  const Dataset mine = without_isotherms(sweeps.select(opt.material, opt.replicates), drop, tol);
  FitOptions fo = opt.fit;
  fo.material = opt.material;
  fo.Tref_C = opt.temp_C;
  std::vector<int> reps = mine.replicates(opt.material);
  if (opt.drop_outliers && reps.size() >= 3) {
    p.outliers = consensus_outliers(analyse_replicates(mine, fo.replicate_options));
    for (const auto& o : p.outliers)
      reps.erase(std::remove(reps.begin(), reps.end(), o.rep), reps.end());
  }
  p.replicates_used = reps;
  fo.replicates = reps;
  if (bracket) {
    // The shift at temp_C between the two bracketing isotherms: from the shifts of every
    // isotherm (same replicates and exclusions), whose curvature in T a window of two cannot
    // show (master_curve.hpp, tref_support). The shifts are model-free, so a Burgers fit of the
    // wide set is enough to get them.
    const Dataset wide =
        without_isotherms(sweeps.select(opt.material, opt.replicates), opt.exclude_T_C, tol);
    if (wide.temperatures().size() > mine.temperatures().size()) {
      FitOptions wo = fo;
      wo.model = "burgers";
      wo.refine_shifts = false;
      const FitResult w = fit_material(wide, wo);
      fo.master_options.tref_support_T_C = w.master->T_C;
      fo.master_options.tref_support_log10_aT = w.master->log10_aT;
      p.tref_shift =
          "log10 aT at " + format_value(opt.temp_C) + " C from the shifts of every isotherm (" +
          format_value(w.master->T_C.front()) + ".." + format_value(w.master->T_C.back()) +
          " C of the replicates used, the polynomial through the four nearest or all "
          "of them if fewer), not the straight line between the bracketing two";
    }
  }
  p.fit = fit_material(mine, fo);
  p.linear = FlowMemoryLaw{p.fit.model, std::nullopt, std::nullopt};
  p.flow_viscosity_Pa_s =
      creep_recovery_flow_viscosity(p.fit.model, opt.protocol.creep_s, opt.protocol.recovery_s);
  p.memory_scale = p.fit.model.is_solid() ? 0.0 : p.flow_viscosity_Pa_s / p.fit.model.Cm_Pa_s();
  p.extended = p.extended_at(opt.memory_strain);
  p.linear_result = predict_mscr(p.linear, opt.protocol);
  p.extended_result = predict_mscr(p.extended, opt.protocol);
  p.data_omega_min = INFINITY;
  p.data_omega_max = 0.0;
  for (const FitPoint& f : p.fit.points) {
    if (!f.used) continue;
    p.data_omega_min = std::min(p.data_omega_min, f.omega_rad_s * f.aT);
    p.data_omega_max = std::max(p.data_omega_max, f.omega_rad_s * f.aT);
  }
  p.protocol_omega_min = 1.0 / (opt.protocol.cycles * opt.protocol.period_s());
  p.protocol_omega_max = 10.0 / opt.protocol.creep_s;
  return p;
}

}  // namespace

MscrPrediction predict_mscr_from_sweeps(const Dataset& sweeps, const MscrPredictionOptions& opt) {
  opt.validate();
  using W = MscrPredictionOptions::Isotherms;
  if (opt.isotherms == W::bracket) {
    MscrPrediction p = predict_in_window(sweeps, opt, true);
    p.window_reason = "the isotherms bracketing " + format_value(opt.temp_C) + " C (as asked)";
    return p;
  }
  MscrPrediction all = predict_in_window(sweeps, opt, false);
  if (opt.isotherms == W::all) {
    all.window_reason = "every isotherm (as asked)";
    return all;
  }
  if (all.fit.vgp && !all.fit.vgp->acceptable) {
    MscrPrediction p = predict_in_window(sweeps, opt, true);
    p.window_reason = "the isotherms bracketing " + format_value(opt.temp_C) +
                      " C, since over every isotherm " + all.fit.vgp->verdict;
    return p;
  }
  all.window_reason = all.fit.vgp ? "every isotherm: " + all.fit.vgp->verdict
                                  : "every isotherm (one isotherm: no superposition to check)";
  return all;
}

}  // namespace vedem::calibrate
