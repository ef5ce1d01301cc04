// The outputs of `vedem diagnose` (write.hpp): diagnosis.json, summary.json, report.md,
// points.csv, curves.csv, error_budget*.csv, extended_material.toml and the gnuplot plots.
#include "commands/diagnose/write.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "commands/shared/point_prediction_output.hpp"
#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/log_spaced.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/core/version.hpp"
#include "vedem/diagnose/dem/moduli.hpp"
#include "vedem/diagnose/dem/table6.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/io/csv.hpp"
#include "vedem/io/material_file.hpp"
#include "vedem/run/finite_results.hpp"
#include "vedem/run/plot.hpp"
#include "vedem/run/run_summary.hpp"

namespace vedem::diagnose_output {

namespace {

using json = nlohmann::ordered_json;
using diagnose::DataPoint;
using diagnose::Diagnosis;
using diagnose::ExtendedModel;
using diagnose::dem::arg_deg;
using diagnose::dem::ErrorBudget;

// ---- CSV tables with named columns

// A CSV table whose columns are named once: the header, every line and the column numbers the
// gnuplot scripts use all come from this list, so a plot cannot address a column that moved.
template <class Row>
class CsvColumns {
 public:
  using Value = std::function<std::string(const Row&)>;
  explicit CsvColumns(std::vector<std::pair<std::string, Value>> columns)
      : columns_(std::move(columns)) {}
  std::string header() const {
    std::string s;
    for (const auto& c : columns_) s += (s.empty() ? "" : ",") + c.first;
    return s + "\n";
  }
  std::string line(const Row& r) const {
    std::string s;
    for (std::size_t i = 0; i < columns_.size(); ++i) s += (i ? "," : "") + columns_[i].second(r);
    return s + "\n";
  }
  // gnuplot's (1-based) number of the column `name`.
  std::string number(const std::string& name) const {
    for (std::size_t i = 0; i < columns_.size(); ++i)
      if (columns_[i].first == name) return std::to_string(i + 1);
    throw Error("diagnose plots: no CSV column \"" + name + "\"");
  }

 private:
  std::vector<std::pair<std::string, Value>> columns_;
};

std::string num(double v) { return io::csv_number(v); }

// One row of points.csv: a measured point and both laws' predictions there.
struct PointRow {
  const Diagnosis& d;
  const DataPoint& p;
  std::size_t g;              // temperature group
  double f;                   // physical frequency [Hz]
  std::complex<double> a, b;  // baseline and extended predictions [Pa]
  double pa, pb;              // their phases [deg]
};

const CsvColumns<PointRow>& points_columns() {
  static const CsvColumns<PointRow> c({
      {"T_C", [](const PointRow& r) { return num(r.p.T_C); }},
      {"rep", [](const PointRow& r) { return std::to_string(r.p.rep); }},
      {"kind",
       [](const PointRow& r) { return std::string(calibrate::modulus_kind_name(r.p.kind)); }},
      {"line", [](const PointRow& r) { return std::to_string(r.p.line); }},
      {"freq_Hz", [](const PointRow& r) { return num(r.f); }},
      {"reduced_freq_Hz",
       [](const PointRow& r) { return num(r.f * std::pow(10.0, r.d.extended.log10_aT[r.g])); }},
      {"bT",
       [](const PointRow& r) {
         return num(r.d.extended.vertical ? std::pow(10.0, r.d.extended.log10_bT[r.g]) : 1.0);
       }},
      {"modulus_Pa", [](const PointRow& r) { return num(r.p.modulus_Pa); }},
      {"phase_deg", [](const PointRow& r) { return num(r.p.phase_deg); }},
      {"baseline_modulus_Pa", [](const PointRow& r) { return num(std::abs(r.a)); }},
      {"baseline_phase_deg", [](const PointRow& r) { return num(r.pa); }},
      {"extended_modulus_Pa", [](const PointRow& r) { return num(std::abs(r.b)); }},
      {"extended_phase_deg", [](const PointRow& r) { return num(r.pb); }},
      {"baseline_dGstar_pct",
       [](const PointRow& r) { return num(100.0 * (std::abs(r.a) / r.p.modulus_Pa - 1.0)); }},
      {"baseline_dphase_deg", [](const PointRow& r) { return num(r.pa - r.p.phase_deg); }},
      {"extended_dGstar_pct",
       [](const PointRow& r) { return num(100.0 * (std::abs(r.b) / r.p.modulus_Pa - 1.0)); }},
      {"extended_dphase_deg", [](const PointRow& r) { return num(r.pb - r.p.phase_deg); }},
      {"baseline_reduced_freq_Hz",
       [](const PointRow& r) {
         return num(r.f * std::pow(10.0, r.d.baseline.model.log10_aT[r.g]));
       }},
  });
  return c;
}

std::string points_csv(const Diagnosis& d) {
  const auto& cols = points_columns();
  std::string s = cols.header();
  for (const auto& p : d.points) {
    const auto a = d.baseline.model.predict(p), b = d.extended.predict(p);
    s += cols.line(PointRow{d, p, static_cast<std::size_t>(p.group), p.omega_rad_s / (2 * kPi), a,
                            b, arg_deg(a), arg_deg(b)});
  }
  return s;
}

// One row of curves.csv: both shear laws at Tref at one reduced frequency.
struct CurveRow {
  const Diagnosis& d;
  double f, w;  // [Hz], [rad/s]
};

const CsvColumns<CurveRow>& curves_columns() {
  static const CsvColumns<CurveRow> c({
      {"reduced_freq_Hz", [](const CurveRow& r) { return num(r.f); }},
      {"baseline_Gstar_Pa",
       [](const CurveRow& r) { return num(r.d.baseline.model.shear.modulus_abs_Pa(r.w)); }},
      {"baseline_phase_deg",
       [](const CurveRow& r) { return num(r.d.baseline.model.shear.phase_deg(r.w)); }},
      {"extended_Gstar_Pa",
       [](const CurveRow& r) {
         return num(r.d.extended.shear_law_at(r.d.extended.ref_group).modulus_abs_Pa(r.w));
       }},
      {"extended_phase_deg",
       [](const CurveRow& r) {
         return num(r.d.extended.shear_law_at(r.d.extended.ref_group).phase_deg(r.w));
       }},
  });
  return c;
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
  const auto& cols = curves_columns();
  std::string s = cols.header();
  for (double f : log_spaced(lo / 3.0, hi * 3.0, 241)) s += cols.line(CurveRow{d, f, 2 * kPi * f});
  return s;
}

// One row of error_budget.csv: a part, |X*| % and phase deg, and their labels in the plot ("0"
// exact, "n/a" not measured).
struct BudgetRow {
  int index;
  std::string part;
  double Gstar_pct, phase_deg;
  std::string Gstar_label, phase_label;
};

const CsvColumns<BudgetRow>& budget_columns() {
  static const CsvColumns<BudgetRow> c({
      {"index", [](const BudgetRow& r) { return std::to_string(r.index); }},
      {"part", [](const BudgetRow& r) { return r.part; }},
      {"Gstar_pct", [](const BudgetRow& r) { return num(r.Gstar_pct); }},
      {"phase_deg", [](const BudgetRow& r) { return num(r.phase_deg); }},
      {"Gstar_label", [](const BudgetRow& r) { return r.Gstar_label; }},
      {"phase_label", [](const BudgetRow& r) { return r.phase_label; }},
  });
  return c;
}

// The budget's rows (signal reading: the change between the last two cycles, in % of the
// amplitude and deg).
std::vector<BudgetRow> budget_rows(const ErrorBudget& b) {
  std::vector<BudgetRow> rows;
  auto lab = [](double v) { return v == 0.0 ? std::string("0") : format_significant(v, 3); };
  auto row = [&](const std::string& part, double g, double p, const std::string& lg,
                 const std::string& lp) {
    rows.push_back({static_cast<int>(rows.size()), part, g, p, lg, lp});
  };
  auto errors = [&](const std::string& part, const calibrate::ErrorSummary& e) {
    row(part, e.Gstar_pct, e.phase_deg, lab(e.Gstar_pct), lab(e.phase_deg));
  };
  errors("model form", b.model_form);
  errors("DEM homogenisation", b.dem_homogenisation);
  if (b.integration_measured) {
    errors("integration (" + b.integrator + ")", b.integration);
    row("signal reading", b.signal_amplitude_pct, b.signal_phase_deg, lab(b.signal_amplitude_pct),
        lab(b.signal_phase_deg));
  } else {
    row("integration (exact)", 0.0, 0.0, "0", "0");
    row("signal reading", 0.0, 0.0, "n/a", "n/a");
  }
  errors("total (DEM vs data)", b.total);
  return rows;
}

std::string budget_csv(const ErrorBudget& b) {
  const auto& cols = budget_columns();
  std::string s = cols.header();
  for (const auto& r : budget_rows(b)) s += cols.line(r);
  return s;
}

// ---- JSON pieces

json errors_json(const calibrate::ErrorSummary& e) { return error_summary_json(e); }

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
  if (m.second) {
    // thermorheological complexity: the second mechanism and its relative shift
    // log10 d = slope (T - T0) / 10 (extended_model.hpp); the law at Tref is their sum
    j["second_mechanism"] = {{"law", law_json(*m.second)},
                             {"log10_d_slope_per_10C", m.d2_slope_per_10C},
                             {"T0_C", m.d2_T0_C}};
    if (m.d2_free()) {  // nonlinear_relative_shift: log10 d per isotherm (the slope is unused)
      json d = json::array();
      for (std::size_t g = 0; g < m.T_C.size(); ++g)
        d.push_back({{"T_C", m.T_C[g]}, {"log10_d", m.log10_d2_free[g]}});
      j["second_mechanism"]["log10_d_free"] = d;
    }
    j["shear_law_at_Tref"] = law_json(m.shear_law_at(m.ref_group));
  }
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

// ---- diagnosis.json "dem" and "dem_uniaxial"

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

json model_I_json(const ModelICalibration& c) {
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
  return x;
}

// The budget; integration's frequencies and time from the check it was made with.
json budget_json(const ErrorBudget& b, const DemIntegrationCheck& ic) {
  json integ = {{"integrator", b.integrator},
                {"measured", b.integration_measured},
                {"reason", b.integration_reason}};
  json signal;
  if (b.integration_measured) {
    integ["freq_Hz"] = ic.freq_Hz;
    integ["errors"] = errors_json(b.integration);
    integ["seconds"] = ic.wall_s;
    signal = {{"measured", true},
              {"max_cycle_amplitude_change_pct", b.signal_amplitude_pct},
              {"max_cycle_phase_change_deg", b.signal_phase_deg},
              {"how", "change between the last two single cycles of the time-domain runs"}};
  } else {
    integ["errors"] = errors_json(b.integration);
    signal = {{"measured", false},
              {"how", "not measured: the frequency-domain solver reads no signal"}};
  }
  return {{"units", "seed 002 errors: mean relative |G*| %, mean relative phase %, mean phase deg"},
          {"model_form", errors_json(b.model_form)},
          {"dem_homogenisation", errors_json(b.dem_homogenisation)},
          {"integration", integ},
          {"signal_reading", signal},
          {"total", errors_json(b.total)}};
}

json aggregate_json(const DemAggregateRun& a) {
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
  return x;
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
  if (dm.model_I) j["model_I_calibration"] = model_I_json(*dm.model_I);
  if (dm.extended_direct) j["extended_model_I_direct"] = dem_law_json(*dm.extended_direct);
  j["budget"] = budget_json(dm.budget, dm.integration);
  const auto& b = dm.baseline.dem_vs_data;
  const auto& e = dm.extended.dem_vs_data;
  j["gain"] = {{"Gstar_pct", {{"before", b.Gstar_pct}, {"after", e.Gstar_pct}}},
               {"phase_pct", {{"before", b.phase_pct}, {"after", e.phase_pct}}},
               {"phase_deg", {{"before", b.phase_deg}, {"after", e.phase_deg}}}};
  if (dm.aggregate) {
    const DemAggregateRun& a = *dm.aggregate;
    j["extended_aggregate"] = aggregate_json(a);
    if (a.done) {
      const auto& g = a.run.dem_vs_data;
      j["gain"]["Gstar_pct"]["aggregate_phase"] = g.Gstar_pct;
      j["gain"]["phase_pct"]["aggregate_phase"] = g.phase_pct;
      j["gain"]["phase_deg"]["aggregate_phase"] = g.phase_deg;
    }
  }
  return j;
}

// ---- diagnosis.json, the macroscopic diagnosis

json inputs_json(const DiagnoseRunOptions& opt, const DiagnoseRun& run) {
  const auto& o = opt.diagnose;
  return {{"data", opt.data},
          {"data_description", run.data_description},
          {"material", o.material},
          {"model", o.model},
          {"Tref_C", o.Tref_C ? json(*o.Tref_C) : json(nullptr)},
          {"noise_Gstar_pct", o.noise_Gstar_pct ? json(*o.noise_Gstar_pct) : json(nullptr)},
          {"noise_phase_deg", o.noise_phase_deg ? json(*o.noise_phase_deg) : json(nullptr)},
          {"delta_bic_min", o.delta_bic_min},
          {"explained_fraction_min", o.explained_fraction_min},
          {"held_out_temperatures", o.held_out_temperatures},
          {"dem", opt.dem_paths()},
          {"dem_frequencies_per_temperature", opt.dem_frequencies_per_temperature},
          {"dem_aggregate_fraction",
           opt.dem_aggregate_fraction ? json(*opt.dem_aggregate_fraction) : json(nullptr)}};
}

json causes_json(const Diagnosis& d) {
  json causes = json::array();
  for (const auto& c : d.causes)
    causes.push_back(
        {{"id", c.id},
         {"evidence", c.evidence},
         {"where", where_json(c.where)},
         {"score", c.score},
         {"extension", c.extension},
         {"errors_before", errors_json(c.errors_before)},
         {"errors_after", errors_json(c.errors_after)},
         {"bic_before", c.bic_before},
         {"bic_after", c.bic_after},
         {"held_out",
          c.cv_done ? json{{"chi2_before", c.cv_before}, {"chi2_after", c.cv_after}, {"n", c.cv_n}}
                    : json(nullptr)}});
  return causes;
}

json gain_json(const Diagnosis& d) {
  const auto& b = d.baseline.quality.errors;
  const auto& e = d.extended_quality.errors;
  auto ratio = [](double x, double y) { return y > 0 ? json(x / y) : json(nullptr); };
  json g = {{"Gstar_pct",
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
    g["per_temperature"].push_back(
        {{"T_C", t.T_C}, {"before", errors_json(t.before)}, {"after", errors_json(t.after)}});
  return g;
}

json noise_json(const diagnose::NoiseModel& n) {
  return {{"source", n.source},
          {"sigma_Gstar_pct", 100 * std::expm1(n.sigma_lnG)},
          {"sigma_phase_deg", n.sigma_phase_rad / kRadPerDeg},
          {"dof", n.dof},
          {"resolution_Gstar_pct", 100 * n.resolution_lnG},
          {"resolution_phase_deg", n.resolution_phase_rad / kRadPerDeg},
          {"resolution_source", n.resolution_source}};
}

json checks_json(const diagnose::PhysicalChecks& c) {
  json checks;
  checks["lines"] = c.lines;
  checks["storage_ok"] = c.storage_ok;
  checks["storage_falls"] = json::array();
  for (const auto& f : c.storage_falls)
    checks["storage_falls"].push_back({{"T_C", f.T_C},
                                       {"f_lo_Hz", f.f_lo_Hz},
                                       {"f_hi_Hz", f.f_hi_Hz},
                                       {"slope", f.slope},
                                       {"z", f.z}});
  checks["booij_thoone_rms_deg"] = c.booij_thoone_rms_deg;
  checks["booij_thoone"] = json::array();
  for (const auto& x : c.booij_thoone)
    checks["booij_thoone"].push_back(
        {{"T_C", x.T_C}, {"rms_deg", x.rms_deg}, {"max_deg", x.max_deg}});
  if (c.vgp) {
    checks["van_gurp_palmen"] = {{"worst_rms_deg", c.vgp->worst_rms_deg},
                                 {"tolerance_deg", c.vgp->tolerance_deg},
                                 {"acceptable", c.vgp->acceptable}};
    json pairs = json::array();
    for (const auto& p : c.vgp->pairs)
      pairs.push_back({{"T_cold_C", p.T_cold_C},
                       {"T_warm_C", p.T_warm_C},
                       {"rms_deg", p.rms_deg},
                       {"max_deg", p.max_deg}});
    checks["van_gurp_palmen"]["pairs"] = pairs;
  }
  checks["plateau"] = {{"T_C", c.plateau_T_C},
                       {"slope_deg_per_decade", c.plateau_slope_deg_per_decade},
                       {"z", c.plateau_z},
                       {"present", c.plateau}};
  if (c.has_shear_and_axial)
    checks["shear_axial"] = {{"matched", c.shear_axial_matched},
                             {"ratio_mean", c.ratio_mean},
                             {"ratio_slope_per_decade", c.ratio_slope_per_decade},
                             {"phase_difference_mean_deg", c.phase_diff_mean_deg},
                             {"phase_difference_slope_deg_per_decade", c.phase_diff_slope_deg},
                             {"vary", c.shear_axial_vary}};
  return checks;
}

json steps_json(const Diagnosis& d) {
  json steps = json::array();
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
    steps.push_back(st);
  }
  return steps;
}

// diagnosis.json without its "files" (written last, once the list is complete).
json diagnosis_json(const DiagnoseRunOptions& opt, const DiagnoseRun& run,
                    const std::string& material_note) {
  const Diagnosis& d = run.diagnosis;
  json j;
  j["vedem_version"] = kVersion;
  j["command"] = "diagnose";
  j["inputs"] = inputs_json(opt, run);
  j["warnings"] = run.warnings;  // the data's plausibility warnings (also on stderr)
  j["acceptance_rule"] =
      "a cause is accepted when its model-free signature is present, its extension gains at least "
      "delta_bic_min in BIC and removes at least explained_fraction_min of the excess chi2 (within "
      "the noise: the BIC gain alone; dropping the free dashpot: any BIC gain), AND the extension "
      "predicts the held-out temperatures better (leave-one-isotherm-out chi2 lower; for dropping "
      "the dashpot, not higher by more than ln(2n)); with one temperature the BIC decides alone; "
      "the accepted cause with the largest BIC gain is named";
  j["baseline"] = model_json(d.baseline.model, d.baseline.quality);
  j["baseline"]["residuals"] = residuals_json(d.baseline_residuals);
  j["causes"] = causes_json(d);
  j["extended"] = model_json(d.extended, d.extended_quality);
  j["extended"]["residuals"] = residuals_json(d.extended_residuals);
  j["gain"] = gain_json(d);
  j["noise"] = noise_json(d.noise);
  j["replicates"] = {{"summary", d.replicates.summary()},
                     {"reference_rep", d.replicates.reference_rep},
                     {"findings", json::array()}};
  for (const auto& f : d.replicates.findings) j["replicates"]["findings"].push_back(f.text);
  j["checks"] = checks_json(d.checks);
  j["steps"] = steps_json(d);
  if (run.dem) j["dem"] = dem_json(*run.dem, opt.dem_frequencies_per_temperature);
  if (run.dem_uniaxial)
    j["dem_uniaxial"] = dem_json(*run.dem_uniaxial, opt.dem_frequencies_per_temperature);
  if (run.predicted_baseline)
    j["predicted"] = {{"baseline", point_prediction_json(*run.predicted_baseline, opt.predict)},
                      {"extended", point_prediction_json(*run.predicted_extended, opt.predict)}};
  j["notes"] = d.notes;
  if (!material_note.empty()) j["notes"].push_back(material_note);
  j["not_done"] =
      "--dem: no aggregate-phase DEM for a uniaxial scenario (dsr only); creep and relaxation "
      "scenarios are not compared";
  j["seconds"] = d.seconds;
  j["plots"] = run.plot_note;
  return j;
}

// summary.json's results: the headline of diagnosis.json (details there).
json summary_results(const json& j, const std::string& details) {
  json results;
  results["named_cause"] = j["causes"].empty() ? json(nullptr) : j["causes"][0]["id"];
  for (const char* k : {"baseline", "extended", "gain"})
    if (j.contains(k)) results[k] = j[k].contains("errors") ? j[k]["errors"] : j[k];
  if (j.contains("dem") && j["dem"].contains("budget")) results["dem_budget"] = j["dem"]["budget"];
  if (j.contains("dem_uniaxial")) results["dem_uniaxial_budget"] = j["dem_uniaxial"]["budget"];
  results["details"] = details;
  results["warnings"] = j["warnings"];
  return results;
}

// ---- report.md

std::string errors_line(const calibrate::ErrorSummary& e, const std::string& symbol) {
  return symbol + " " + format_significant(e.Gstar_pct, 3) + " %, phase " +
         format_significant(e.phase_pct, 3) + " % (" + format_significant(e.phase_deg, 3) + " deg)";
}

std::string plain_cause(const std::string& id) {
  if (id == "missing_retardation_modes")
    return "the law's relaxation spectrum is too narrow for the material";
  if (id == "no_terminal_flow")
    return "the material does not flow at the lowest reduced frequencies (an elastic network)";
  if (id == "tts_vertical_shift")
    return "the isotherms do not superpose by a horizontal shift alone: they need a vertical "
           "shift as well";
  if (id == "inertia")
    return "the instrument's inertia is left in the measured torque at the highest frequencies";
  if (id == "normal_shear_mismatch") return "shear and axial responses need separate chains";
  if (id == "thermorheological_complexity")
    return "two relaxation mechanisms with their own temperature dependence: the isotherms differ "
           "in shape, which no horizontal or vertical shift removes";
  if (id == "nonlinear_relative_shift")
    return "each of the two mechanisms has a shift function of its own: their relative shift is "
           "not linear in temperature";
  if (id == "replicate_inconsistency")
    return "replicate specimens disagree beyond their scatter (specimen or geometry, not the "
           "material)";
  if (id == "none") return "nothing significant: the law fits within the measurement noise";
  return "a structured misfit that no known cause explains";
}

void report_causes(const Diagnosis& d, std::ostringstream& o) {
  for (std::size_t i = 0; i < d.causes.size(); ++i) {
    const auto& c = d.causes[i];
    o << i + 1 << ". **" << c.id << "**: " << plain_cause(c.id) << ".\n";
    o << "   - where: " << c.where.text << "\n";
    if (!c.extension.empty()) o << "   - remedy: " << c.extension << "\n";
    if (c.id != "none" && c.id != "unexplained")
      o << "   - error " << errors_line(c.errors_before, d.modulus_symbol) << " -> "
        << errors_line(c.errors_after, d.modulus_symbol) << "; BIC gain "
        << format_significant(c.score, 3) << "\n";
    if (c.cv_done)
      o << "   - held-out temperatures (each predicted by the law fitted to the others): chi2 "
        << format_significant(c.cv_before, 4) << " -> " << format_significant(c.cv_after, 4)
        << " over " << c.cv_n << " points\n";
    o << "   - evidence: " << c.evidence << "\n";
  }
}

void report_gain(const Diagnosis& d, std::ostringstream& o) {
  const auto& bq = d.baseline.quality;
  const auto& eq = d.extended_quality;
  auto f3 = [](double v) { return format_significant(v, 3); };
  o << "\n## Gain\n\n| | baseline | extended |\n|---|---|---|\n";
  o << "| law | " << d.baseline.model.describe() << " | " << d.extended.describe() << " |\n";
  o << "| parameters | " << bq.k << " | " << eq.k << " |\n";
  o << "| mean error of abs(" << d.modulus_symbol.substr(1, 2) << ") (%) | "
    << f3(bq.errors.Gstar_pct) << " | " << f3(eq.errors.Gstar_pct) << " |\n";
  o << "| mean error of phase (%) | " << f3(bq.errors.phase_pct) << " | " << f3(eq.errors.phase_pct)
    << " |\n";
  o << "| mean error of phase (deg) | " << f3(bq.errors.phase_deg) << " | "
    << f3(eq.errors.phase_deg) << " |\n";
  o << "| BIC | " << f3(bq.bic) << " | " << f3(eq.bic) << " |\n";
  o << "| residuals | " << (d.baseline_residuals.within_noise ? "within noise" : "beyond noise")
    << " | " << (d.extended_residuals.within_noise ? "within noise" : "beyond noise") << " |\n\n";
  o << "Per temperature (mean " << d.modulus_symbol
    << " error %, phase error deg, baseline -> extended):\n\n";
  for (const auto& t : d.per_temperature)
    o << "- " << f3(t.T_C) << " C: " << f3(t.before.Gstar_pct) << " % / " << f3(t.before.phase_deg)
      << " deg -> " << f3(t.after.Gstar_pct) << " % / " << f3(t.after.phase_deg) << " deg\n";
}

std::string report_md(const DiagnoseRun& run) {
  const Diagnosis& d = run.diagnosis;
  std::ostringstream o;
  o << "# Diagnosis: " << (d.material.empty() ? std::string("material") : d.material)
    << " against a " << d.model_name << " law\n\n";
  o << "Data: " << run.data_description << ".\n\n";
  o << "Measurement noise (" << d.noise.source
    << "): " << format_significant(100 * std::expm1(d.noise.sigma_lnG), 3) << " % in "
    << d.modulus_symbol << ", " << format_significant(d.noise.sigma_phase_rad / kRadPerDeg, 3)
    << " deg in phase; "
    << "resolution floor " << format_significant(100 * d.noise.resolution_lnG, 3) << " % and "
    << format_significant(d.noise.resolution_phase_rad / kRadPerDeg, 3) << " deg ("
    << d.noise.resolution_source << "; smaller residuals have no sign).\n\n";
  o << "## Finding\n\n";
  report_causes(d, o);
  o << "\n## Checks that need no model\n\n";
  for (const auto& l : d.checks.lines) o << "- " << l << "\n";
  report_gain(d, o);
  o << "\nErrors are seed 002's: mean relative error of " << d.modulus_symbol
    << " and of the phase angle, and the mean "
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

// ---- report.md, the DEM sections

// "|X*| % / phase deg" of a summary.
std::string cell(const calibrate::ErrorSummary& e) {
  return format_significant(e.Gstar_pct, 3) + " / " + format_significant(e.phase_deg, 3);
}

void report_model_I(const DemDiagnosis& dm, std::ostringstream& o) {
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

void report_budget(const DemDiagnosis& dm, const std::string& M, std::ostringstream& o) {
  const ErrorBudget& b = dm.budget;
  o << "Error budget of the DEM baseline (seed 002 errors over the same "
    << (dm.axial ? "axial" : "shear") << " points):\n\n"
    << "| part | " << M << " (%) | phase (%) | phase (deg) |\n|---|---|---|---|\n";
  auto row = [&](const std::string& name, const calibrate::ErrorSummary& e) {
    o << "| " << name << " | " << format_significant(e.Gstar_pct, 3) << " | "
      << format_significant(e.phase_pct, 3) << " | " << format_significant(e.phase_deg, 3)
      << " |\n";
  };
  row("model form (law vs data)", b.model_form);
  row("DEM homogenisation (DEM vs law)", b.dem_homogenisation);
  if (b.integration_measured)
    row("integration (" + b.integrator + " vs exact)", b.integration);
  else
    o << "| integration | 0 | 0 | 0 |\n";
  row("total (DEM vs data)", b.total);
  o << "\nIntegration: " << b.integration_reason << ". Signal reading: "
    << (b.signal_measured
            ? "last two cycles differ by " + format_significant(b.signal_amplitude_pct, 3) +
                  " % in amplitude and " + format_significant(b.signal_phase_deg, 3) +
                  " deg in phase"
            : std::string("not measured (no signal is read in the frequency domain)"))
    << ".\n\n";
}

void report_table6(const DemDiagnosis& dm, const std::string& M, std::ostringstream& o) {
  o << "Errors per temperature (Table 6 style; " << M << " % / phase deg):\n\n"
    << "| T (C) | macro baseline | DEM baseline | macro extended | DEM extended "
       "|\n|---|---|---|---|---|\n";
  const diagnose::dem::Table6 t = diagnose::dem::table6(dm.baseline, dm.extended);
  for (const auto& r : t.rows)
    o << "| " << format_significant(r.T_C, 3) << " | " << cell(r.macro_baseline) << " | "
      << cell(r.dem_baseline) << " | " << cell(r.macro_extended) << " | " << cell(r.dem_extended)
      << " |\n";
  o << "| all | " << cell(t.all.macro_baseline) << " | " << cell(t.all.dem_baseline) << " | "
    << cell(t.all.macro_extended) << " | " << cell(t.all.dem_extended) << " |\n";
}

// The aggregate phase that ran: c, the interaction, the mastic calibration and the gain.
void report_aggregate_done(const DemDiagnosis& dm, std::ostringstream& o) {
  const DemAggregateRun& a = *dm.aggregate;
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
  const diagnose::dem::Table6 t = diagnose::dem::table6(dm.baseline, dm.extended, &a.run);
  for (const auto& r : t.rows)
    o << "| " << format_significant(r.T_C, 3) << " | " << cell(r.dem_baseline) << " | "
      << cell(r.dem_extended) << " | " << cell(*r.dem_aggregate) << " |\n";
  o << "| all | " << cell(t.all.dem_baseline) << " | " << cell(t.all.dem_extended) << " | "
    << cell(*t.all.dem_aggregate) << " |\n";
  o << "| all, phase (%) | " << format_significant(t.all.dem_baseline.phase_pct, 3) << " | "
    << format_significant(t.all.dem_extended.phase_pct, 3) << " | "
    << format_significant(t.all.dem_aggregate->phase_pct, 3) << " |\n";
  o << "\nThe aggregate-phase DEM against the extended law at the data's points (its "
       "homogenisation error: what the mastic calibration leaves of the skeleton-mastic "
       "interaction, and the specimen's inertia): "
    << cell(a.run.dem_vs_law) << ".\n";
}

void report_aggregate(const DemDiagnosis& dm, std::ostringstream& o) {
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
  if (!a.done)
    o << "Not run: " << a.reason << ".\n";
  else
    report_aggregate_done(dm, o);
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
  if (dm.model_I) report_model_I(dm, o);
  report_budget(dm, M, o);
  report_table6(dm, M, o);
  if (dm.aggregate) report_aggregate(dm, o);
  return o.str();
}

// ---- plots

// The budget as two bar charts on a log scale (|X*| %, phase deg); zero and unmeasured parts sit
// at the floor of the axis with their label.
PlotRequest budget_plot(const DemDiagnosis& dm, const std::string& title) {
  const std::string csv = dm.axial ? "error_budget_uniaxial.csv" : "error_budget.csv";
  const ErrorBudget& b = dm.budget;
  double lo = 1e300;
  for (double v : {b.model_form.Gstar_pct, b.model_form.phase_deg, b.dem_homogenisation.Gstar_pct,
                   b.dem_homogenisation.phase_deg, b.integration.Gstar_pct, b.integration.phase_deg,
                   b.signal_amplitude_pct, b.signal_phase_deg})
    if (v > 0.0) lo = std::min(lo, v);
  const double floor = lo < 1e300 ? std::pow(10.0, std::floor(std::log10(lo)) - 1.0) : 1e-6;
  const std::string f = format_value(floor);
  const auto& cols = budget_columns();
  auto panel = [&](const std::string& value, const std::string& label, const std::string& ylabel) {
    const std::string col = cols.number(value);
    const std::string y = "($" + col + ">" + f + "?$" + col + ":" + f + ")";
    return "set ylabel '" + ylabel + "'\nplot '" + csv + "' every ::1 using " +
           cols.number("index") + ":" + y + ":xtic(" + cols.number("part") +
           ") with boxes lc rgb 'steelblue' notitle, '' every ::1 using " + cols.number("index") +
           ":" + y + ":" + cols.number(label) + " with labels offset 0,0.8 notitle\n";
  };
  const std::size_t parts = budget_rows(b).size();
  PlotRequest r;
  r.file = dm.axial ? "diagnose_error_budget_uniaxial.png" : "diagnose_error_budget.png";
  r.script =
      "set multiplot layout 1,2 title " +
      gnuplot_quote(std::string("error budget of the ") + (dm.axial ? "uniaxial " : "") +
                    "DEM baseline: " + title) +
      " noenhanced\nunset key\nset style fill solid 0.6 border -1\nset boxwidth 0.6\n"
      "set logscale y\nset yrange [" +
      f + ":*]\nset format y '10^{%T}'\nset xrange [-0.6:" + std::to_string(parts - 1) +
      ".6]\nset xtics rotate by -30 noenhanced font ',9'\n" +
      panel("Gstar_pct", "Gstar_label", dm.axial ? "mean |E*| error (%)" : "mean |G*| error (%)") +
      panel("phase_deg", "phase_label", "mean phase error (deg)") + "unset multiplot";
  return r;
}

// The master curves and Black diagram: data (the primary rows, |G*| / bT for shear or |E*| / bT
// for axial-only data) against both laws.
std::vector<PlotRequest> law_plots(const std::string& title, const std::string& symbol) {
  const auto& P = points_columns();
  const auto& C = curves_columns();
  auto p = [&](const char* name) { return P.number(name); };
  auto c = [&](const char* name) { return C.number(name); };
  const std::string primary = symbol == "|E*|" ? "axial" : "shear";
  const std::string shear = "(strcol(" + p("kind") + ") eq '" + primary + "' ? ";
  const std::string modulus = "$" + p("modulus_Pa") + "/$" + p("bT");
  const std::string laws_tail = " lc palette title 'data', 'curves.csv' every ::1 using ";
  auto laws = [&](const std::string& base, const std::string& ext) {
    return laws_tail + base +
           " with lines lw 2 dt 2 lc rgb 'red' title 'baseline law', "
           "'curves.csv' every ::1 using " +
           ext +
           " with lines lw 2 lc rgb 'black' title "
           "'extended law'";
  };
  const std::string fr = c("reduced_freq_Hz");
  std::vector<PlotRequest> plots;
  plots.push_back(
      {"diagnose_Gstar.png",
       "set title " + gnuplot_quote(title) +
           " noenhanced\nset logscale xy\nset format x '10^{%T}'\nset format y '10^{%T}'\n"
           "set xlabel 'reduced frequency a_T f (Hz), extended shifts'\nset ylabel '" +
           symbol + " / b_T (Pa)'\nset cblabel 'T (C)'\nplot 'points.csv' every ::1 using " +
           p("reduced_freq_Hz") + ":" + shear + modulus + " : 1/0):" + p("T_C") +
           " with points pt 7 ps 0.6" +
           laws(fr + ":" + c("baseline_Gstar_Pa"), fr + ":" + c("extended_Gstar_Pa"))});
  plots.push_back(
      {"diagnose_phase.png",
       "set title " + gnuplot_quote(title) +
           " noenhanced\nset logscale x\nset format x '10^{%T}'\nset xlabel 'reduced frequency "
           "a_T f (Hz), extended shifts'\nset ylabel 'phase angle (deg)'\nset cblabel 'T (C)'\n"
           "set key bottom left\nplot 'points.csv' every ::1 using " +
           p("reduced_freq_Hz") + ":" + shear + "$" + p("phase_deg") + " : 1/0):" + p("T_C") +
           " with points pt 7 ps 0.6" +
           laws(fr + ":" + c("baseline_phase_deg"), fr + ":" + c("extended_phase_deg"))});
  plots.push_back({"diagnose_black.png",
                   "set title " + gnuplot_quote("Black diagram: " + title) +
                       " noenhanced\nset logscale x\nset format x '10^{%T}'\nset xlabel '" +
                       symbol +
                       " / b_T (Pa)'\nset ylabel 'phase angle (deg)'\nset cblabel 'T (C)'\nset key "
                       "bottom left\n"
                       "plot 'points.csv' every ::1 using " +
                       shear + modulus + " : 1/0):" + p("phase_deg") + ":" + p("T_C") +
                       " with points pt 7 ps 0.6" +
                       laws(c("baseline_Gstar_Pa") + ":" + c("baseline_phase_deg"),
                            c("extended_Gstar_Pa") + ":" + c("extended_phase_deg"))});
  return plots;
}

// The residuals of both laws by reduced frequency (each law's own shifts) and by temperature.
std::vector<PlotRequest> residual_plots(const std::string& title, const std::string& symbol) {
  const auto& P = points_columns();
  auto p = [&](const char* name) { return P.number(name); };
  // One panel: baseline residuals at x_base, extended ones at x_ext, for the two columns.
  auto panel = [&](const std::string& x_base, const std::string& x_ext, const char* base,
                   const char* ext) {
    return "plot 'points.csv' every ::1 using " + x_base + ":" + p(base) +
           " with points pt 6 ps 0.6 lc rgb 'red' title 'baseline', 'points.csv' every ::1 using " +
           x_ext + ":" + p(ext) +
           " with points pt 7 ps 0.5 lc rgb 'black' title 'extended', 0 with lines lc rgb 'gray' "
           "notitle\n";
  };
  const std::string fb = p("baseline_reduced_freq_Hz"), fe = p("reduced_freq_Hz");
  const std::string tb = "($" + p("T_C") + "-0.6)", te = "($" + p("T_C") + "+0.6)";
  std::vector<PlotRequest> plots;
  plots.push_back(
      {"residuals_frequency.png",
       "set title " + gnuplot_quote("residuals (model - data): " + title) +
           " noenhanced\nset multiplot layout 2,1\nset logscale x\nset format x '10^{%T}'\n"
           "set ylabel '" +
           symbol + " (%)'\n" + panel(fb, fe, "baseline_dGstar_pct", "extended_dGstar_pct") +
           "set xlabel 'reduced frequency a_T f (Hz), each law''s shifts'\nset ylabel 'phase "
           "(deg)'\nunset title\n" +
           panel(fb, fe, "baseline_dphase_deg", "extended_dphase_deg") + "unset multiplot"});
  plots.push_back(
      {"residuals_temperature.png",
       "set title " + gnuplot_quote("residuals (model - data) by temperature: " + title) +
           " noenhanced\nset multiplot layout 2,1\nset ylabel '" + symbol + " (%)'\n" +
           panel(tb, te, "baseline_dGstar_pct", "extended_dGstar_pct") +
           "set xlabel 'T (C)'\nset ylabel 'phase (deg)'\nunset title\n" +
           panel(tb, te, "baseline_dphase_deg", "extended_dphase_deg") + "unset multiplot"});
  return plots;
}

// Every plot (with gnuplot), into run.files and run.plot_note.
void draw_diagnose_plots(const std::string& dir, DiagnoseRun& run) {
  const Diagnosis& d = run.diagnosis;
  const std::string title = (d.material.empty() ? std::string("material") : d.material) + ": " +
                            d.model_name + " baseline vs extended (" +
                            (d.causes.empty() ? "" : d.causes.front().id) + ")";
  std::vector<PlotRequest> plots = law_plots(title, d.modulus_symbol);
  for (auto& r : residual_plots(title, d.modulus_symbol)) plots.push_back(std::move(r));
  if (run.dem) plots.push_back(budget_plot(*run.dem, title));
  if (run.dem_uniaxial) plots.push_back(budget_plot(*run.dem_uniaxial, title));
  const PlotOutcome po = draw_plots(dir, "diagnose_plots.gp", plots);
  run.plot_note = po.note;
  for (const auto& f : po.files) run.files.push_back(f);
}

// ---- extended_material.toml

// The extended law as a material file (shear law, shift table, vertical shifts), when it has one;
// returns a note when it could not be written.
std::string write_extended_material(const std::string& path, const DiagnoseRunOptions& opt,
                                    DiagnoseRun& run) {
  const Diagnosis& d = run.diagnosis;
  if (d.extended.axial || d.extended.T_C.size() < 2) return "";
  if (d.extended.second)
    return "extended_material.toml not written: the extended law has two mechanisms with their own "
           "shifts, which a material file (one law, one shift function) cannot hold; "
           "diagnosis.json holds both (extended.second_mechanism), and --dem runs it";
  try {
    io::MaterialFile mf{d.extended.shear, ShiftFunction::table(d.extended.T_C, d.extended.log10_aT),
                        std::nullopt, std::nullopt, std::nullopt};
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
    io::write_material_file(path, mf);
    run.files.push_back(path);
  } catch (const Error& e) {
    return std::string("extended_material.toml not written: ") + e.what();
  }
  return "";
}

}  // namespace

void write_outputs(const DiagnoseRunOptions& opt, std::chrono::steady_clock::time_point t_run,
                   DiagnoseRun& run) {
  std::error_code ec;
  std::filesystem::create_directories(opt.out_dir, ec);
  if (ec) throw Error("cannot create output directory " + opt.out_dir + ": " + ec.message());
  const std::filesystem::path dir(opt.out_dir);
  auto path = [&](const char* name) { return (dir / name).string(); };
  const Diagnosis& d = run.diagnosis;
  // The CSV texts are made and checked (no NaN or inf) before anything is written.
  const std::string points_text = points_csv(d), curves_text = curves_csv(d);
  require_finite_csv(points_text, path("points.csv"));
  require_finite_csv(curves_text, path("curves.csv"));
  io::write_file_atomic(path("points.csv"), points_text);
  io::write_file_atomic(path("curves.csv"), curves_text);
  run.files = {path("diagnosis.json"), path("report.md"), path("points.csv"), path("curves.csv")};
  if (run.dem) {
    io::write_file_atomic(path("error_budget.csv"), budget_csv(run.dem->budget));
    run.files.push_back(path("error_budget.csv"));
  }
  if (run.dem_uniaxial) {
    io::write_file_atomic(path("error_budget_uniaxial.csv"), budget_csv(run.dem_uniaxial->budget));
    run.files.push_back(path("error_budget_uniaxial.csv"));
  }
  if (run.predicted_baseline) {
    for (const auto& [name, P] : {std::pair<const char*, const calibrate::PointPrediction*>{
                                      "predicted_points_baseline.csv", &*run.predicted_baseline},
                                  {"predicted_points_extended.csv", &*run.predicted_extended}}) {
      const std::string text = point_prediction_csv(*P);
      require_finite_csv(text, path(name));
      io::write_file_atomic(path(name), text);
      run.files.push_back(path(name));
    }
  }
  const std::string material_note =
      write_extended_material(path("extended_material.toml"), opt, run);
  if (opt.plots)
    draw_diagnose_plots(opt.out_dir, run);
  else
    run.plot_note = "plots not requested";
  json j = diagnosis_json(opt, run, material_note);
  run.files.push_back(path("summary.json"));
  j["files"] = run.files;
  require_finite_json(j, path("diagnosis.json"));
  io::write_file_atomic(path("report.md"),
                        report_md(run) + (run.dem ? dem_report(*run.dem) : std::string()) +
                            (run.dem_uniaxial ? dem_report(*run.dem_uniaxial) : std::string()));
  io::write_file_atomic(path("diagnosis.json"), j.dump(2) + "\n");
  write_run_summary(opt.out_dir, "diagnose", j["inputs"],
                    summary_results(j, path("diagnosis.json")), seconds_since(t_run), run.files);
}

}  // namespace vedem::diagnose_output
