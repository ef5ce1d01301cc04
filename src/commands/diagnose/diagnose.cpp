// run_diagnose: `vedem diagnose` as a library function (diagnose_run.hpp).
#include "vedem/commands/diagnose.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "vedem/calibrate/fit_model.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/experiment/delta_calibration.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/integrate/cvode_integrator.hpp"
#include "vedem/integrate/explicit_integrator.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/io/csv.hpp"
#include "vedem/io/material_file.hpp"
#include "vedem/rheology/gk_from_prony.hpp"
#include "vedem/rheology/prony.hpp"
#include "vedem/scenario/build.hpp"
#include "vedem/commands/curve.hpp"
#include "vedem/run/plot.hpp"
#include "vedem/run/run_summary.hpp"
#include "vedem/scenario/scenario.hpp"
#include "vedem/core/version.hpp"
#include "vedem/specimen/phases.hpp"
#include "vedem/run/integrator_factory.hpp"

namespace vedem {

namespace {

using json = nlohmann::ordered_json;
using diagnose::DataPoint;
using diagnose::Diagnosis;
using diagnose::ExtendedModel;

constexpr double kDeg = kPi / 180.0;

json errors_json(const calibrate::ErrorSummary& e) {
  return {{"n", e.n},
          {"Gstar_pct", e.Gstar_pct},
          {"phase_pct", e.phase_pct},
          {"phase_deg", e.phase_deg},
          {"max_Gstar_pct", e.max_Gstar_pct},
          {"max_phase_deg", e.max_phase_deg}};
}

json law_json(const GKModel& m) {
  json j;
  j["kind"] = m.kind();
  j["Em_Pa"] = m.has_free_spring() ? json(m.Em_Pa()) : json(nullptr);
  j["Cm_Pa_s"] = m.has_free_dashpot() ? json(m.Cm_Pa_s()) : json(nullptr);
  j["kelvin"] = json::array();
  for (const auto& k : m.kelvin())
    j["kelvin"].push_back({{"E_Pa", k.E_Pa}, {"C_Pa_s", k.C_Pa_s}, {"tau_s", k.tau_s()}});
  return j;
}

json model_json(const ExtendedModel& m, const diagnose::FitQuality& q) {
  json j;
  j["model"] = m.describe();
  j["shear_law"] = law_json(m.shear);
  if (m.axial)
    j["axial_law"] = law_json(*m.axial);
  else if (m.has_axial_rows)
    j["axial_ratio"] = m.axial_ratio;
  j["inertia_Pa_s2"] = m.inertia ? json(m.inertia_Pa_s2) : json(nullptr);
  j["shifts"] = {{"Tref_C", m.T_C.empty() ? json(nullptr)
                                          : json(m.T_C[static_cast<std::size_t>(m.ref_group)])},
                 {"T_C", m.T_C},
                 {"log10_aT", m.log10_aT},
                 {"log10_bT", m.vertical ? json(m.log10_bT) : json(nullptr)}};
  if (!m.replicate_factor.empty()) {
    json f = json::array();
    for (const auto& [k, v] : m.replicate_factor)
      f.push_back(
          {{"rep", k.first}, {"T_C", m.T_C[static_cast<std::size_t>(k.second)]}, {"factor", v}});
    j["replicate_factors"] = f;
  }
  j["parameters"] = q.k;
  j["errors"] = errors_json(q.errors);
  j["bic"] = q.bic;
  j["chi2"] = {{"Gstar", q.chi2_G}, {"phase", q.chi2_phase}, {"expected", 2.0 * q.n - q.k}};
  return j;
}

json where_json(const diagnose::Where& w) {
  json j;
  j["text"] = w.text;
  json b = json::array();
  for (const auto& r : w.reduced_freq_Hz) b.push_back({r.first, r.second});
  j["reduced_freq_Hz"] = b;
  j["T_C"] = w.T_C;
  json f = json::array();
  for (const auto& r : w.freq_Hz) f.push_back({r.first, r.second});
  j["freq_Hz"] = f;
  return j;
}

json residuals_json(const diagnose::ResidualAnalysis& a) {
  json j;
  j["text"] = a.text;
  j["within_noise"] = a.within_noise;
  j["chi2_Gstar"] = a.chi2_G;
  j["chi2_phase"] = a.chi2_phase;
  j["chi2_expected"] = a.expected;
  j["chi2_allowance"] = a.allowance;
  j["runs_z_Gstar"] = a.runs_z_G;
  j["runs_z_phase"] = a.runs_z_phase;
  auto bands = [](const std::vector<diagnose::Band>& v) {
    json out = json::array();
    for (const auto& b : v)
      out.push_back({{"lo", b.lo},
                     {"hi", b.hi},
                     {"n", b.n},
                     {"mean_dGstar_pct", b.mean_dG_pct},
                     {"mean_dphase_deg", b.mean_dphase_deg},
                     {"z_Gstar", b.z_G},
                     {"z_phase", b.z_phase},
                     {"significant", b.significant}});
    return out;
  };
  j["reduced_frequency_bands_Hz"] = bands(a.frequency_bands);
  j["temperatures_C"] = bands(a.temperature_bands);
  return j;
}

json cv_json(const diagnose::CrossValidation& cv) {
  json j;
  j["done"] = cv.done;
  if (!cv.done) {
    j["reason"] = cv.reason;
    return j;
  }
  j["chi2"] = cv.chi2;
  j["n"] = cv.n;
  j["errors"] = errors_json(cv.errors);
  j["not_held_out_T_C"] = cv.skipped_T_C;
  j["folds"] = json::array();
  for (const auto& f : cv.folds)
    j["folds"].push_back({{"T_C", f.T_C},
                          {"n", f.n},
                          {"chi2", f.chi2},
                          {"log10_aT", f.log10_aT},
                          {"errors", errors_json(f.errors)}});
  return j;
}

std::string points_csv(const Diagnosis& d) {
  std::ostringstream o;
  o << "T_C,rep,kind,line,freq_Hz,reduced_freq_Hz,bT,modulus_Pa,phase_deg,baseline_modulus_Pa,"
       "baseline_phase_deg,"
       "extended_modulus_Pa,extended_phase_deg,baseline_dGstar_pct,baseline_dphase_deg,extended_"
       "dGstar_pct,"
       "extended_dphase_deg,baseline_reduced_freq_Hz\n";
  for (const auto& p : d.points) {
    const auto a = d.baseline.model.predict(p), b = d.extended.predict(p);
    const std::size_t g = static_cast<std::size_t>(p.group);
    const double f = p.omega_rad_s / (2 * kPi);
    const double bT = d.extended.vertical ? std::pow(10.0, d.extended.log10_bT[g]) : 1.0;
    const double pa = std::atan2(a.imag(), a.real()) / kDeg,
                 pb = std::atan2(b.imag(), b.real()) / kDeg;
    o << io::csv_number(p.T_C) << ',' << p.rep << ',' << calibrate::modulus_kind_name(p.kind) << ','
      << p.line << ',' << io::csv_number(f) << ','
      << io::csv_number(f * std::pow(10.0, d.extended.log10_aT[g])) << ',' << io::csv_number(bT)
      << ',' << io::csv_number(p.modulus_Pa) << ',' << io::csv_number(p.phase_deg) << ','
      << io::csv_number(std::abs(a)) << ',' << io::csv_number(pa) << ','
      << io::csv_number(std::abs(b)) << ',' << io::csv_number(pb) << ','
      << io::csv_number(100.0 * (std::abs(a) / p.modulus_Pa - 1.0)) << ','
      << io::csv_number(pa - p.phase_deg) << ','
      << io::csv_number(100.0 * (std::abs(b) / p.modulus_Pa - 1.0)) << ','
      << io::csv_number(pb - p.phase_deg) << ','
      << io::csv_number(f * std::pow(10.0, d.baseline.model.log10_aT[g])) << '\n';
  }
  return o.str();
}

// Both shear laws at Tref (inertia is a property of the instrument, not of the material: left out).
std::string curves_csv(const Diagnosis& d) {
  double lo = 1e300, hi = 0;
  for (const auto& p : d.points)
    for (const ExtendedModel* m : {&d.baseline.model, &d.extended}) {
      const double fr = p.omega_rad_s / (2 * kPi) *
                        std::pow(10.0, m->log10_aT[static_cast<std::size_t>(p.group)]);
      lo = std::min(lo, fr);
      hi = std::max(hi, fr);
    }
  std::ostringstream o;
  o << "reduced_freq_Hz,baseline_Gstar_Pa,baseline_phase_deg,extended_Gstar_Pa,extended_phase_"
       "deg\n";
  for (double f : log_spaced(lo / 3.0, hi * 3.0, 241)) {
    const double w = 2 * kPi * f;
    o << io::csv_number(f) << ',' << io::csv_number(d.baseline.model.shear.modulus_abs_Pa(w)) << ','
      << io::csv_number(d.baseline.model.shear.phase_deg(w)) << ','
      << io::csv_number(d.extended.shear.modulus_abs_Pa(w)) << ','
      << io::csv_number(d.extended.shear.phase_deg(w)) << '\n';
  }
  return o.str();
}

std::string errors_line(const calibrate::ErrorSummary& e) {
  return "|G*| " + format_significant(e.Gstar_pct, 3) + " %, phase " + format_significant(e.phase_pct, 3) + " % (" + format_significant(e.phase_deg, 3) +
         " deg)";
}

std::string plain_cause(const std::string& id) {
  if (id == "missing_retardation_modes")
    return "the law's relaxation spectrum is too narrow for the material";
  if (id == "no_terminal_flow")
    return "the material does not flow at the lowest reduced frequencies (an elastic network)";
  if (id == "tts_vertical_shift")
    return "the isotherms do not superpose by a horizontal shift alone (thermorheologically "
           "complex)";
  if (id == "inertia")
    return "the instrument's inertia is left in the measured torque at the highest frequencies";
  if (id == "normal_shear_mismatch") return "shear and axial responses need separate chains";
  if (id == "replicate_inconsistency")
    return "replicate specimens disagree beyond their scatter (specimen or geometry, not the "
           "material)";
  if (id == "none") return "nothing significant: the law fits within the measurement noise";
  return "a structured misfit that no known cause explains";
}

std::string report_md(const Diagnosis& d, const DiagnoseRun& run) {
  std::ostringstream o;
  o << "# Diagnosis: " << (d.material.empty() ? std::string("material") : d.material)
    << " against a " << d.model_name << " law\n\n";
  o << "Data: " << run.data_description << ".\n\n";
  o << "Measurement noise (" << d.noise.source << "): " << format_significant(100 * std::expm1(d.noise.sigma_lnG), 3)
    << " % in |G*|, " << format_significant(d.noise.sigma_phase_rad / kDeg, 3) << " deg in phase; "
    << "resolution floor " << format_significant(100 * d.noise.resolution_lnG, 3) << " % and "
    << format_significant(d.noise.resolution_phase_rad / kDeg, 3) << " deg (" << d.noise.resolution_source
    << "; smaller residuals have no sign).\n\n";
  o << "## Finding\n\n";
  for (std::size_t i = 0; i < d.causes.size(); ++i) {
    const auto& c = d.causes[i];
    o << i + 1 << ". **" << c.id << "**: " << plain_cause(c.id) << ".\n";
    o << "   - where: " << c.where.text << "\n";
    if (!c.extension.empty()) o << "   - remedy: " << c.extension << "\n";
    if (c.id != "none" && c.id != "unexplained")
      o << "   - error " << errors_line(c.errors_before) << " -> " << errors_line(c.errors_after)
        << "; BIC gain " << format_significant(c.score, 3) << "\n";
    if (c.cv_done)
      o << "   - held-out temperatures (each predicted by the law fitted to the others): chi2 "
        << format_significant(c.cv_before, 4) << " -> " << format_significant(c.cv_after, 4) << " over "
        << c.cv_n << " points\n";
    o << "   - evidence: " << c.evidence << "\n";
  }
  o << "\n## Checks that need no model\n\n";
  for (const auto& l : d.checks.lines) o << "- " << l << "\n";
  o << "\n## Gain\n\n| | baseline | extended |\n|---|---|---|\n";
  o << "| law | " << d.baseline.model.describe() << " | " << d.extended.describe() << " |\n";
  o << "| parameters | " << d.baseline.quality.k << " | " << d.extended_quality.k << " |\n";
  o << "| mean error of abs(G*) (%) | " << format_significant(d.baseline.quality.errors.Gstar_pct, 3) << " | "
    << format_significant(d.extended_quality.errors.Gstar_pct, 3) << " |\n";
  o << "| mean error of phase (%) | " << format_significant(d.baseline.quality.errors.phase_pct, 3) << " | "
    << format_significant(d.extended_quality.errors.phase_pct, 3) << " |\n";
  o << "| mean error of phase (deg) | " << format_significant(d.baseline.quality.errors.phase_deg, 3) << " | "
    << format_significant(d.extended_quality.errors.phase_deg, 3) << " |\n";
  o << "| BIC | " << format_significant(d.baseline.quality.bic, 3) << " | " << format_significant(d.extended_quality.bic, 3) << " |\n";
  o << "| residuals | " << (d.baseline_residuals.within_noise ? "within noise" : "beyond noise")
    << " | " << (d.extended_residuals.within_noise ? "within noise" : "beyond noise") << " |\n\n";
  o << "Per temperature (mean |G*| error %, phase error deg, baseline -> extended):\n\n";
  for (const auto& t : d.per_temperature)
    o << "- " << format_significant(t.T_C, 3) << " C: " << format_significant(t.before.Gstar_pct, 3) << " % / " << format_significant(t.before.phase_deg, 3)
      << " deg -> " << format_significant(t.after.Gstar_pct, 3) << " % / " << format_significant(t.after.phase_deg, 3) << " deg\n";
  o << "\nErrors are seed 002's: mean relative error of |G*| and of the phase angle, and the mean "
       "phase error "
       "in degrees, against every measured point at its own temperature. The causes are ranked by "
       "the "
       "Bayesian information criterion, which charges every added parameter; a cause is named only "
       "when its "
       "model-free signature is in the data, its remedy removes most of the misfit, and the "
       "remedied law also predicts better the temperatures it was not fitted to (leave-one-"
       "isotherm-out cross-validation: both kinds of evidence must agree).\n";
  for (const auto& n : d.notes) o << "\nNote: " << n << "\n";
  o << "\nPlots: " << run.plot_note << ".\n";
  return o.str();
}

// ---- DEM baseline (--dem)

double arg_deg(std::complex<double> z) { return std::atan2(z.imag(), z.real()) / kDeg; }

// The scenario of --dem, read and checked before anything else is done (its [material] is not
// read: the law is the diagnosis').
Scenario read_dem_scenario(const std::string& path) {
  Scenario s;
  try {
    ScenarioReadOptions ro;
    ro.load_materials = false;
    s = read_scenario(path, ro);
  } catch (const Error& e) {
    throw Error("--dem " + path + ": " + e.what());
  }
  if (s.test.kind != TestKind::dsr && s.test.kind != TestKind::uniaxial)
    throw Error("--dem " + path + ": [test] kind = \"" + test_kind_name(s.test.kind) +
                "\" must be \"dsr\" (compared with the data's shear rows) or \"uniaxial\" "
                "(compared with their axial rows); creep and relaxation are not supported by "
                "diagnose");
  return s;
}

using calibrate::ModulusKind;

// The law part of the model's prediction for rows of `kind` at temperature group g, bT X*(aT w)
// (ExtendedModel::predict without replicate factors and the instrument's inertia): for shear rows
// the shear law; for axial rows beside shear rows the separate axial chain, or c times the shear
// law; for data with axial rows only, the law itself.
GKModel law_at(const ExtendedModel& m, std::size_t g, ModulusKind kind) {
  const double bT = m.vertical ? std::pow(10.0, m.log10_bT[g]) : 1.0;
  const double aT = std::pow(10.0, m.log10_aT[g]);
  if (kind == ModulusKind::axial && m.has_axial_rows)
    return (m.axial ? *m.axial : m.shear.scaled(m.axial_ratio)).scaled(bT).time_scaled(aT);
  return m.shear.scaled(bT).time_scaled(aT);
}

// The bond law of the DEM of model m in a test of `kind` at group g. A model with a separate axial
// chain (normal_shear_mismatch) takes seed 000's Model I in its direct form (the calibrated form,
// calibrate_model_I, replaces it when it succeeds): the normal chain from the macroscopic
// axial law E*, the tangential chains from the shear law G*, each k = X A / L delta with one delta
// (so k_t / k_n = G* / E*, about 1/3, where Model II takes alpha). Which chain a test loads is the
// packing's: on a cubic array torsion strains only the tangential chains of the vertical bonds
// and uniaxial loading only the normal ones, so the DEM is the law there; on a random packing both
// chains act in both tests, and the departure is the DEM's homogenisation error. Otherwise Model
// II: the law of the test's own rows in every bond (the scenario's alpha tangentially), which
// with one delta reproduces that law exactly (the identity); for axial rows it is c G*, so the
// uniaxial DEM's E*/G* is the fitted c, not a DEM prediction.
BondMaterial bond_at(const ExtendedModel& m, std::size_t g, ModulusKind kind, double delta,
                     double alpha) {
  if (m.axial)
    return BondMaterial{law_at(m, g, ModulusKind::axial), law_at(m, g, ModulusKind::shear), delta,
                        1.0};
  return BondMaterial{law_at(m, g, kind), std::nullopt, delta, alpha};
}

// "Model I (...)" or "Model II (...)": the bond_at rule in words.
std::string bonds_text(const ExtendedModel& m, ModulusKind kind, double alpha) {
  if (m.axial)
    return "Model I: normal chains from the axial law, tangential chains from the shear law";
  return std::string("Model II: the ") +
         (kind == ModulusKind::shear ? "shear law"
          : m.has_axial_rows ? "axial law c G* (c = " + format_significant(m.axial_ratio, 4) + ")"
                             : "law") +
         " in every bond, tangential = alpha " + format_significant(alpha, 3) + " x normal";
}

// Chosen physical frequencies of one isotherm: all distinct ones when there are at most n,
// else n log-spaced ones from the lowest to the highest.
std::vector<double> chosen_frequencies(std::vector<double> f, int n) {
  std::sort(f.begin(), f.end());
  f.erase(std::unique(f.begin(), f.end(),
                      [](double a, double b) { return std::abs(a / b - 1.0) < 1e-9; }),
          f.end());
  if (static_cast<int>(f.size()) <= n) return f;
  return log_spaced(f.front(), f.back(), n);
}

// r(f) = G*_DEM / G*_law, interpolated linearly in log f (ln|r| and arg r), held beyond the ends.
std::complex<double> ratio_at(const std::vector<double>& f,
                              const std::vector<std::complex<double>>& r, double x) {
  if (f.size() == 1 || x <= f.front()) return r.front();
  if (x >= f.back()) return r.back();
  const std::size_t i =
      static_cast<std::size_t>(std::upper_bound(f.begin(), f.end(), x) - f.begin());
  const double t = std::log(x / f[i - 1]) / std::log(f[i] / f[i - 1]);
  const std::complex<double> a = std::log(r[i - 1]), b = std::log(r[i]);
  return std::exp(a + t * (b - a));
}

// The reduced-frequency range [lo, hi] (Hz) of points under the model's own shifts.
std::pair<double, double> reduced_range(const ExtendedModel& m, const std::vector<DataPoint>& pts) {
  double lo = 1e300, hi = 0.0;
  for (const auto& p : pts) {
    const double fr =
        p.omega_rad_s / (2 * kPi) * std::pow(10.0, m.log10_aT[static_cast<std::size_t>(p.group)]);
    lo = std::min(lo, fr);
    hi = std::max(hi, fr);
  }
  return {lo, hi};
}

// The DEM over the data's shear points, isotherm by isotherm: `system_at(g, law)` is the DEM at
// temperature group g, `law` the model's shear law there (bT G*(aT w)); each point is read through
// r = G*_DEM / G*_law at up to per_T chosen physical frequencies (ratio_at), its DEM prediction the
// model's prediction with the law part times r. Fills the errors, per_temperature and solves of
// out.
void dem_points(const ExtendedModel& m, const std::vector<DataPoint>& shear, ModulusKind kind,
                int per_T, bool inertia,
                const std::function<DemSystem(std::size_t, const GKModel&)>& system_at,
                DemLawRun& out) {
  calibrate::ErrorAccumulator form, hom, tot;
  for (std::size_t g = 0; g < m.T_C.size(); ++g) {
    std::vector<const DataPoint*> pts;
    std::vector<double> fs;
    for (const auto& p : shear)
      if (static_cast<std::size_t>(p.group) == g) {
        pts.push_back(&p);
        fs.push_back(p.omega_rad_s / (2 * kPi));
      }
    if (pts.empty()) continue;
    const GKModel law = law_at(m, g, kind);
    const DemSystem sys = system_at(g, law);
    const std::vector<double> f = chosen_frequencies(fs, per_T);
    std::vector<std::complex<double>> r;
    for (double x : f) {
      const FrequencyPoint fp = frequency_point_exact(sys, x, inertia);
      r.push_back(std::polar(fp.modulus_Pa, fp.phase_deg * kDeg) / law.modulus(omega_from_hz(x)));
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
                      ModulusKind kind, int per_T) {
  const auto t0 = std::chrono::steady_clock::now();
  DemLawRun out;
  out.law = m.describe();
  const std::size_t ref = static_cast<std::size_t>(m.ref_group);
  const GKModel law_ref = law_at(m, ref, kind);
  // delta: one quasi-static solve at the geometric mean of the reduced frequency range.
  const auto [lo, hi] = reduced_range(m, points);
  const double f_mid = std::sqrt(lo * hi);
  if (!m.axial) {
    const DeltaCalibration dc = calibrate_delta(specimen, law_ref, alpha, so, {f_mid});
    out.delta = dc.delta;
    out.delta_spread = dc.spread;
  } else {  // Model I: the same rule, delta = |X*_law| / |X*_DEM(delta = 1)|
    const DemSystem sys(specimen, BondMaterials(bond_at(m, ref, kind, 1.0, alpha)), so);
    const FrequencyPoint fp = frequency_point_exact(sys, f_mid, false);
    out.delta = law_ref.modulus_abs_Pa(omega_from_hz(f_mid)) / fp.modulus_Pa;
  }
  out.solves = 1;
  dem_points(
      m, points, kind, per_T, inertia,
      [&](std::size_t g, const GKModel&) {
        return DemSystem(specimen, BondMaterials(bond_at(m, g, kind, out.delta, alpha)), so);
      },
      out);
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

// Where the aggregate volume fraction of the aggregate-phase DEM comes from.
struct AggregateChoice {
  double fraction = 0.85;
  unsigned seed = 1;
  std::string source = "default";
};

// The option, else the scenario's phase "aggregate" (fraction and seed), else 0.85: the aggregate
// share of a dense-graded asphalt mixture (voids in the mineral aggregate, binder and air, are
// 13-16 % of its volume), the material whose stone skeleton gives a plateau. It lies far above the
// site-percolation threshold of both packings vedem builds (simple cubic 0.31, random sphere
// packings 0.2-0.3), and it matters beyond connectivity: bonded spheres without rolling
// resistance need a skeleton coordination of about 4 to be rigid, and near that the skeleton
// deforms far from affinely, so the mastic, where it is stiff, stiffens it (measured: on a
// 300-particle random packing the quasi-static two-phase DEM departs from G_e + G*_L by up to 28 %
// at 0.5, 15 % at 0.7 and 6 % at 0.85, where the mastic calibration takes it to 0.5 %). Whether
// the skeleton is rigid is measured, not assumed (c at two frequencies, dem_aggregate_run).
AggregateChoice aggregate_choice(const Scenario& sc, const std::optional<double>& option) {
  AggregateChoice c;
  for (const auto& ph : sc.specimen.phases)
    if (ph.name == "aggregate") {
      c.fraction = ph.volume_fraction;
      c.seed = ph.seed;
      c.source = "scenario [[specimen.phases]] aggregate";
    }
  if (option) {
    c.fraction = *option;
    c.source = "--dem-aggregate-fraction";
  }
  return c;
}

// The elastic aggregate phase of a solid extended law (diagnose_run.hpp, DemAggregateRun).
DemAggregateRun dem_aggregate_run(const Specimen& specimen, const SystemOptions& so, double alpha,
                                  bool inertia, const ExtendedModel& m,
                                  const std::vector<DataPoint>& shear, int per_T,
                                  const AggregateChoice& choice) {
  const auto t0 = std::chrono::steady_clock::now();
  DemAggregateRun a;
  a.volume_fraction = choice.fraction;
  a.fraction_source = choice.source;
  a.seed = choice.seed;
  a.run.law = "liquid mastic law in every bond + an elastic aggregate skeleton (" + m.describe() +
              " at the macro level)";
  // 1. G*_ext = G_e + G*_L exactly: the Prony series of the solid law without its equilibrium
  // modulus is a liquid (positive relaxation strengths, no plateau), converted back to GK.
  a.G_e_Pa = m.shear.equilibrium_modulus_Pa();
  const PronySeries prony = to_prony(m.shear);
  const GKModel L0 = to_gk(PronySeries{0.0, prony.elements});
  a.mastic_law = L0;
  const auto [lo, hi] = reduced_range(m, shear);
  // The calibration grid: 4 reduced frequencies per decade over the data's range (Hz).
  const std::vector<double> grid =
      log_spaced(lo, hi, std::max(2, static_cast<int>(std::ceil(4.0 * std::log10(hi / lo))) + 1));
  {
    calibrate::ErrorAccumulator dec;
    for (double f : grid) {
      const double w = omega_from_hz(f);
      const std::complex<double> x = m.shear.modulus(w), y = a.G_e_Pa + L0.modulus(w);
      dec.add(std::abs(x), std::abs(y), arg_deg(x), arg_deg(y));
    }
    a.decomposition = dec.summary();
  }
  // 2. The two-phase specimen.
  Specimen two = specimen;
  assign_phases_random(two, {"mastic", "aggregate"}, {1.0 - choice.fraction, choice.fraction},
                       choice.seed);
  a.volume_fraction_achieved = phase_volume_fractions(two).at(1);
  for (const auto& p : two.particles) a.aggregate_particles += p.phase == 1 ? 1 : 0;
  for (const auto& b : two.bonds)
    a.skeleton_bonds += two.particles[static_cast<std::size_t>(b.i)].phase == 1 &&
                                two.particles[static_cast<std::size_t>(b.j)].phase == 1
                            ? 1
                            : 0;
  a.skeleton_coordination =
      a.aggregate_particles > 0 ? 2.0 * a.skeleton_bonds / a.aggregate_particles : 0.0;
  // delta of the mastic law: one law in every bond (the identity makes it law independent).
  // Everything below is at bT = 1 and reduced frequency (every law scales with bT alike).
  const DeltaCalibration dc = calibrate_delta(specimen, L0, alpha, so, {std::sqrt(lo * hi)});
  a.run.delta = dc.delta;
  a.run.delta_spread = dc.spread;
  a.run.solves = 1;
  // mastic-mastic and mastic-aggregate bonds carry L; aggregate-aggregate bonds carry L in parallel
  // with the skeleton spring E (the mastic film between two stones and their elastic contact).
  auto system = [&](const GKModel& mastic, const GKModel& skeleton) {
    BondMaterials bm;
    bm.set(0, 0, BondMaterial{mastic, std::nullopt, dc.delta, alpha});
    bm.set(0, 1, BondMaterial{mastic, std::nullopt, dc.delta, alpha});
    bm.set(1, 1, BondMaterial{skeleton, std::nullopt, dc.delta, alpha});
    return DemSystem(two, bm, so);
  };
  auto quasi_static = [&](const DemSystem& sys, double f) {
    const FrequencyPoint fp = frequency_point_exact(sys, f, false);
    ++a.run.solves;
    return std::polar(fp.modulus_Pa, fp.phase_deg * kDeg);
  };
  // 3. The plateau coefficient c, by linearity: the quasi-static DEM at a frequency so low that the
  // liquid mastic carries at most 1e-6 of the plateau (|G*_L| ~ w eta_0 there), with E = G_e,
  // is c G_e. A rigid skeleton gives the same c a hundred times lower still; a floppy one is held
  // only by the mastic, whose stiffness falls with w, so c falls with it.
  double w0 = omega_from_hz(lo) / 100.0;
  for (int i = 0; i < 60 && std::abs(L0.modulus(w0)) > 1e-6 * a.G_e_Pa; ++i) w0 /= 10.0;
  a.calibration_freq_Hz = w0 / (2 * kPi);
  {
    const DemSystem sys = system(L0, with_parallel_spring(L0, a.G_e_Pa));
    a.c = quasi_static(sys, a.calibration_freq_Hz).real() / a.G_e_Pa;
    a.c_check = quasi_static(sys, a.calibration_freq_Hz / 100.0).real() / a.G_e_Pa;
  }
  a.percolates = std::isfinite(a.c) && a.c > 0.0 && std::abs(a.c_check / a.c - 1.0) <= 1e-3;
  if (!a.percolates) {
    a.reason = "the aggregate skeleton does not carry a plateau at volume fraction " +
               format_significant(a.volume_fraction_achieved, 3) + " (" + choice.source +
               "): the quasi-static DEM with the skeleton spring E = G_e gives c = " +
               format_significant(a.c, 3) + " at " + format_significant(a.calibration_freq_Hz, 3) +
               " Hz and " + format_significant(a.c_check, 3) +
               " a hundred times lower (a rigid skeleton gives the same c at both); the skeleton "
               "has " +
               std::to_string(a.skeleton_bonds) + " bonds among " +
               std::to_string(a.aggregate_particles) + " aggregate particles (coordination " +
               format_significant(a.skeleton_coordination, 3) +
               "; bonded spheres without rolling resistance need about 4 to be rigid); a larger "
               "aggregate fraction (--dem-aggregate-fraction) may percolate";
    a.run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return a;
  }
  a.E_a_Pa = a.G_e_Pa / a.c;
  // 4. The mastic law in the composite. With L = L0 the two-phase DEM is G_e + G*_L only at the
  // ends of the spectrum: where the mastic is stiff it holds the skeleton's non-affine (floppy)
  // modes, so the skeleton adds more than c E_a (the interaction, reported). The mastic law is
  // then calibrated in the composite, as delta is for one phase: L_k+1 = GK fit (calibrate fit_gk,
  // liquid) of L_k + (G*_ext - G*_DEM,k) on the grid, while that lowers the largest relative
  // mismatch |G*_DEM / G*_ext - 1|, at most kMaxIterations times.
  constexpr int kMaxIterations = 6;
  auto mismatch = [&](const GKModel& L, std::vector<std::complex<double>>* dem,
                      calibrate::ErrorSummary* e) {
    const DemSystem sys = system(L, with_parallel_spring(L, a.E_a_Pa));
    calibrate::ErrorAccumulator acc;
    double worst = 0.0;
    dem->clear();
    for (double f : grid) {
      const std::complex<double> x = m.shear.modulus(omega_from_hz(f)), y = quasi_static(sys, f);
      dem->push_back(y);
      acc.add(std::abs(x), std::abs(y), arg_deg(x), arg_deg(y));
      worst = std::max(worst, std::abs(y / x - 1.0));
    }
    *e = acc.summary();
    return worst;
  };
  GKModel L = L0;
  std::vector<std::complex<double>> dem;
  double worst = mismatch(L, &dem, &a.interaction);
  a.mastic_calibration = a.interaction;
  a.mastic_iterations = 0;
  for (int it = 0; it < kMaxIterations; ++it) {
    std::vector<calibrate::MasterPoint> target;
    bool valid = true;
    for (std::size_t i = 0; i < grid.size() && valid; ++i) {
      const double w = omega_from_hz(grid[i]);
      const std::complex<double> t = L.modulus(w) + m.shear.modulus(w) - dem[i];
      const double ph = arg_deg(t);
      valid = std::abs(t) > 0.0 && ph > 0.0 && ph <= 90.0;
      target.push_back({w, std::abs(t), ph});
    }
    if (!valid) {
      a.mastic_note =
          "stopped: the corrected mastic modulus left the passive range (phase "
          "outside (0, 90] deg) at iteration " +
          std::to_string(it + 1);
      break;
    }
    const calibrate::ModelFit fit =
        calibrate::fit_gk(target, calibrate::selection_grid_limit(target, 0));
    std::vector<std::complex<double>> dem_next;
    calibrate::ErrorSummary e_next;
    const double worst_next = mismatch(fit.model, &dem_next, &e_next);
    if (!(worst_next < worst)) {
      a.mastic_note = "stopped at iteration " + std::to_string(it + 1) +
                      ": the largest mismatch would not fall (" + format_significant(worst, 3) +
                      " -> " + format_significant(worst_next, 3) + ")";
      break;
    }
    L = fit.model;
    dem = std::move(dem_next);
    worst = worst_next;
    a.mastic_calibration = e_next;
    a.mastic_iterations = it + 1;
  }
  if (a.mastic_note.empty())
    a.mastic_note = std::to_string(a.mastic_iterations) + " iterations (the most allowed)";
  a.mastic_law = L;
  const GKModel skeleton = with_parallel_spring(L, a.E_a_Pa);
  a.skeleton_law = skeleton;
  // 5. The two-phase DEM at every isotherm: both laws shifted by the extended law's aT (and bT:
  // the extended law's plateau is bT G_e).
  dem_points(
      m, shear, ModulusKind::shear, per_T, inertia,
      [&](std::size_t g, const GKModel&) {
        const double bT = m.vertical ? std::pow(10.0, m.log10_bT[g]) : 1.0;
        const double aT = std::pow(10.0, m.log10_aT[g]);
        return system(L.scaled(bT).time_scaled(aT), skeleton.scaled(bT).time_scaled(aT));
      },
      a.run);
  a.done = true;
  a.run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return a;
}

// The scenario's time-domain integrator against the exact answer on the baseline's Tref isotherm.
DemIntegrationCheck integration_check(const Scenario& sc, const Specimen& specimen,
                                      const SystemOptions& so, double alpha, const ExtendedModel& m,
                                      double delta, const std::vector<DataPoint>& points,
                                      ModulusKind kind) {
  DemIntegrationCheck c;
  if (sc.integrator.kind == IntegratorKind::frequency) {
    c.integrator = "frequency";
    c.reason =
        "frequency-domain integrator: exact (the steady state is solved for, no time stepping, no "
        "signal "
        "to read)";
    return c;
  }
  const auto t0 = std::chrono::steady_clock::now();
  c.integrator = sc.integrator.kind == IntegratorKind::cvode ? "cvode" : "explicit";
  const std::size_t ref = static_cast<std::size_t>(m.ref_group);
  std::vector<double> fs;
  for (const auto& p : points)
    if (static_cast<std::size_t>(p.group) == ref) fs.push_back(p.omega_rad_s / (2 * kPi));
  if (fs.empty()) {
    c.reason = std::string("no ") + calibrate::modulus_kind_name(kind) +
               " points on the reference isotherm";
    return c;
  }
  std::sort(fs.begin(), fs.end());
  c.freq_Hz = {fs.front()};
  if (fs.back() > fs.front() * (1 + 1e-9)) c.freq_Hz.push_back(fs.back());
  const DemSystem sys(specimen, BondMaterials(bond_at(m, ref, kind, delta, alpha)), so);
  DynamicTestOptions dyn;
  dyn.strain = sc.test.strain;
  dyn.ramp_cycles = sc.test.ramp_cycles;
  dyn.steady_cycles = sc.test.cycles;
  dyn.fit_cycles = std::max(1, std::min(2, sc.test.cycles - 1));
  dyn.samples_per_cycle = sc.test.samples_per_cycle;
  dyn.validate();
  const IntegratorFactory make = integrator_factory(sc.integrator, sc.test.strain);
  calibrate::ErrorAccumulator acc;
  for (double f : c.freq_Hz) {
    const FrequencyPoint exact = frequency_point_exact(sys, f, sc.integrator.inertia);
    const FrequencyPoint td = frequency_point_time(sys, f, dyn, make);
    acc.add(exact.modulus_Pa, td.modulus_Pa, exact.phase_deg, td.phase_deg);
    c.max_cycle_amplitude_change =
        std::max(c.max_cycle_amplitude_change, std::abs(td.cycle_amplitude_change));
    c.max_cycle_phase_change_deg =
        std::max(c.max_cycle_phase_change_deg, std::abs(td.cycle_phase_change_deg));
  }
  c.error = acc.summary();
  c.measured = true;
  c.reason = c.integrator +
             " vs the frequency-domain answer at the lowest and highest frequency of the " +
             format_value(m.T_C[ref]) + " C isotherm (baseline law)";
  c.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

// A Maxwell law whose complex modulus at w is z (phase in (0, 90) deg): 1/z = 1/E + 1/(i w C),
// E = |z| / cos(phi), C = |z| / (w sin(phi)). Empty outside that range (no passive Maxwell law).
std::optional<GKModel> maxwell_with(std::complex<double> z, double w) {
  const double phi = std::atan2(z.imag(), z.real());
  if (!(phi > 0.0 && phi < kPi / 2) || !(std::abs(z) > 0.0)) return std::nullopt;
  return GKModel::maxwell(std::abs(z) / std::cos(phi), std::abs(z) / (w * std::sin(phi)));
}

// Model I bonds calibrated on one specimen (diagnose_run.hpp, ModelICalibration): contact laws
// N (normal) and T (tangential) such that the quasi-static DEM gives the model's shear law in
// torsion and its axial law in axial loading, on a grid of 4 reduced frequencies per decade over
// the range of all rows. The DEM's moduli are homogeneous of degree 1 in the bond moduli (n, t) and
// depend on rho = t / n alone otherwise, so at each frequency a secant iteration on the complex
// rho solves G*_DEM / E*_DEM = G*_law / E*_law (each evaluation one torsion and one axial solve
// with Maxwell bonds that have the moduli n, t at that frequency), then n and t are scaled by
// E*_law / E*_DEM. N and T are the GK fits (calibrate fit_gk, liquid) to the n and t so found.
ModelICalibration calibrate_model_I(const Specimen& specimen, const SystemOptions& so_in,
                                    const ExtendedModel& m, const std::vector<DataPoint>& points) {
  const auto t0 = std::chrono::steady_clock::now();
  ModelICalibration c;
  SystemOptions so_t = so_in, so_a = so_in;
  so_t.mode = PlateMode::torsion;
  so_a.mode = PlateMode::axial;
  const auto [lo, hi] = reduced_range(m, points);
  const std::vector<double> grid =
      log_spaced(lo, hi, std::max(2, static_cast<int>(std::ceil(4.0 * std::log10(hi / lo))) + 1));
  auto moduli = [&](const GKModel& N, const GKModel& T, double f) {
    const BondMaterials bm(BondMaterial{N, T, 1.0, 1.0});
    const FrequencyPoint a = frequency_point_exact(DemSystem(specimen, bm, so_t), f, false);
    const FrequencyPoint b = frequency_point_exact(DemSystem(specimen, bm, so_a), f, false);
    c.solves += 2;
    return std::make_pair(std::polar(a.modulus_Pa, a.phase_deg * kDeg),
                          std::polar(b.modulus_Pa, b.phase_deg * kDeg));
  };
  std::vector<calibrate::MasterPoint> pn, pt;
  std::complex<double> rho_prev = 0.0;
  c.alpha_min = 1e300;
  for (double f : grid) {
    const double w = omega_from_hz(f);
    const std::complex<double> Gt = m.shear.modulus(w), Et = m.axial->modulus(w), target = Gt / Et;
    // h(rho) = G*_DEM / E*_DEM - target with n = E*_law, t = rho E*_law; nullopt: not passive.
    std::pair<std::complex<double>, std::complex<double>> last;
    auto h = [&](std::complex<double> rho) -> std::optional<std::complex<double>> {
      const auto N = maxwell_with(Et, w), T = maxwell_with(rho * Et, w);
      if (!N || !T) return std::nullopt;
      last = moduli(*N, *T, f);
      return last.first / last.second - target;
    };
    // Start from the last frequency's ratio, else from t = G*_law (both bonds then passive).
    std::complex<double> r0 = rho_prev == 0.0 ? target : rho_prev;
    std::optional<std::complex<double>> h0 = h(r0);
    if (!h0 && r0 != target) h0 = h(r0 = target);
    if (!h0) {
      c.note = "the starting bond moduli at " + format_significant(f, 3) + " Hz are not passive";
      break;
    }
    std::complex<double> r1 = r0 * target / (*h0 + target);  // a fixed-point step to start
    bool ok = false;
    for (int it = 0; it < 40; ++it) {
      const std::optional<std::complex<double>> h1 = h(r1);
      if (!h1) break;
      // 1e-8: far below the GK fits to the bond moduli that follow (~1e-4 relative).
      if (std::abs(*h1) <= 1e-8 * std::abs(target)) {
        ok = true;
        break;
      }
      // The secant step, halved while it would make the tangential bond non-passive.
      std::complex<double> step = *h1 * (r1 - r0) / (*h1 - *h0);
      for (int k = 0; k < 30 && !maxwell_with((r1 - step) * Et, w); ++k) step *= 0.5;
      r0 = r1;
      h0 = h1;
      r1 = r1 - step;
    }
    if (!ok) {
      // What the packing can carry: |G*/E*| of the DEM with tangential bonds 1e-3 of the normal
      // ones and with equal ones (real ratios keep both bonds passive).
      const double lo_ratio = h(1e-3) ? std::abs(last.first / last.second) : 0.0;
      const double hi_ratio = h(1.0) ? std::abs(last.first / last.second) : 0.0;
      c.note = "no passive bond moduli (phase 0-90 deg) reproduce G*/E* = " +
               format_significant(std::abs(target), 3) + " at " +
               format_significant(arg_deg(target), 3) + " deg (phase of G* minus phase of E*) at " +
               format_significant(f, 3) +
               " Hz (reduced): with passive Maxwell bonds this packing gives |G*/E*| = " +
               format_significant(lo_ratio, 3) + " (tangential 1e-3 x normal) to " +
               format_significant(hi_ratio, 3) +
               " (equal) (an unconfined isotropic material with a positive bulk modulus has "
               "|G/E| >= 1/3)";
      break;
    }
    const std::complex<double> k = Et / last.second, n = k * Et, t = k * r1 * Et;
    const double pn_deg = arg_deg(n), pt_deg = arg_deg(t);
    if (!(pn_deg > 0.0 && pn_deg <= 90.0 && pt_deg > 0.0 && pt_deg <= 90.0)) {
      c.note = "the calibrated bond moduli at " + format_significant(f, 3) +
               " Hz (reduced) are not passive (normal " + format_significant(pn_deg, 3) +
               " deg, tangential " + format_significant(pt_deg, 3) + " deg)";
      break;
    }
    pn.push_back({w, std::abs(n), pn_deg});
    pt.push_back({w, std::abs(t), pt_deg});
    c.alpha_min = std::min(c.alpha_min, std::abs(t / n));
    c.alpha_max = std::max(c.alpha_max, std::abs(t / n));
    rho_prev = r1;
  }
  c.grid_points = static_cast<int>(grid.size());
  if (pn.size() == grid.size()) {
    const calibrate::ModelFit fn = calibrate::fit_gk(pn, calibrate::selection_grid_limit(pn, 0));
    const calibrate::ModelFit ft = calibrate::fit_gk(pt, calibrate::selection_grid_limit(pt, 0));
    c.normal = fn.model;
    c.tangential = ft.model;
    c.normal_fit = fn.errors;
    c.tangential_fit = ft.errors;
    calibrate::ErrorAccumulator es, ea;
    for (double f : grid) {
      const double w = omega_from_hz(f);
      const auto [G, E] = moduli(c.normal, c.tangential, f);
      const std::complex<double> Gt = m.shear.modulus(w), Et = m.axial->modulus(w);
      es.add(std::abs(Gt), std::abs(G), arg_deg(Gt), arg_deg(G));
      ea.add(std::abs(Et), std::abs(E), arg_deg(Et), arg_deg(E));
    }
    c.shear = es.summary();
    c.axial = ea.summary();
    c.done = true;
    c.note = "calibrated at " + std::to_string(c.grid_points) + " reduced frequencies";
  }
  c.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

DemDiagnosis run_dem(const Scenario& sc, const std::string& path, const Diagnosis& d, int per_T,
                     const std::optional<double>& aggregate_fraction,
                     const std::function<void(const std::string&)>& progress) {
  DemDiagnosis out;
  out.scenario = path;
  out.axial = sc.test.kind == TestKind::uniaxial;
  const ModulusKind kind = out.axial ? ModulusKind::axial : ModulusKind::shear;
  std::vector<DataPoint> shear;  // the rows of this test's kind
  for (const auto& p : d.points)
    if (p.kind == kind) shear.push_back(p);
  if (shear.empty())
    throw Error("--dem " + path +
                (out.axial
                     ? ": a uniaxial scenario is compared with the data's axial rows (Estar_Pa), "
                       "and the data have none; give a dsr scenario for shear rows"
                     : ": a dsr scenario is compared with the data's shear rows (Gstar_Pa), and "
                       "the data have none; give a uniaxial scenario for axial rows"));
  out.alpha = sc.material.law.alpha_source == "scenario" ? sc.material.law.alpha : 1.0;
  out.inertia = sc.integrator.inertia;
  if (progress) progress("vedem diagnose: building the specimen of " + path + " ...");
  const BuiltSpecimen built = build_specimen(sc);
  out.particles = built.specimen.particles.size();
  SystemOptions so = make_system_options(sc);
  so.drive = PlateDrive::prescribed;
  if (progress)
    progress("vedem diagnose: DEM of the baseline law on " + std::to_string(out.particles) +
             " particles ...");
  out.baseline =
      dem_law_run(built.specimen, so, out.alpha, out.inertia, d.baseline.model, shear, kind, per_T);
  out.bonds_baseline = bonds_text(d.baseline.model, kind, out.alpha);
  if (progress) progress("vedem diagnose: DEM of the extended law ...");
  out.extended =
      dem_law_run(built.specimen, so, out.alpha, out.inertia, d.extended, shear, kind, per_T);
  out.bonds_extended = bonds_text(d.extended, kind, out.alpha);
  if (d.extended.axial) {
    // Model I calibrated on this specimen; the direct mapping's run is kept beside it.
    if (progress)
      progress("vedem diagnose: Model I bonds calibrated on the specimen (torsion and axial) ...");
    out.model_I = calibrate_model_I(built.specimen, so, d.extended, d.points);
    if (out.model_I->done) {
      const auto t0 = std::chrono::steady_clock::now();
      DemLawRun r;
      r.law = d.extended.describe();
      r.delta = 1.0;
      r.solves = out.model_I->solves;
      const ExtendedModel& m = d.extended;
      const ModelICalibration& mc = *out.model_I;
      dem_points(
          m, shear, kind, per_T, out.inertia,
          [&](std::size_t g, const GKModel&) {
            const double bT = m.vertical ? std::pow(10.0, m.log10_bT[g]) : 1.0;
            const double aT = std::pow(10.0, m.log10_aT[g]);
            return DemSystem(
                built.specimen,
                BondMaterials(BondMaterial{mc.normal.scaled(bT).time_scaled(aT),
                                           mc.tangential.scaled(bT).time_scaled(aT), 1.0, 1.0}),
                so);
          },
          r);
      r.wall_s =
          mc.wall_s + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      out.extended_direct = std::move(out.extended);
      out.extended = std::move(r);
      out.bonds_extended =
          "Model I calibrated on this specimen: normal and tangential bond laws (delta 1) that "
          "make its quasi-static DEM the shear law in torsion and the axial law in axial loading";
    }
  }
  if (d.extended.shear.is_solid() && !out.axial) {
    const AggregateChoice ac = aggregate_choice(sc, aggregate_fraction);
    if (progress)
      progress(
          "vedem diagnose: DEM of the liquid mastic law with an elastic aggregate skeleton "
          "(volume fraction " +
          format_significant(ac.fraction, 3) + ", " + ac.source + ") ...");
    out.aggregate =
        dem_aggregate_run(built.specimen, so, out.alpha, out.inertia, d.extended, shear, per_T, ac);
  }
  if (sc.integrator.kind != IntegratorKind::frequency && progress)
    progress("vedem diagnose: time-domain integration check ...");
  out.integration = integration_check(sc, built.specimen, so, out.alpha, d.baseline.model,
                                      out.baseline.delta, shear, kind);
  return out;
}

json dem_law_json(const DemLawRun& r) {
  json j;
  j["law"] = r.law;
  j["delta"] = r.delta;
  j["delta_spread"] = r.delta_spread;
  j["solves"] = r.solves;
  j["seconds"] = r.wall_s;
  j["errors"] = errors_json(r.dem_vs_data);
  j["model_form"] = errors_json(r.model_form);
  j["dem_homogenisation"] = errors_json(r.dem_vs_law);
  j["per_temperature"] = json::array();
  for (const auto& t : r.per_temperature)
    j["per_temperature"].push_back({{"T_C", t.T_C},
                                    {"law_vs_data", errors_json(t.law_vs_data)},
                                    {"dem_vs_data", errors_json(t.dem_vs_data)},
                                    {"dem_vs_law", errors_json(t.dem_vs_law)}});
  return j;
}

json dem_json(const DemDiagnosis& dm, int per_T) {
  json j;
  j["scenario"] = dm.scenario;
  j["test"] = dm.axial ? "uniaxial" : "dsr";
  j["rows"] = dm.axial ? "axial" : "shear";
  j["particles"] = dm.particles;
  j["alpha"] = dm.alpha;
  j["inertia"] = dm.inertia;
  j["delta"] = dm.baseline.delta;
  j["bonds"] = {{"baseline", dm.bonds_baseline}, {"extended", dm.bonds_extended}};
  const std::string X = dm.axial ? "E*" : "G*";
  j["frequencies"] = "per isotherm up to " + std::to_string(per_T) +
                     " log-spaced physical frequencies of its " + (dm.axial ? "axial" : "shear") +
                     " points (all when fewer), each point read through " + X + "_DEM / " + X +
                     "_law interpolated in log f";
  j["baseline"] = dem_law_json(dm.baseline);
  j["extended"] = dem_law_json(dm.extended);
  if (dm.model_I) {
    const ModelICalibration& c = *dm.model_I;
    json x = {{"done", c.done},
              {"note", c.note},
              {"grid_points", c.grid_points},
              {"solves", c.solves},
              {"seconds", c.wall_s}};
    if (c.done) {
      x["normal_law"] = law_json(c.normal);
      x["tangential_law"] = law_json(c.tangential);
      x["normal_fit"] = errors_json(c.normal_fit);
      x["tangential_fit"] = errors_json(c.tangential_fit);
      x["alpha_min"] = c.alpha_min;
      x["alpha_max"] = c.alpha_max;
      x["torsion_vs_shear_law"] = errors_json(c.shear);
      x["axial_vs_axial_law"] = errors_json(c.axial);
    }
    j["model_I_calibration"] = x;
  }
  if (dm.extended_direct) j["extended_model_I_direct"] = dem_law_json(*dm.extended_direct);
  const auto& ic = dm.integration;
  json integ = {{"integrator", ic.integrator}, {"measured", ic.measured}, {"reason", ic.reason}};
  json signal;
  if (ic.measured) {
    integ["freq_Hz"] = ic.freq_Hz;
    integ["errors"] = errors_json(ic.error);
    integ["seconds"] = ic.wall_s;
    signal = {{"measured", true},
              {"max_cycle_amplitude_change_pct", 100.0 * ic.max_cycle_amplitude_change},
              {"max_cycle_phase_change_deg", ic.max_cycle_phase_change_deg},
              {"how", "change between the last two single cycles of the time-domain runs"}};
  } else {
    integ["errors"] = errors_json(calibrate::ErrorSummary{});
    signal = {{"measured", false},
              {"how", "not measured: the frequency-domain solver reads no signal"}};
  }
  j["budget"] = {
      {"units", "seed 002 errors: mean relative |G*| %, mean relative phase %, mean phase deg"},
      {"model_form", errors_json(dm.baseline.model_form)},
      {"dem_homogenisation", errors_json(dm.baseline.dem_vs_law)},
      {"integration", integ},
      {"signal_reading", signal},
      {"total", errors_json(dm.baseline.dem_vs_data)}};
  const auto& b = dm.baseline.dem_vs_data;
  const auto& e = dm.extended.dem_vs_data;
  j["gain"] = {{"Gstar_pct", {{"before", b.Gstar_pct}, {"after", e.Gstar_pct}}},
               {"phase_pct", {{"before", b.phase_pct}, {"after", e.phase_pct}}},
               {"phase_deg", {{"before", b.phase_deg}, {"after", e.phase_deg}}}};
  if (dm.aggregate) {
    const DemAggregateRun& a = *dm.aggregate;
    json x;
    x["done"] = a.done;
    x["percolates"] = a.percolates;
    if (!a.done) x["reason"] = a.reason;
    x["design"] =
        "liquid mastic law L (from L0 = extended law - G_e, exact Prony decomposition, calibrated "
        "in the composite) in mastic-mastic and mastic-aggregate bonds; L in parallel with an "
        "elastic spring E_a in aggregate-aggregate bonds; E_a = G_e / c, c the quasi-static "
        "plateau per Pa of skeleton spring";
    x["volume_fraction"] = a.volume_fraction;
    x["volume_fraction_achieved"] = a.volume_fraction_achieved;
    x["fraction_source"] = a.fraction_source;
    x["seed"] = a.seed;
    x["aggregate_particles"] = a.aggregate_particles;
    x["skeleton_bonds"] = a.skeleton_bonds;
    x["skeleton_coordination"] = a.skeleton_coordination;
    x["G_e_Pa"] = a.G_e_Pa;
    x["mastic_law"] = law_json(a.mastic_law);
    x["decomposition"] = errors_json(a.decomposition);
    x["interaction"] = errors_json(a.interaction);
    x["mastic_calibration"] = {{"iterations", a.mastic_iterations},
                               {"note", a.mastic_note},
                               {"errors", errors_json(a.mastic_calibration)}};
    x["calibration_freq_Hz"] = a.calibration_freq_Hz;
    x["c"] = a.c;
    x["c_at_freq_over_100"] = a.c_check;
    x["E_a_Pa"] = a.done ? json(a.E_a_Pa) : json(nullptr);
    if (a.done) x["skeleton_bond_law"] = law_json(a.skeleton_law);
    const json r = dem_law_json(a.run);
    for (auto it = r.begin(); it != r.end(); ++it) x[it.key()] = it.value();
    if (!a.done) {
      x.erase("errors");
      x.erase("model_form");
      x.erase("dem_homogenisation");
      x.erase("per_temperature");
    }
    j["extended_aggregate"] = x;
    if (a.done) {
      const auto& g = a.run.dem_vs_data;
      j["gain"]["Gstar_pct"]["aggregate_phase"] = g.Gstar_pct;
      j["gain"]["phase_pct"]["aggregate_phase"] = g.phase_pct;
      j["gain"]["phase_deg"]["aggregate_phase"] = g.phase_deg;
    }
  }
  return j;
}

// The error budget of the DEM baseline as a table for its plot: one row per part, |G*| % and
// phase deg (seed 002 mean errors; signal reading: the change between the last two cycles, in %
// of the amplitude and deg), and the value as a label ("0" exact, "n/a" not measured).
std::string budget_csv(const DemDiagnosis& dm) {
  std::ostringstream o;
  o << "index,part,Gstar_pct,phase_deg,Gstar_label,phase_label\n";
  int i = 0;
  auto row = [&](const std::string& part, double g, double p, const std::string& lg, const std::string& lp) {
    o << i++ << ',' << part << ',' << io::csv_number(g) << ',' << io::csv_number(p) << ',' << lg << ',' << lp
      << '\n';
  };
  auto lab = [](double v) { return v == 0.0 ? std::string("0") : format_significant(v, 3); };
  const auto& b = dm.baseline;
  row("model form", b.model_form.Gstar_pct, b.model_form.phase_deg, lab(b.model_form.Gstar_pct),
      lab(b.model_form.phase_deg));
  row("DEM homogenisation", b.dem_vs_law.Gstar_pct, b.dem_vs_law.phase_deg, lab(b.dem_vs_law.Gstar_pct),
      lab(b.dem_vs_law.phase_deg));
  const auto& ic = dm.integration;
  if (ic.measured) {
    row("integration (" + ic.integrator + ")", ic.error.Gstar_pct, ic.error.phase_deg, lab(ic.error.Gstar_pct),
        lab(ic.error.phase_deg));
    row("signal reading", 100.0 * ic.max_cycle_amplitude_change, ic.max_cycle_phase_change_deg,
        lab(100.0 * ic.max_cycle_amplitude_change), lab(ic.max_cycle_phase_change_deg));
  } else {
    row("integration (exact)", 0.0, 0.0, "0", "0");
    row("signal reading", 0.0, 0.0, "n/a", "n/a");
  }
  row("total (DEM vs data)", b.dem_vs_data.Gstar_pct, b.dem_vs_data.phase_deg, lab(b.dem_vs_data.Gstar_pct),
      lab(b.dem_vs_data.phase_deg));
  return o.str();
}

// The budget as two bar charts on a log scale (|G*| %, phase deg); zero and unmeasured parts sit
// at the floor of the axis with their label.
PlotRequest budget_plot(const DemDiagnosis& dm, const std::string& title) {
  const std::string csv = dm.axial ? "error_budget_uniaxial.csv" : "error_budget.csv";
  double lo = 1e300;
  const auto& b = dm.baseline;
  for (double v : {b.model_form.Gstar_pct, b.model_form.phase_deg, b.dem_vs_law.Gstar_pct, b.dem_vs_law.phase_deg,
                   dm.integration.error.Gstar_pct, dm.integration.error.phase_deg,
                   100.0 * dm.integration.max_cycle_amplitude_change, dm.integration.max_cycle_phase_change_deg})
    if (v > 0.0) lo = std::min(lo, v);
  const double floor = lo < 1e300 ? std::pow(10.0, std::floor(std::log10(lo)) - 1.0) : 1e-6;
  const std::string f = format_value(floor);
  auto panel = [&](const std::string& col, const std::string& label_col, const std::string& ylabel) {
    const std::string y = "($" + col + ">" + f + "?$" + col + ":" + f + ")";
    return "set ylabel '" + ylabel + "'\nplot '" + csv + "' every ::1 using 1:" + y +
           ":xtic(2) with boxes lc rgb 'steelblue' notitle, '' every ::1 using 1:" + y + ":" +
           label_col + " with labels offset 0,0.8 notitle\n";
  };
  PlotRequest r;
  r.file = dm.axial ? "diagnose_error_budget_uniaxial.png" : "diagnose_error_budget.png";
  r.script = "set multiplot layout 1,2 title " +
             gnuplot_quote(std::string("error budget of the ") + (dm.axial ? "uniaxial " : "") +
                           "DEM baseline: " + title) +
             " noenhanced\nunset key\nset style fill solid 0.6 border -1\nset boxwidth 0.6\n"
             "set logscale y\nset yrange [" +
             f +
             ":*]\nset format y '10^{%T}'\nset xrange [-0.6:4.6]\n"
             "set xtics rotate by -30 noenhanced font ',9'\n" +
             panel("3", "5", dm.axial ? "mean |E*| error (%)" : "mean |G*| error (%)") +
             panel("4", "6", "mean phase error (deg)") + "unset multiplot";
  return r;
}

std::string dem_report(const DemDiagnosis& dm) {
  std::ostringstream o;
  const std::string M = dm.axial ? "abs(E*)" : "abs(G*)";
  o << "\n## DEM" << (dm.axial ? ", uniaxial" : "") << " (" << dm.scenario << ", " << dm.particles
    << " particles)\n\n";
  if (dm.axial) o << "Uniaxial (tension-compression) test compared with the data's axial rows. ";
  o << "Bonds: " << dm.bonds_baseline << " (baseline); " << dm.bonds_extended
    << " (extended); delta calibrated at Tref in one quasi-static "
    << "solve: " << format_significant(dm.baseline.delta, 3) << " (baseline), "
    << format_significant(dm.extended.delta, 3) << " (extended); frequency-domain DEM "
    << (dm.inertia ? "with" : "without") << " inertia at each isotherm's physical frequencies.\n\n";
  if (dm.model_I) {
    const ModelICalibration& c = *dm.model_I;
    if (c.done)
      o << "Model I bonds of the extended law calibrated on this specimen (" << c.note
        << "): its quasi-static DEM departs from the shear law in torsion by "
        << format_significant(c.shear.Gstar_pct, 3) << " % / "
        << format_significant(c.shear.phase_deg, 3) << " deg and from the axial law in axial "
        << "loading by " << format_significant(c.axial.Gstar_pct, 3) << " % / "
        << format_significant(c.axial.phase_deg, 3) << " deg (mean); tangential / normal bond "
        << "modulus " << format_significant(c.alpha_min, 3) << " to "
        << format_significant(c.alpha_max, 3) << ". The direct mapping (normal chains k = E* A / L "
        << "delta, tangential k = G* A / L delta) gives "
        << (dm.extended_direct ? dm.extended_direct->dem_vs_data.text() : std::string("-"))
        << " against the data.\n\n";
    else
      o << "Model I bonds could not be calibrated on this specimen (" << c.note
        << "); the extended DEM uses the direct mapping (normal chains k = E* A / L delta, "
           "tangential k = G* A / L delta).\n\n";
  }
  o << "Error budget of the DEM baseline (seed 002 errors over the same "
    << (dm.axial ? "axial" : "shear") << " points):\n\n"
    << "| part | " << M << " (%) | phase (%) | phase (deg) |\n|---|---|---|---|\n";
  auto row = [&](const std::string& name, const calibrate::ErrorSummary& e) {
    o << "| " << name << " | " << format_significant(e.Gstar_pct, 3) << " | " << format_significant(e.phase_pct, 3) << " | "
      << format_significant(e.phase_deg, 3) << " |\n";
  };
  row("model form (law vs data)", dm.baseline.model_form);
  row("DEM homogenisation (DEM vs law)", dm.baseline.dem_vs_law);
  if (dm.integration.measured)
    row("integration (" + dm.integration.integrator + " vs exact)", dm.integration.error);
  else
    o << "| integration | 0 | 0 | 0 |\n";
  row("total (DEM vs data)", dm.baseline.dem_vs_data);
  o << "\nIntegration: " << dm.integration.reason << ". Signal reading: "
    << (dm.integration.measured
            ? "last two cycles differ by " + format_significant(100.0 * dm.integration.max_cycle_amplitude_change, 3) +
                  " % in amplitude and " + format_significant(dm.integration.max_cycle_phase_change_deg, 3) +
                  " deg in phase"
            : std::string("not measured (no signal is read in the frequency domain)"))
    << ".\n\n";
  o << "Errors per temperature (Table 6 style; " << M << " % / phase deg):\n\n"
    << "| T (C) | macro baseline | DEM baseline | macro extended | DEM extended "
       "|\n|---|---|---|---|---|\n";
  auto cell = [](const calibrate::ErrorSummary& e) {
    return format_significant(e.Gstar_pct, 3) + " / " + format_significant(e.phase_deg, 3);
  };
  for (std::size_t i = 0;
       i < dm.baseline.per_temperature.size() && i < dm.extended.per_temperature.size(); ++i) {
    const auto& b = dm.baseline.per_temperature[i];
    const auto& e = dm.extended.per_temperature[i];
    o << "| " << format_significant(b.T_C, 3) << " | " << cell(b.law_vs_data) << " | " << cell(b.dem_vs_data) << " | "
      << cell(e.law_vs_data) << " | " << cell(e.dem_vs_data) << " |\n";
  }
  o << "| all | " << cell(dm.baseline.model_form) << " | " << cell(dm.baseline.dem_vs_data) << " | "
    << cell(dm.extended.model_form) << " | " << cell(dm.extended.dem_vs_data) << " |\n";
  if (dm.aggregate) {
    const DemAggregateRun& a = *dm.aggregate;
    o << "\n### Elastic aggregate phase (no_terminal_flow at DEM level)\n\n";
    o << "The extended law's plateau G_e = " << format_significant(a.G_e_Pa, 4)
      << " Pa moved from every bond into an aggregate skeleton: a liquid mastic law L (from L0 = "
         "extended law - G_e, decomposition error "
      << cell(a.decomposition) << ", then calibrated in the composite) in mastic-mastic and "
      << "mastic-aggregate bonds, L in parallel "
      << "with an elastic spring E_a in aggregate-aggregate bonds; aggregate volume fraction "
      << format_significant(a.volume_fraction_achieved, 3) << " (" << a.fraction_source << "), "
      << a.aggregate_particles << " aggregate particles, " << a.skeleton_bonds
      << " skeleton bonds (coordination " << format_significant(a.skeleton_coordination, 3)
      << "), delta " << format_significant(a.run.delta, 3) << ".\n\n";
    if (!a.done) {
      o << "Not run: " << a.reason << ".\n";
    } else {
      o << "Plateau coefficient c = " << format_significant(a.c, 4) << " (quasi-static, at "
        << format_significant(a.calibration_freq_Hz, 3) << " Hz reduced; "
        << format_significant(a.c_check, 4)
        << " a hundred times lower), so E_a = G_e / c = " << format_significant(a.E_a_Pa, 4)
        << " Pa.\n\n";
      o << "Skeleton-mastic interaction (quasi-static two-phase DEM with L0 vs the extended law, "
           "where the stiff mastic holds the skeleton's non-affine modes): "
        << cell(a.interaction) << " (max " << format_significant(a.interaction.max_Gstar_pct, 3)
        << " % / " << format_significant(a.interaction.max_phase_deg, 3)
        << " deg); after calibrating the mastic law in the composite (" << a.mastic_note
        << "): " << cell(a.mastic_calibration) << " (max "
        << format_significant(a.mastic_calibration.max_Gstar_pct, 3) << " % / "
        << format_significant(a.mastic_calibration.max_phase_deg, 3) << " deg).\n\n";
      o << "Gain at DEM level (Table 6 style; abs(G*) % / phase deg):\n\n"
        << "| T (C) | DEM baseline | DEM extended (solid law in every bond) | DEM aggregate phase "
           "|\n|---|---|---|---|\n";
      for (std::size_t i = 0;
           i < dm.baseline.per_temperature.size() && i < dm.extended.per_temperature.size() &&
           i < a.run.per_temperature.size();
           ++i)
        o << "| " << format_significant(dm.baseline.per_temperature[i].T_C, 3) << " | "
          << cell(dm.baseline.per_temperature[i].dem_vs_data) << " | "
          << cell(dm.extended.per_temperature[i].dem_vs_data) << " | "
          << cell(a.run.per_temperature[i].dem_vs_data) << " |\n";
      o << "| all | " << cell(dm.baseline.dem_vs_data) << " | " << cell(dm.extended.dem_vs_data)
        << " | " << cell(a.run.dem_vs_data) << " |\n";
      o << "| all, phase (%) | " << format_significant(dm.baseline.dem_vs_data.phase_pct, 3)
        << " | " << format_significant(dm.extended.dem_vs_data.phase_pct, 3) << " | "
        << format_significant(a.run.dem_vs_data.phase_pct, 3) << " |\n";
      o << "\nThe aggregate-phase DEM against the extended law at the data's points (its "
           "homogenisation error: what the mastic calibration leaves of the skeleton-mastic "
           "interaction, and the specimen's inertia): "
        << cell(a.run.dem_vs_law) << ".\n";
    }
  }
  return o.str();
}

}  // namespace

DiagnoseRun run_diagnose(const DiagnoseRunOptions& opt) {
  if (opt.out_dir.empty()) throw Error("--out must name an output directory");
  const auto t_run = std::chrono::steady_clock::now();
  opt.diagnose.validate();
  if (opt.dem_frequencies_per_temperature < 2)
    throw Error("dem_frequencies_per_temperature = " +
                std::to_string(opt.dem_frequencies_per_temperature) + " must be at least 2");
  if (opt.dem_aggregate_fraction) {
    const double f = *opt.dem_aggregate_fraction;
    if (!(f > 0.0 && f < 1.0))
      throw Error("--dem-aggregate-fraction = " + format_value(f) +
                  " must lie in (0, 1): the aggregate's share of the particle volume (the mastic "
                  "keeps the rest)");
    if (opt.dem_scenario.empty() && opt.dem_scenarios.empty())
      throw Error("--dem-aggregate-fraction = " + format_value(f) +
                  " needs --dem (the aggregate phase is a DEM specimen's)");
  }
  // The --dem scenarios, read and checked before anything else: at most one per test kind.
  std::vector<std::string> dem_paths = opt.dem_scenarios;
  if (!opt.dem_scenario.empty()) dem_paths.push_back(opt.dem_scenario);
  std::optional<Scenario> dem_dsr, dem_uni;
  std::string dsr_path, uni_path;
  for (const auto& p : dem_paths) {
    Scenario sc = read_dem_scenario(p);
    const bool uni = sc.test.kind == TestKind::uniaxial;
    std::string& have = uni ? uni_path : dsr_path;
    if (!have.empty())
      throw Error("--dem " + p + ": a second " + (uni ? "uniaxial" : "dsr") + " scenario (after " +
                  have + "); give at most one dsr and one uniaxial scenario");
    have = p;
    (uni ? dem_uni : dem_dsr) = std::move(sc);
  }
  DiagnoseRun run;
  const calibrate::Dataset data = calibrate::read_dataset(opt.data);
  {
    const calibrate::Dataset mine = data.select(opt.diagnose.material);
    const auto Ts = mine.temperatures();
    if (opt.diagnose.Tref_C &&
        (*opt.diagnose.Tref_C < Ts.front() || *opt.diagnose.Tref_C > Ts.back()))
      throw Error("--tref = " + format_value(*opt.diagnose.Tref_C) +
                  " must lie within the measured temperatures (" + format_value(Ts.front()) +
                  " to " + format_value(Ts.back()) + " C)");
    std::string t;
    for (double T : Ts) t += (t.empty() ? "" : ", ") + format_value(T);
    run.data_description =
        opt.data + ": " +
        (mine.points.front().material.empty() ? std::string("(no material column)")
                                              : mine.points.front().material) +
        ", " + std::to_string(mine.points.size()) + " points at " + std::to_string(Ts.size()) +
        " temperatures (" + t + " C)";
    // Each --dem scenario needs rows of its kind (checked before the analysis).
    auto has = [&](ModulusKind k) {
      return std::any_of(mine.points.begin(), mine.points.end(),
                         [k](const calibrate::Measurement& p) { return p.kind == k; });
    };
    if (dem_uni && !has(ModulusKind::axial))
      throw Error("--dem " + uni_path +
                  ": a uniaxial scenario is compared with the data's axial rows (Estar_Pa), and " +
                  opt.data + " has none; give a dsr scenario for shear rows");
    if (dem_dsr && !has(ModulusKind::shear))
      throw Error("--dem " + dsr_path +
                  ": a dsr scenario is compared with the data's shear rows (Gstar_Pa), and " +
                  opt.data + " has none; give a uniaxial scenario for axial rows");
  }
  if (opt.progress)
    opt.progress("vedem diagnose: " + run.data_description + ", baseline " + opt.diagnose.model +
                 " ...");
  run.diagnosis = diagnose::diagnose(data, opt.diagnose);
  const Diagnosis& d = run.diagnosis;
  if (dem_dsr)
    run.dem = run_dem(*dem_dsr, dsr_path, d, opt.dem_frequencies_per_temperature,
                      opt.dem_aggregate_fraction, opt.progress);
  if (dem_uni)
    run.dem_uniaxial = run_dem(*dem_uni, uni_path, d, opt.dem_frequencies_per_temperature,
                               std::nullopt, opt.progress);

  std::error_code ec;
  std::filesystem::create_directories(opt.out_dir, ec);
  if (ec) throw Error("cannot create output directory " + opt.out_dir + ": " + ec.message());
  const std::filesystem::path dir(opt.out_dir);
  auto path = [&](const char* name) { return (dir / name).string(); };

  io::write_file_atomic(path("points.csv"), points_csv(d));
  io::write_file_atomic(path("curves.csv"), curves_csv(d));
  run.files = {path("diagnosis.json"), path("report.md"), path("points.csv"), path("curves.csv")};
  if (run.dem) {
    io::write_file_atomic(path("error_budget.csv"), budget_csv(*run.dem));
    run.files.push_back(path("error_budget.csv"));
  }
  if (run.dem_uniaxial) {
    io::write_file_atomic(path("error_budget_uniaxial.csv"), budget_csv(*run.dem_uniaxial));
    run.files.push_back(path("error_budget_uniaxial.csv"));
  }
  // The extended law as a material file (shear law, shift table, vertical shifts).
  std::string material_note;
  if (!d.extended.axial && d.extended.T_C.size() >= 2) {
    try {
      io::MaterialFile mf{d.extended.shear,
                          ShiftFunction::table(d.extended.T_C, d.extended.log10_aT), std::nullopt,
                          std::nullopt, std::nullopt};
      if (d.extended.vertical) mf.vertical = io::VerticalShift{d.extended.T_C, d.extended.log10_bT};
      io::Provenance pv;
      pv.source_file = opt.data;
      pv.material = d.material;
      pv.modulus = d.modulus;
      pv.model = d.extended.describe();
      pv.created_by = "vedem diagnose";
      pv.note = d.extended.inertia
                    ? "the inertia term K is the instrument's and is not part of the law"
                    : "";
      pv.err_Gstar_pct = d.extended_quality.errors.Gstar_pct;
      pv.err_phase_pct = d.extended_quality.errors.phase_pct;
      pv.err_phase_deg = d.extended_quality.errors.phase_deg;
      mf.provenance = pv;
      io::write_material_file(path("extended_material.toml"), mf);
      run.files.push_back(path("extended_material.toml"));
    } catch (const Error& e) {
      material_note = std::string("extended_material.toml not written: ") + e.what();
    }
  }

  if (opt.plots) {
    const std::string title = (d.material.empty() ? std::string("material") : d.material) + ": " +
                              d.model_name + " baseline vs extended (" +
                              (d.causes.empty() ? "" : d.causes.front().id) + ")";
    const std::string shear = "(strcol(3) eq 'shear' ? ";
    std::vector<PlotRequest> plots;
    plots.push_back(
        {"diagnose_Gstar.png",
         "set title " + gnuplot_quote(title) +
             " noenhanced\nset logscale xy\nset format x '10^{%T}'\nset format y '10^{%T}'\n"
             "set xlabel 'reduced frequency a_T f (Hz), extended shifts'\nset ylabel '|G*| / b_T "
             "(Pa)'\n"
             "set cblabel 'T (C)'\nplot 'points.csv' every ::1 using 6:" +
             shear +
             "$8/$7 : 1/0):1 with points pt 7 ps 0.6 lc palette title 'data', "
             "'curves.csv' every ::1 using 1:2 with lines lw 2 dt 2 lc rgb 'red' title 'baseline "
             "law', "
             "'curves.csv' every ::1 using 1:4 with lines lw 2 lc rgb 'black' title 'extended "
             "law'"});
    plots.push_back(
        {"diagnose_phase.png",
         "set title " + gnuplot_quote(title) +
             " noenhanced\nset logscale x\nset format x '10^{%T}'\nset xlabel 'reduced frequency "
             "a_T f (Hz), extended "
             "shifts'\nset ylabel 'phase angle (deg)'\nset cblabel 'T (C)'\nset key bottom left\n"
             "plot 'points.csv' every ::1 using 6:" +
             shear +
             "$9 : 1/0):1 with points pt 7 ps 0.6 lc palette title 'data', "
             "'curves.csv' every ::1 using 1:3 with lines lw 2 dt 2 lc rgb 'red' title 'baseline "
             "law', "
             "'curves.csv' every ::1 using 1:5 with lines lw 2 lc rgb 'black' title 'extended "
             "law'"});
    plots.push_back(
        {"diagnose_black.png",
         "set title " + gnuplot_quote("Black diagram: " + title) +
             " noenhanced\nset logscale x\nset format x '10^{%T}'\nset xlabel '|G*| / b_T (Pa)'\n"
             "set ylabel 'phase angle (deg)'\nset cblabel 'T (C)'\nset key bottom left\n"
             "plot 'points.csv' every ::1 using " +
             shear +
             "$8/$7 : 1/0):9:1 with points pt 7 ps 0.6 lc palette title 'data', "
             "'curves.csv' every ::1 using 2:3 with lines lw 2 dt 2 lc rgb 'red' title 'baseline "
             "law', "
             "'curves.csv' every ::1 using 4:5 with lines lw 2 lc rgb 'black' title 'extended "
             "law'"});
    plots.push_back(
        {"residuals_frequency.png",
         "set title " + gnuplot_quote("residuals (model - data): " + title) +
             " noenhanced\nset multiplot layout 2,1\nset logscale x\nset format x '10^{%T}'\n"
             "set ylabel '|G*| (%)'\nplot 'points.csv' every ::1 using 18:14 with points pt 6 ps "
             "0.6 lc "
             "rgb 'red' title 'baseline', 'points.csv' every ::1 using 6:16 with points pt 7 ps "
             "0.5 lc rgb "
             "'black' title 'extended', 0 with lines lc rgb 'gray' notitle\n"
             "set xlabel 'reduced frequency a_T f (Hz), each law''s shifts'\nset ylabel 'phase "
             "(deg)'\n"
             "unset title\nplot 'points.csv' every ::1 using 18:15 with points pt 6 ps 0.6 lc rgb "
             "'red' "
             "title 'baseline', 'points.csv' every ::1 using 6:17 with points pt 7 ps 0.5 lc rgb "
             "'black' "
             "title 'extended', 0 with lines lc rgb 'gray' notitle\nunset multiplot"});
    plots.push_back(
        {"residuals_temperature.png",
         "set title " + gnuplot_quote("residuals (model - data) by temperature: " + title) +
             " noenhanced\nset multiplot layout 2,1\nset ylabel '|G*| (%)'\n"
             "plot 'points.csv' every ::1 using ($1-0.6):14 with points pt 6 ps 0.6 lc rgb 'red' "
             "title "
             "'baseline', 'points.csv' every ::1 using ($1+0.6):16 with points pt 7 ps 0.5 lc rgb "
             "'black' "
             "title 'extended', 0 with lines lc rgb 'gray' notitle\nset xlabel 'T (C)'\n"
             "set ylabel 'phase (deg)'\nunset title\nplot 'points.csv' every ::1 using ($1-0.6):15 "
             "with "
             "points pt 6 ps 0.6 lc rgb 'red' title 'baseline', 'points.csv' every ::1 using "
             "($1+0.6):17 "
             "with points pt 7 ps 0.5 lc rgb 'black' title 'extended', 0 with lines lc rgb 'gray' "
             "notitle\nunset multiplot"});
    if (run.dem) plots.push_back(budget_plot(*run.dem, title));
    if (run.dem_uniaxial) plots.push_back(budget_plot(*run.dem_uniaxial, title));
    const PlotOutcome po = draw_plots(opt.out_dir, "diagnose_plots.gp", plots);
    run.plot_note = po.note;
    for (const auto& f : po.files) run.files.push_back(f);
  } else {
    run.plot_note = "plots not requested";
  }

  // ---- diagnosis.json
  json j;
  j["vedem_version"] = kVersion;
  j["command"] = "diagnose";
  j["inputs"] = {
      {"data", opt.data},
      {"data_description", run.data_description},
      {"material", opt.diagnose.material},
      {"model", opt.diagnose.model},
      {"Tref_C", opt.diagnose.Tref_C ? json(*opt.diagnose.Tref_C) : json(nullptr)},
      {"noise_Gstar_pct",
       opt.diagnose.noise_Gstar_pct ? json(*opt.diagnose.noise_Gstar_pct) : json(nullptr)},
      {"noise_phase_deg",
       opt.diagnose.noise_phase_deg ? json(*opt.diagnose.noise_phase_deg) : json(nullptr)},
      {"delta_bic_min", opt.diagnose.delta_bic_min},
      {"explained_fraction_min", opt.diagnose.explained_fraction_min},
      {"held_out_temperatures", opt.diagnose.held_out_temperatures},
      {"dem", dem_paths},
      {"dem_frequencies_per_temperature", opt.dem_frequencies_per_temperature},
      {"dem_aggregate_fraction",
       opt.dem_aggregate_fraction ? json(*opt.dem_aggregate_fraction) : json(nullptr)}};
  j["acceptance_rule"] =
      "a cause is accepted when its model-free signature is present, its extension gains at least "
      "delta_bic_min in BIC and removes at least explained_fraction_min of the excess chi2 (within "
      "the noise: the BIC gain alone; dropping the free dashpot: any BIC gain), AND the extension "
      "predicts the held-out temperatures better (leave-one-isotherm-out chi2 lower; for dropping "
      "the dashpot, not higher by more than ln(2n)); with one temperature the BIC decides alone; "
      "the accepted cause with the largest BIC gain is named";
  j["baseline"] = model_json(d.baseline.model, d.baseline.quality);
  j["baseline"]["residuals"] = residuals_json(d.baseline_residuals);
  j["causes"] = json::array();
  for (const auto& c : d.causes)
    j["causes"].push_back({{"id", c.id},
                           {"evidence", c.evidence},
                           {"where", where_json(c.where)},
                           {"score", c.score},
                           {"extension", c.extension},
                           {"errors_before", errors_json(c.errors_before)},
                           {"errors_after", errors_json(c.errors_after)},
                           {"bic_before", c.bic_before},
                           {"bic_after", c.bic_after},
                           {"held_out",
                            c.cv_done ? json{{"chi2_before", c.cv_before},
                                             {"chi2_after", c.cv_after},
                                             {"n", c.cv_n}}
                                      : json(nullptr)}});
  j["extended"] = model_json(d.extended, d.extended_quality);
  j["extended"]["residuals"] = residuals_json(d.extended_residuals);
  const auto& b = d.baseline.quality.errors;
  const auto& e = d.extended_quality.errors;
  auto ratio = [](double x, double y) { return y > 0 ? json(x / y) : json(nullptr); };
  j["gain"] = {{"Gstar_pct",
                {{"before", b.Gstar_pct},
                 {"after", e.Gstar_pct},
                 {"factor", ratio(b.Gstar_pct, e.Gstar_pct)}}},
               {"phase_pct",
                {{"before", b.phase_pct},
                 {"after", e.phase_pct},
                 {"factor", ratio(b.phase_pct, e.phase_pct)}}},
               {"phase_deg",
                {{"before", b.phase_deg},
                 {"after", e.phase_deg},
                 {"factor", ratio(b.phase_deg, e.phase_deg)}}},
               {"bic",
                {{"before", d.baseline.quality.bic},
                 {"after", d.extended_quality.bic},
                 {"gain", d.baseline.quality.bic - d.extended_quality.bic}}},
               {"chi2",
                {{"before", d.baseline.quality.chi2_G + d.baseline.quality.chi2_phase},
                 {"after", d.extended_quality.chi2_G + d.extended_quality.chi2_phase}}},
               {"parameters", {{"before", d.baseline.quality.k}, {"after", d.extended_quality.k}}},
               {"per_temperature", json::array()}};
  for (const auto& t : d.per_temperature)
    j["gain"]["per_temperature"].push_back(
        {{"T_C", t.T_C}, {"before", errors_json(t.before)}, {"after", errors_json(t.after)}});
  j["noise"] = {{"source", d.noise.source},
                {"sigma_Gstar_pct", 100 * std::expm1(d.noise.sigma_lnG)},
                {"sigma_phase_deg", d.noise.sigma_phase_rad / kDeg},
                {"dof", d.noise.dof},
                {"resolution_Gstar_pct", 100 * d.noise.resolution_lnG},
                {"resolution_phase_deg", d.noise.resolution_phase_rad / kDeg},
                {"resolution_source", d.noise.resolution_source}};
  j["replicates"] = {{"summary", d.replicates.summary()},
                     {"reference_rep", d.replicates.reference_rep},
                     {"findings", json::array()}};
  for (const auto& f : d.replicates.findings) j["replicates"]["findings"].push_back(f.text);
  json checks;
  checks["lines"] = d.checks.lines;
  checks["storage_ok"] = d.checks.storage_ok;
  checks["storage_falls"] = json::array();
  for (const auto& f : d.checks.storage_falls)
    checks["storage_falls"].push_back({{"T_C", f.T_C},
                                       {"f_lo_Hz", f.f_lo_Hz},
                                       {"f_hi_Hz", f.f_hi_Hz},
                                       {"slope", f.slope},
                                       {"z", f.z}});
  checks["booij_thoone_rms_deg"] = d.checks.booij_thoone_rms_deg;
  checks["booij_thoone"] = json::array();
  for (const auto& x : d.checks.booij_thoone)
    checks["booij_thoone"].push_back(
        {{"T_C", x.T_C}, {"rms_deg", x.rms_deg}, {"max_deg", x.max_deg}});
  if (d.checks.vgp) {
    checks["van_gurp_palmen"] = {{"worst_rms_deg", d.checks.vgp->worst_rms_deg},
                                 {"tolerance_deg", d.checks.vgp->tolerance_deg},
                                 {"acceptable", d.checks.vgp->acceptable}};
    json pairs = json::array();
    for (const auto& p : d.checks.vgp->pairs)
      pairs.push_back({{"T_cold_C", p.T_cold_C},
                       {"T_warm_C", p.T_warm_C},
                       {"rms_deg", p.rms_deg},
                       {"max_deg", p.max_deg}});
    checks["van_gurp_palmen"]["pairs"] = pairs;
  }
  checks["plateau"] = {{"T_C", d.checks.plateau_T_C},
                       {"slope_deg_per_decade", d.checks.plateau_slope_deg_per_decade},
                       {"z", d.checks.plateau_z},
                       {"present", d.checks.plateau}};
  if (d.checks.has_shear_and_axial)
    checks["shear_axial"] = {
        {"matched", d.checks.shear_axial_matched},
        {"ratio_mean", d.checks.ratio_mean},
        {"ratio_slope_per_decade", d.checks.ratio_slope_per_decade},
        {"phase_difference_mean_deg", d.checks.phase_diff_mean_deg},
        {"phase_difference_slope_deg_per_decade", d.checks.phase_diff_slope_deg},
        {"vary", d.checks.shear_axial_vary}};
  j["checks"] = checks;
  j["steps"] = json::array();
  for (const auto& s : d.steps) {
    json st;
    st["from"] = s.current.describe();
    st["residuals"] = s.residuals.text;
    st["cross_validation"] = cv_json(s.cv);
    st["hypotheses"] = json::array();
    for (const auto& h : s.hypotheses)
      st["hypotheses"].push_back(
          {{"id", h.id},
           {"signature", h.signature},
           {"evidence", h.evidence},
           {"extension", h.extension},
           {"evaluated", h.evaluated},
           {"model", h.fit ? json(h.fit->model.describe()) : json(nullptr)},
           {"errors", h.fit ? errors_json(h.fit->quality.errors) : json(nullptr)},
           {"delta_bic", h.delta_bic},
           {"explained_fraction", h.explained},
           {"cross_validation", cv_json(h.cv)},
           {"cv_gain", h.cv_gain},
           {"cv_agrees", h.cv_agrees},
           {"accepted", h.accepted},
           {"verdict", h.verdict}});
    j["steps"].push_back(st);
  }
  if (run.dem) j["dem"] = dem_json(*run.dem, opt.dem_frequencies_per_temperature);
  if (run.dem_uniaxial)
    j["dem_uniaxial"] = dem_json(*run.dem_uniaxial, opt.dem_frequencies_per_temperature);
  j["notes"] = d.notes;
  if (!material_note.empty()) j["notes"].push_back(material_note);
  j["not_done"] =
      "--dem: no aggregate-phase DEM for a uniaxial scenario (dsr only); creep and relaxation "
      "scenarios are not compared";
  j["seconds"] = d.seconds;
  j["plots"] = run.plot_note;
  run.files.push_back(path("summary.json"));
  j["files"] = run.files;
  io::write_file_atomic(path("report.md"),
                        report_md(d, run) + (run.dem ? dem_report(*run.dem) : std::string()) +
                            (run.dem_uniaxial ? dem_report(*run.dem_uniaxial) : std::string()));
  io::write_file_atomic(path("diagnosis.json"), j.dump(2) + "\n");
  // ---- summary.json: inputs, the headline results, wall time and files (details in diagnosis.json)
  json results;
  results["named_cause"] = j["causes"].empty() ? json(nullptr) : j["causes"][0]["id"];
  for (const char* k : {"baseline", "extended", "gain"})
    if (j.contains(k)) results[k] = j[k].contains("errors") ? j[k]["errors"] : j[k];
  if (j.contains("dem") && j["dem"].contains("budget")) results["dem_budget"] = j["dem"]["budget"];
  if (j.contains("dem_uniaxial")) results["dem_uniaxial_budget"] = j["dem_uniaxial"]["budget"];
  results["details"] = path("diagnosis.json");
  write_run_summary(opt.out_dir, "diagnose", j["inputs"], results,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t_run).count(), run.files);
  return run;
}

}  // namespace vedem
