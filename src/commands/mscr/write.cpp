// The outputs of `vedem mscr` (write.hpp).
#include "commands/mscr/write.hpp"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/version.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/io/csv.hpp"
#include "vedem/run/finite_results.hpp"
#include "vedem/run/plot.hpp"
#include "vedem/run/run_summary.hpp"

namespace vedem::mscr_command {

namespace {

using ojson = nlohmann::ordered_json;
namespace fs = std::filesystem;

std::string fmt(double x) { return format_significant(x, 3); }

// predicted.<law>: the data file's names for the default stresses, and every stress listed.
ojson result_json(const MscrResult& r) {
  ojson j;
  for (const auto& s : r.per_stress)
    j["R_" + kpa_label(s.stress_Pa) + "kPa_fraction"] = s.R_fraction;
  for (const auto& s : r.per_stress)
    j["Jnr_" + kpa_label(s.stress_Pa) + "kPa_1_kPa"] = s.Jnr_1_kPa();
  j["R_diff_fraction"] = r.R_diff_fraction;
  j["Jnr_diff_fraction"] = r.Jnr_diff_fraction;
  return j;
}

// errors.<law> against the measured means (Jnr relative, R absolute) and the targets.
ojson error_json(const MscrResult& r, const calibrate::MscrSummary& m) {
  const double s0 = r.per_stress.front().stress_Pa, s1 = r.per_stress.back().stress_Pa;
  const auto& a = r.at(s0);
  const auto& b = r.at(s1);
  const std::string l0 = kpa_label(s0), l1 = kpa_label(s1);
  ojson j;
  j["Jnr_" + l0 + "kPa_rel"] = a.Jnr_1_kPa() / m.Jnr_01 - 1.0;
  j["R_" + l0 + "kPa_abs"] = a.R_fraction - m.R_01;
  j["Jnr_" + l1 + "kPa_rel"] = b.Jnr_1_kPa() / m.Jnr_32 - 1.0;
  j["R_" + l1 + "kPa_abs"] = b.R_fraction - m.R_32;
  j["within_targets"] = {{"Jnr_" + l0 + "kPa", std::abs(a.Jnr_1_kPa() / m.Jnr_01 - 1.0) <= 0.2},
                         {"R_" + l0 + "kPa", std::abs(a.R_fraction - m.R_01) <= 0.03},
                         {"Jnr_" + l1 + "kPa", std::abs(b.Jnr_1_kPa() / m.Jnr_32 - 1.0) <= 0.2},
                         {"R_" + l1 + "kPa", std::abs(b.R_fraction - m.R_32) <= 0.03}};
  j["high_stress_misfit"] = calibrate::mscr_high_stress_misfit(r, m, s1);
  return j;
}

ojson measured_json(const calibrate::MscrSummary& m, const std::string& file) {
  return {{"file", file},
          {"material", m.material},
          {"T_C", m.T_C},
          {"replicates", m.replicates},
          {"R_0.1kPa_fraction", m.R_01},
          {"R_3.2kPa_fraction", m.R_32},
          {"Jnr_0.1kPa_1_kPa", m.Jnr_01},
          {"Jnr_3.2kPa_1_kPa", m.Jnr_32},
          {"sd",
           {{"R_0.1kPa_fraction", m.sd_R_01},
            {"R_3.2kPa_fraction", m.sd_R_32},
            {"Jnr_0.1kPa_1_kPa", m.sd_Jnr_01},
            {"Jnr_3.2kPa_1_kPa", m.sd_Jnr_32}}}};
}

ojson protocol_json(const MscrProtocol& p) {
  return {{"standard", p.conditioning_cycles == 0
                           ? "AASHTO T 350-19 (no conditioning cycles)"
                           : "AASHTO T 350 with conditioning cycles (as T 350-14)"},
          {"stresses_Pa", p.stresses_Pa},
          {"cycles", p.cycles},
          {"creep_s", p.creep_s},
          {"recovery_s", p.recovery_s},
          {"conditioning_cycles", p.conditioning_cycles},
          {"load_steps", "ideal (applied and removed at once)"}};
}

ojson diagnosis_json(const diagnose::MscrDiagnosis& d) {
  ojson causes = ojson::array();
  for (const auto& c : d.causes) {
    ojson x = {{"id", c.id},
               {"score", c.score},
               {"where", c.where},
               {"evidence", c.evidence},
               {"evidence_agrees", c.evidence_agrees}};
    if (c.error_before) x["error_before"] = *c.error_before;
    if (c.error_after) x["error_after"] = *c.error_after;
    causes.push_back(x);
  }
  ojson sens = ojson::array();
  for (const auto& s : d.sensitivities) {
    ojson x = {{"kind", s.kind}, {"what", s.what}};
    if (s.error.empty()) {
      x["R_0.1kPa_fraction"] = s.R_01;
      x["Jnr_0.1kPa_1_kPa"] = s.Jnr_01;
      x["dR_0.1kPa"] = s.dR_01;
      x["dJnr_0.1kPa_pct"] = s.dJnr_01_pct;
    } else {
      x["error"] = s.error;
    }
    sens.push_back(x);
  }
  ojson bands = ojson::array();
  for (const auto& b : d.time_bands)
    bands.push_back(
        {{"tau_s", std::isfinite(b.tau_lo_s) ? ojson(b.tau_lo_s) : ojson("inf (free dashpot)")},
         {"element", b.tau_lo_s == 0.0           ? "free spring"
                     : std::isfinite(b.tau_lo_s) ? "Kelvin"
                                                 : "free dashpot"},
         {"Jnr_share", b.Jnr_share},
         {"recovered_share", b.recovered_share}});
  const auto& B = d.baseline;
  ojson j;
  j["causes"] = causes;
  j["sensitivities"] = sens;
  j["reduced_times"] = {{"data_omega_reduced_rad_s", {B.data_omega_min, B.data_omega_max}},
                        {"protocol_omega_rad_s", {B.protocol_omega_min, B.protocol_omega_max}},
                        {"data_cover_protocol", d.data_cover_protocol},
                        {"elements", bands}};
  if (d.measured)
    j["split"] = {{"e1_per_stress_0.1kPa_1_kPa", d.e1_01},
                  {"e1_per_stress_3.2kPa_1_kPa", d.e1_32},
                  {"d_e1_over_d_Jnr_measured", d.split_ratio},
                  {"d_e1_over_d_Jnr_memory_law", d.split_ratio_memory},
                  {"thinning_stress_Pa_matched", d.thinning_stress_Pa}};
  return j;
}

ojson dem_json(const MscrDemRun& d) {
  const auto law = [&](const MscrDemLawRun& r) {
    ojson j = result_json(r.dem.mscr);
    ojson ratio = ojson::object();
    for (std::size_t i = 0; i < r.dem.mscr.per_stress.size(); ++i)
      ratio["Jnr_" + kpa_label(r.dem.mscr.per_stress[i].stress_Pa) + "kPa"] =
          r.dem.mscr.per_stress[i].Jnr_1_Pa / r.macro_ramped.per_stress[i].Jnr_1_Pa;
    j["Jnr_ratio_to_macro_ramped"] = ratio;
    j["macro_ramped"] = result_json(r.macro_ramped);
    const IntegratorSummary& s = r.dem.summary;
    j["integrator"] = {{"kind", s.integrator},
                       {"linear_solver", s.linear_solver},
                       {"steps", s.steps},
                       {"rhs_evals", s.rhs_evals},
                       {"jac_evals", s.jac_evals},
                       {"factorizations", s.factorizations},
                       {"newton_conv_fails", s.newton_conv_fails},
                       {"mass_scale", s.mass_scale}};
    j["wall_s"] = r.dem.wall_s;
    return j;
  };
  return {{"scenario", d.scenario},
          {"particles", d.particles},
          {"contacts", d.contacts},
          {"delta", d.delta},
          {"delta_spread", d.delta_spread},
          {"alpha", d.alpha},
          {"rtol", d.rtol},
          {"build_and_delta_s", d.build_s},
          {"what",
           "the fitted law in every bond (Model II, delta calibrated at 0.01 and 1 Hz); "
           "macro_ramped: the law under the same ramped load. Linear bonds reproduce the "
           "law up to the factor delta absorbs (R equal, Jnr ratio constant); with "
           "flow-memory bonds the bond strains differ from the plate strain (torsion), so "
           "the DEM's memory loss is its own"},
          {"linear", law(d.linear)},
          {"extended", law(d.extended)}};
}

std::vector<double> isotherm_temperatures(const calibrate::FitResult& f) {
  std::vector<double> T;
  for (const auto& t : f.per_temperature) T.push_back(t.T_C);
  return T;
}

ojson calibration_json(const calibrate::MscrPrediction& p) {
  ojson outl = ojson::array();
  for (const auto& o : p.outliers)
    outl.push_back({{"rep", o.rep}, {"T_C", o.T_C}, {"text", o.text}});
  return {
      {"model", p.fit.model_choice},
      {"Tref_C", p.fit.shift.Tref_C()},
      {"shift", p.fit.shift.kind_name()},
      {"replicates_used", p.replicates_used},
      {"replicates_left_out", outl},
      {"fit_errors",
       {{"Gstar_pct", p.fit.overall.Gstar_pct},
        {"phase_pct", p.fit.overall.phase_pct},
        {"phase_deg", p.fit.overall.phase_deg}}},
      {"Cm_Pa_s", p.fit.model.has_free_dashpot() ? ojson(p.fit.model.Cm_Pa_s()) : ojson(nullptr)},
      {"kelvin_elements", p.fit.model.kelvin_count()},
      {"isotherms_C", isotherm_temperatures(p.fit)},
      {"isotherm_window",
       {{"bracketed", p.bracketed}, {"why", p.window_reason}, {"tref_shift", p.tref_shift}}},
      {"flow_viscosity_Pa_s", p.flow_viscosity_Pa_s},
      {"memory_strain_law",
       p.extended.memory_strain ? ojson(*p.extended.memory_strain) : ojson(nullptr)}};
}

// Curve and cycle tables of both laws.
void write_tables(const diagnose::MscrDiagnosis& d, const MscrProtocol& P, const fs::path& dir,
                  std::vector<std::string>& files) {
  const auto& B = d.baseline;
  std::vector<double> t;
  for (int k = 0; k < P.total_cycles(); ++k) {
    const double tk = P.cycle_start_s(k);
    for (int i = 0; i < 20; ++i) t.push_back(tk + P.creep_s * (i + 1) / 20.0);
    for (int i = 0; i < 30; ++i) t.push_back(tk + P.creep_s + P.recovery_s * (i + 1) / 30.0);
  }
  const auto lin = mscr_strain_curve(B.linear, P, t);
  const auto ext = mscr_strain_curve(B.extended, P, t);
  std::ostringstream c;
  c << "t_s,cycle,stress_Pa,block,strain_linear,strain_extended,strain_linear_in_block,"
       "strain_extended_in_block\n";
  // "in block": from the start of the block of cycles at this stress.
  double lin0 = 0.0, ext0 = 0.0;
  int block = -2;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const int k =
        std::min(P.total_cycles() - 1, static_cast<int>(std::floor((t[i] - 1e-12) / P.period_s())));
    const int b = std::max(0, P.cycle_stress_index(k));
    if (b != block) {
      block = b;
      const double start = P.cycle_start_s(b == 0 ? 0 : P.conditioning_cycles + b * P.cycles);
      lin0 = start > 0 ? mscr_strain_curve(B.linear, P, {start})[0] : 0.0;
      ext0 = start > 0 ? mscr_strain_curve(B.extended, P, {start})[0] : 0.0;
    }
    const bool on = t[i] - P.cycle_start_s(k) <= P.creep_s + 1e-12;
    c << io::csv_number(t[i]) << ',' << k + 1 << ','
      << io::csv_number(on ? P.cycle_stress_Pa(k) : 0.0) << ',' << b << ','
      << io::csv_number(lin[i]) << ',' << io::csv_number(ext[i]) << ','
      << io::csv_number(lin[i] - lin0) << ',' << io::csv_number(ext[i] - ext0) << '\n';
  }
  std::ostringstream y;
  y << "law,cycle,stress_Pa,evaluated,e0,ec,er,R_fraction,Jnr_1_kPa\n";
  const auto rows = [&](const char* law, const MscrResult& r) {
    for (const auto& x : r.cycles)
      y << law << ',' << x.k + 1 << ',' << io::csv_number(x.stress_Pa) << ','
        << (x.stress_index >= 0 ? 1 : 0) << ',' << io::csv_number(x.e0) << ','
        << io::csv_number(x.ec) << ',' << io::csv_number(x.er) << ',' << io::csv_number(x.R())
        << ',' << io::csv_number(x.Jnr_1_Pa() * 1e3) << '\n';
  };
  rows("linear", B.linear_result);
  rows("extended", B.extended_result);
  const std::string cf = (dir / "mscr_curve.csv").string(), yf = (dir / "mscr_cycles.csv").string();
  require_finite_csv(c.str(), cf);
  require_finite_csv(y.str(), yf);
  io::write_file_atomic(cf, c.str());
  io::write_file_atomic(yf, y.str());
  files.push_back(cf);
  files.push_back(yf);
}

std::string report_md(const MscrRun& run, const MscrRunOptions& opt, const MscrProtocol& P) {
  const auto& d = *run.diagnosis;
  const auto& B = d.baseline;
  std::ostringstream o;
  o << "# MSCR prediction of " << opt.material << " at " << fmt(B.fit.shift.Tref_C()) << " C\n\n";
  o << "Protocol: " << protocol_json(P)["standard"].get<std::string>() << ", " << P.cycles
    << " cycles of " << fmt(P.creep_s) << " s creep + " << fmt(P.recovery_s)
    << " s recovery per stress. Law from the sweeps of " << opt.data << ": " << B.fit.model_choice
    << ", replicates used:";
  for (int r : B.replicates_used) o << " " << r;
  o << "; isotherms:";
  for (double T : isotherm_temperatures(B.fit)) o << " " << fmt(T);
  o << " C (" << B.window_reason
    << "). Extended law: flow-memory loss with gamma_cr = " << fmt(run.constants.memory_strain)
    << " (" << run.constants.source
    << "), counted in creep-recovery flow strain (flow viscosity over one cycle eta_cr = "
    << fmt(B.flow_viscosity_Pa_s) << " Pa s), so gamma_c = "
    << (B.extended.memory_strain ? fmt(*B.extended.memory_strain) : std::string("none"))
    << " for this law.\n\n";
  for (const auto& x : B.outliers) o << "Left out: " << x.text << ".\n\n";
  o << "| | R " << kpa_label(P.stresses_Pa.front()) << " kPa | R "
    << kpa_label(P.stresses_Pa.back()) << " kPa | Jnr " << kpa_label(P.stresses_Pa.front())
    << " kPa (1/kPa) | Jnr " << kpa_label(P.stresses_Pa.back())
    << " kPa (1/kPa) |\n|---|---|---|---|---|\n";
  const auto row = [&](const char* name, const MscrResult& r) {
    o << "| " << name << " | " << fmt(r.per_stress.front().R_fraction) << " | "
      << fmt(r.per_stress.back().R_fraction) << " | " << fmt(r.per_stress.front().Jnr_1_kPa())
      << " | " << fmt(r.per_stress.back().Jnr_1_kPa()) << " |\n";
  };
  row("linear", B.linear_result);
  row("extended", B.extended_result);
  if (d.measured)
    o << "| measured (mean of " << d.measured->replicates << ") | " << fmt(d.measured->R_01)
      << " | " << fmt(d.measured->R_32) << " | " << fmt(d.measured->Jnr_01) << " | "
      << fmt(d.measured->Jnr_32) << " |\n";
  if (run.dem) {
    const auto& D = *run.dem;
    o << "\n## Through the DEM (" << D.scenario << ": " << D.particles << " particles, delta "
      << fmt(D.delta) << ")\n\n| bonds | R " << kpa_label(P.stresses_Pa.front()) << " | R "
      << kpa_label(P.stresses_Pa.back()) << " | Jnr / macro " << kpa_label(P.stresses_Pa.front())
      << " | Jnr / macro " << kpa_label(P.stresses_Pa.back())
      << " | macro R (same ramps) | steps | wall s |\n|---|---|---|---|---|---|---|---|\n";
    for (const MscrDemLawRun* r : {&D.linear, &D.extended}) {
      const auto& a = r->dem.mscr.per_stress;
      const auto& m = r->macro_ramped.per_stress;
      o << "| " << r->law << " | " << fmt(a.front().R_fraction) << " | " << fmt(a.back().R_fraction)
        << " | " << fmt(a.front().Jnr_1_Pa / m.front().Jnr_1_Pa) << " | "
        << fmt(a.back().Jnr_1_Pa / m.back().Jnr_1_Pa) << " | " << fmt(m.front().R_fraction) << " / "
        << fmt(m.back().R_fraction) << " | " << r->dem.summary.steps << " | " << fmt(r->dem.wall_s)
        << " |\n";
    }
  }
  o << "\n## Causes (ranked)\n\n";
  for (const auto& c : d.causes)
    o << "- **" << c.id << "** (score " << fmt(c.score) << ")"
      << (c.where.empty() ? "" : ": " + c.where) << ". " << c.evidence << "\n";
  o << "\n## What the linear prediction at " << kpa_label(P.stresses_Pa.front())
    << " kPa rests on\n\n| alternative | R | Jnr (1/kPa) | dR | dJnr |\n|---|---|---|---|---|\n";
  for (const auto& s : d.sensitivities) {
    if (!s.error.empty()) {
      o << "| " << s.what << " | failed: " << s.error << " | | | |\n";
      continue;
    }
    o << "| " << s.what << " | " << fmt(s.R_01) << " | " << fmt(s.Jnr_01) << " | " << fmt(s.dR_01)
      << " | " << fmt(s.dJnr_01_pct) << " % |\n";
  }
  o << "\nReduced times: the data span " << fmt(B.data_omega_min) << ".." << fmt(B.data_omega_max)
    << " rad/s at " << fmt(B.fit.shift.Tref_C()) << " C; the protocol probes "
    << fmt(B.protocol_omega_min) << ".." << fmt(B.protocol_omega_max) << " rad/s ("
    << (d.data_cover_protocol ? "covered" : "NOT covered: the prediction extrapolates") << ").\n";
  o << "Shares of Jnr and of the recovered strain at " << kpa_label(P.stresses_Pa.front())
    << " kPa by element (retardation time):\n\n| element | tau (s) | Jnr share | recovered share "
       "|\n|---|---|---|---|\n";
  for (const auto& b : d.time_bands)
    o << "| "
      << (b.tau_lo_s == 0.0           ? "free spring"
          : std::isfinite(b.tau_lo_s) ? "Kelvin"
                                      : "free dashpot")
      << " | " << (std::isfinite(b.tau_lo_s) ? fmt(b.tau_lo_s) : std::string("inf")) << " | "
      << fmt(b.Jnr_share) << " | " << fmt(b.recovered_share) << " |\n";
  return o.str();
}

}  // namespace

std::string kpa_label(double stress_Pa) { return format_value(stress_Pa / 1e3); }

void write_outputs(MscrRun& run, const MscrRunOptions& opt,
                   const calibrate::MscrPredictionOptions& po, double wall_s) {
  const fs::path dir(opt.out_dir);
  ojson inputs = {{"data", opt.data},
                  {"dem", opt.dem},
                  {"material", opt.material},
                  {"temp_C", opt.fit_constants ? ojson(nullptr) : ojson(po.temp_C)},
                  {"measured", opt.measured},
                  {"constants", opt.fit_constants ? std::string() : run.constants.source},
                  {"conditioning_cycles", opt.conditioning_cycles},
                  {"fit_constants", opt.fit_constants}};
  ojson results;
  if (run.constants_fit) {
    const auto& F = *run.constants_fit;
    std::ostringstream t;
    t << "# vedem MSCR constants: the memory strain gamma_cr [-] of the flow-memory law\n"
      << "# (include/vedem/rheology/flow_memory_law.hpp), counted in creep-recovery flow strain\n"
      << "# and common to all binders: a binder's law takes gamma_c = gamma_cr eta_cr / C_m\n"
      << "# (memory_strain_from_cycle_constant). Fitted by `vedem mscr --fit-constants`\n"
      << "# (calibrate/memory_strain_fit.hpp): each binder's law from its own sweeps\n"
      << "# (--isotherms " << opt.isotherms << "), gamma_cr minimising the 3.2 kPa misfit in\n"
      << "# target units.\n"
      << "memory_strain = " << format_value(F.memory_strain) << "\n"
      << "fitted_on = \"";
    for (std::size_t i = 0; i < F.binders.size(); ++i)
      t << (i ? ", " : "") << F.binders[i].material;
    t << " (" << opt.measured << ", sweeps " << opt.data << "), "
      << (po.protocol.conditioning_cycles == 0 ? "T 350-19" : "with conditioning cycles")
      << "\"\n\n[fit]\n"
      << "objective = " << format_value(F.objective) << "\nleave_one_out = [\n";
    for (const auto& l : F.leave_one_out)
      t << "  { material = \"" << l.material
        << "\", memory_strain = " << format_value(l.memory_strain) << " },\n";
    t << "]\n";
    const std::string cfile = (dir / "mscr_constants.toml").string();
    io::write_file_atomic(cfile, t.str());
    run.files.push_back(cfile);
    ojson binders = ojson::array();
    for (std::size_t i = 0; i < F.binders.size(); ++i) {
      const auto& b = F.binders[i];
      binders.push_back({{"material", b.material},
                         {"model", b.prediction.fit.model_choice},
                         {"replicates_used", b.prediction.replicates_used},
                         {"measured", measured_json(b.measured, opt.measured)},
                         {"predicted",
                          {{"linear", result_json(b.prediction.linear_result)},
                           {"extended", result_json(b.prediction.extended_result)}}},
                         {"errors",
                          {{"linear", error_json(b.prediction.linear_result, b.measured)},
                           {"extended", error_json(b.prediction.extended_result, b.measured)}}},
                         {"leave_one_out",
                          {{"memory_strain", F.leave_one_out[i].memory_strain},
                           {"predicted", result_json(F.leave_one_out[i].predicted)},
                           {"errors", error_json(F.leave_one_out[i].predicted, b.measured)}}}});
    }
    results = {
        {"memory_strain", F.memory_strain}, {"objective", F.objective}, {"binders", binders}};
    const std::string jf = (dir / "constants_fit.json").string();
    ojson j = {{"vedem_version", kVersion},
               {"command", "mscr"},
               {"inputs", inputs},
               {"protocol", protocol_json(po.protocol)},
               {"results", results}};
    require_finite_json(j, jf);
    io::write_file_atomic(jf, j.dump(2) + "\n");
    run.files.push_back(jf);
  } else {
    const auto& d = *run.diagnosis;
    const auto& B = d.baseline;
    ojson j;
    j["vedem_version"] = kVersion;
    j["command"] = "mscr";
    j["inputs"] = inputs;
    j["material"] = opt.material;
    j["temp_C"] = po.temp_C;
    j["protocol"] = protocol_json(po.protocol);
    j["constants"] = {{"memory_strain", run.constants.memory_strain},
                      {"source", run.constants.source},
                      {"fitted_on", run.constants.fitted_on}};
    j["calibration"] = calibration_json(B);
    j["predicted"] = {{"linear", result_json(B.linear_result)},
                      {"extended", result_json(B.extended_result)}};
    if (d.measured) {
      j["measured"] = measured_json(*d.measured, opt.measured);
      j["errors"] = {{"linear", error_json(B.linear_result, *d.measured)},
                     {"extended", error_json(B.extended_result, *d.measured)}};
    }
    j["diagnosis"] = diagnosis_json(d);
    if (run.dem) j["dem"] = dem_json(*run.dem);
    write_tables(d, po.protocol, dir, run.files);
    if (opt.plots) {
      const std::string s0 = kpa_label(po.protocol.stresses_Pa.front()),
                        s1 = kpa_label(po.protocol.stresses_Pa.back());
      std::vector<PlotRequest> plots;
      const std::string title = opt.material + " at " + fmt(po.temp_C) + " C";
      for (int b = 0; b < static_cast<int>(po.protocol.stresses_Pa.size()); ++b) {
        const std::string lab = kpa_label(po.protocol.stresses_Pa[b]);
        plots.push_back(
            {"mscr_strain_" + lab + "kPa.png",
             "set title " + gnuplot_quote(title + ": MSCR cycles at " + lab + " kPa") +
                 "\nset datafile separator ','\nset autoscale xfix\nset xlabel 'time (s)'\nset "
                 "ylabel "
                 "'shear strain since the first " +
                 lab +
                 " kPa cycle (-)'\nset key top left\n"
                 "plot 'mscr_curve.csv' every ::1 using 1:($4==" +
                 std::to_string(b) +
                 " ? $7 : 1/0) with lines lw 2 title 'linear GK law', "
                 "'mscr_curve.csv' every ::1 using 1:($4==" +
                 std::to_string(b) +
                 " ? $8 : 1/0) with lines lw 2 dt 2 title 'extended (flow-memory) law'"});
      }
      if (d.measured) {
        // mscr_summary.csv: the four values of T 350, predicted by both laws and measured.
        const auto& m = *d.measured;
        const auto& L = B.linear_result;
        const auto& E = B.extended_result;
        const double S0 = po.protocol.stresses_Pa.front(), S1 = po.protocol.stresses_Pa.back();
        std::ostringstream t;
        t << "quantity,linear,extended,measured,measured_sd\n"
          << "R_" << s0 << "kPa," << io::csv_number(L.at(S0).R_fraction) << ','
          << io::csv_number(E.at(S0).R_fraction) << ',' << io::csv_number(m.R_01) << ','
          << io::csv_number(m.sd_R_01) << "\nR_" << s1 << "kPa,"
          << io::csv_number(L.at(S1).R_fraction) << ',' << io::csv_number(E.at(S1).R_fraction)
          << ',' << io::csv_number(m.R_32) << ',' << io::csv_number(m.sd_R_32) << "\nJnr_" << s0
          << "kPa," << io::csv_number(L.at(S0).Jnr_1_kPa()) << ','
          << io::csv_number(E.at(S0).Jnr_1_kPa()) << ',' << io::csv_number(m.Jnr_01) << ','
          << io::csv_number(m.sd_Jnr_01) << "\nJnr_" << s1 << "kPa,"
          << io::csv_number(L.at(S1).Jnr_1_kPa()) << ',' << io::csv_number(E.at(S1).Jnr_1_kPa())
          << ',' << io::csv_number(m.Jnr_32) << ',' << io::csv_number(m.sd_Jnr_32) << '\n';
        const std::string sf = (dir / "mscr_summary.csv").string();
        require_finite_csv(t.str(), sf);
        io::write_file_atomic(sf, t.str());
        run.files.push_back(sf);
        const std::string bars =
            "set datafile separator ','\nset style data histograms\nset style histogram "
            "errorbars gap 2 lw 1\nset style fill solid 0.6 border -1\n"
            "set grid ytics\n";
        plots.push_back({"mscr_summary.png",
                         "set termoption noenhanced\nset multiplot layout 1,2 title " +
                             gnuplot_quote(title + ": predicted from the sweeps vs measured "
                                                   "(replicate mean and sd)") +
                             "\n" + bars +
                             "set key below\nset ylabel 'R (fraction)'\nset yrange [0:*]\nplot "
                             "'mscr_summary.csv' every ::1::2 using 2:(0):xtic(1) title 'linear', "
                             "'' every ::1::2 using 3:(0) title 'extended', '' every ::1::2 using "
                             "4:5 title 'measured'\nset ylabel 'Jnr (1/kPa)'\nplot "
                             "'mscr_summary.csv' every ::3::4 using 2:(0):xtic(1) title 'linear', "
                             "'' every ::3::4 using 3:(0) title 'extended', '' every ::3::4 using "
                             "4:5 title 'measured'\nunset multiplot"});
      }
      const PlotOutcome po2 = draw_plots(opt.out_dir, "mscr_plots.gp", plots);
      j["plots"] = po2.note;
      for (const auto& f : po2.files) run.files.push_back(f);
    } else {
      j["plots"] = "plots not requested";
    }
    const std::string md = (dir / "report.md").string();
    io::write_file_atomic(md, report_md(run, opt, po.protocol));
    run.files.push_back(md);
    const std::string jf = (dir / "mscr.json").string();
    run.files.push_back(jf);
    run.files.push_back((dir / "summary.json").string());
    j["files"] = run.files;
    require_finite_json(j, jf);
    io::write_file_atomic(jf, j.dump(2) + "\n");
    results = {{"material", opt.material}, {"predicted", j["predicted"]}};
    if (d.measured) results["errors"] = j["errors"];
    results["named_cause"] = d.causes.front().id;
    if (run.dem) {
      results["dem"] = {{"linear", result_json(run.dem->linear.dem.mscr)},
                        {"extended", result_json(run.dem->extended.dem.mscr)},
                        {"wall_s", run.dem->linear.dem.wall_s + run.dem->extended.dem.wall_s}};
    }
    results["details"] = jf;
  }
  if (run.constants_fit) run.files.push_back((dir / "summary.json").string());
  write_run_summary(opt.out_dir, "mscr", inputs, results, wall_s, run.files);
}

std::vector<std::string> report_lines(const MscrRun& run, const MscrRunOptions& opt,
                                      double wall_s) {
  std::vector<std::string> L;
  if (run.constants_fit) {
    const auto& F = *run.constants_fit;
    L.push_back("vedem mscr: memory_strain gamma_cr = " + fmt(F.memory_strain) + " fitted on " +
                std::to_string(F.binders.size()) + " binders (misfit " + fmt(F.objective) + ")");
    for (std::size_t i = 0; i < F.binders.size(); ++i) {
      const auto& b = F.binders[i];
      const auto& l = F.leave_one_out[i];
      const auto& lin = b.prediction.linear_result;
      L.push_back(
          "  " + b.material + ": measured R " + fmt(b.measured.R_01) + "/" + fmt(b.measured.R_32) +
          " Jnr " + fmt(b.measured.Jnr_01) + "/" + fmt(b.measured.Jnr_32) + "; linear R " +
          fmt(lin.per_stress.front().R_fraction) + "/" + fmt(lin.per_stress.back().R_fraction) +
          " Jnr " + fmt(lin.per_stress.front().Jnr_1_kPa()) + "/" +
          fmt(lin.per_stress.back().Jnr_1_kPa()) + "; left out: gamma_cr " + fmt(l.memory_strain) +
          " -> R3.2 " + fmt(l.predicted.per_stress.back().R_fraction) + " Jnr3.2 " +
          fmt(l.predicted.per_stress.back().Jnr_1_kPa()));
    }
  } else {
    const auto& d = *run.diagnosis;
    const auto& B = d.baseline;
    const auto line = [&](const char* name, const MscrResult& r) {
      return std::string("  ") + name + ": R " + fmt(r.per_stress.front().R_fraction) + " / " +
             fmt(r.per_stress.back().R_fraction) + ", Jnr " +
             fmt(r.per_stress.front().Jnr_1_kPa()) + " / " + fmt(r.per_stress.back().Jnr_1_kPa()) +
             " 1/kPa";
    };
    L.push_back("vedem mscr: " + opt.material + " at " + fmt(B.fit.shift.Tref_C()) + " C (" +
                B.fit.model_choice + "; stresses " +
                kpa_label(B.linear_result.per_stress.front().stress_Pa) + " / " +
                kpa_label(B.linear_result.per_stress.back().stress_Pa) + " kPa)");
    for (const auto& o : B.outliers) L.push_back("  left out: " + o.text);
    L.push_back(line("linear", B.linear_result));
    L.push_back(line("extended", B.extended_result));
    if (d.measured)
      L.push_back("  measured: R " + fmt(d.measured->R_01) + " / " + fmt(d.measured->R_32) +
                  ", Jnr " + fmt(d.measured->Jnr_01) + " / " + fmt(d.measured->Jnr_32) + " 1/kPa");
    L.push_back("  named cause: " + d.causes.front().id);
    if (run.dem) {
      const auto& D = *run.dem;
      for (const MscrDemLawRun* r : {&D.linear, &D.extended})
        L.push_back(
            "  DEM " + r->law + " bonds (" + std::to_string(D.particles) + " particles, " +
            r->dem.summary.integrator +
            (r->dem.summary.linear_solver.empty() ? "" : " " + r->dem.summary.linear_solver) +
            "): R " + fmt(r->dem.mscr.per_stress.front().R_fraction) + " / " +
            fmt(r->dem.mscr.per_stress.back().R_fraction) + ", Jnr/macro " +
            fmt(r->dem.mscr.per_stress.front().Jnr_1_Pa /
                r->macro_ramped.per_stress.front().Jnr_1_Pa) +
            " / " +
            fmt(r->dem.mscr.per_stress.back().Jnr_1_Pa /
                r->macro_ramped.per_stress.back().Jnr_1_Pa) +
            " (macro R " + fmt(r->macro_ramped.per_stress.front().R_fraction) + " / " +
            fmt(r->macro_ramped.per_stress.back().R_fraction) + "); " +
            std::to_string(r->dem.summary.steps) + " steps, " + fmt(r->dem.wall_s) + " s");
    }
  }
  L.push_back("  wrote " + opt.out_dir + " (" + std::to_string(run.files.size()) + " files) in " +
              fmt(wall_s) + " s");
  return L;
}

}  // namespace vedem::mscr_command
