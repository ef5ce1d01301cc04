#include "vedem/calibrate/fit_material.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/io/csv.hpp"

namespace vedem::calibrate {

namespace {

// "burgers" -> 1, "gk:N" -> N, "gk" / "auto" -> 0 (select).
int parse_model(const std::string& m) {
  if (m == "burgers") return 1;
  if (m == "gk" || m == "auto") return 0;
  if (m.rfind("gk:", 0) == 0) {
    const std::string n = m.substr(3);
    char* end = nullptr;
    const long v = std::strtol(n.c_str(), &end, 10);
    if (!n.empty() && end == n.c_str() + n.size() && v >= 1 && v <= 60) return static_cast<int>(v);
  }
  throw Error("model = '" + m + "' must be burgers, gk, gk:N (N from 1 to 60) or auto");
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

void FitOptions::validate() const {
  parse_model(model);
  if (shift != "free" && shift != "wlf" && shift != "arrhenius" && shift != "none")
    throw Error("shift = '" + shift + "' must be free, wlf, arrhenius or none");
  parse_objective(objective);
  if (replicate_policy != "scale" && replicate_policy != "exclude")
    throw Error("replicate_policy = '" + replicate_policy + "' must be scale or exclude");
  if (!modulus.empty() && modulus != "shear" && modulus != "axial")
    throw Error("modulus = '" + modulus +
                "' must be shear, axial or empty (whatever the data hold)");
  if (Tref_C) require_finite("Tref_C", *Tref_C);
  if (N_max < 0 || N_max > 60)
    throw Error("N_max = " + std::to_string(N_max) + " must be in 0..60");
  for (int r : replicates)
    if (r < 1)
      throw Error("replicates: " + std::to_string(r) + " must be a positive replicate number");
  require_positive_finite("vgp_tolerance_deg", vgp_tolerance_deg);
  if (!std::isfinite(temp_tolerance_C) || temp_tolerance_C < 0.0)
    throw Error("temp_tolerance_C = " + format_value(temp_tolerance_C) +
                " must be a finite temperature difference >= 0 C");
  replicate_options.validate();
  master_options.validate();
  model_options.validate();
}

namespace {

// The stages of fit_material, in order. Each fills its part of the result r.

// ---- selection: the material's rows of one modulus kind (r.material, r.modulus set).
Dataset select_kind(const Dataset& data, const FitOptions& opt, FitResult& r) {
  Dataset mat = data.select(opt.material);
  r.material = mat.points.front().material;
  std::set<int> kinds;
  for (const auto& p : mat.points) kinds.insert(static_cast<int>(p.kind));
  ModulusKind kind;
  if (opt.modulus.empty()) {
    if (kinds.size() > 1)
      throw Error(data.source + ": material '" + r.material +
                  "' has both shear (Gstar_Pa) and axial (Estar_Pa) rows; choose one (modulus = "
                  "shear | axial)");
    kind = static_cast<ModulusKind>(*kinds.begin());
  } else {
    kind = opt.modulus == "shear" ? ModulusKind::shear : ModulusKind::axial;
    if (!kinds.count(static_cast<int>(kind)))
      throw Error(data.source + ": material '" + r.material + "' has no " + opt.modulus + " rows");
  }
  r.modulus = modulus_kind_name(kind);
  Dataset kd;
  kd.source = mat.source;
  for (const auto& p : mat.points)
    if (p.kind == kind) kd.points.push_back(p);
  std::vector<double> Ts;
  for (const auto& p : kd.points) Ts.push_back(p.T_C);
  r.isotherms = group_isotherms(Ts, opt.temp_tolerance_C, data.source);
  return kd;
}

// The rows with each temperature replaced by its isotherm's label: what the replicate analysis
// compares (replicates at one test temperature, measured a few tenths of a degree apart).
Dataset at_isotherm_labels(const Dataset& kd, const FitResult& r) {
  Dataset out = kd;
  for (std::size_t i = 0; i < out.points.size(); ++i)
    out.points[i].T_C = r.isotherms.label_of_point[i];
  return out;
}

// The handling of a disagreeing replicate at one temperature, by (rep, T_C).
using HandlingMap = std::map<std::pair<int, double>, ReplicateHandling>;

// ---- replicates: the analysis (r.replicates), the replicates to fit (returned) and the handling
// of those that disagree with their reference while both enter the fit (r.replicate_handling).
std::vector<int> analyse_fitted_replicates(const Dataset& kd, const FitOptions& opt, FitResult& r,
                                           HandlingMap& handling) {
  const auto t0 = std::chrono::steady_clock::now();
  r.replicates = analyse_replicates(at_isotherm_labels(kd, r), opt.replicate_options);
  r.timings.replicates_s = seconds_since(t0);
  const std::vector<int> all_reps = kd.replicates(r.material);
  std::vector<int> reps = opt.replicates.empty() ? all_reps : opt.replicates;
  for (int x : reps)
    if (std::find(all_reps.begin(), all_reps.end(), x) == all_reps.end())
      throw Error(r.source + ": material '" + r.material + "' has no replicate " +
                  std::to_string(x));
  auto fitted_rep = [&](int x) { return std::find(reps.begin(), reps.end(), x) != reps.end(); };

  // Disagreeing replicates that enter the fit together with their reference are handled.
  for (const auto& c : r.replicates.comparisons) {
    if (!c.disagrees() || !fitted_rep(c.rep) || !fitted_rep(c.reference_rep)) continue;
    ReplicateHandling h;
    h.rep = c.rep;
    h.T_C = c.T_C;
    h.factor = c.factor;
    h.action = opt.replicate_policy == "scale" ? "scaled" : "excluded";
    std::ostringstream why;
    why << "replicate " << c.rep << " differs from replicate " << c.reference_rep << " at "
        << format_value(c.T_C) << " C by |G*| factor " << fmt("%.3f", c.factor) << " and phase "
        << fmt("%+.2f", c.phase_offset_deg) << " deg";
    if (h.action == "scaled")
      why << "; its |G*| is divided by " << fmt("%.3f", c.factor)
          << " (a per-replicate vertical factor)";
    else
      why << "; left out of the fit";
    h.reason = why.str();
    handling[{c.rep, c.T_C}] = h;
    r.replicate_handling.push_back(h);
  }
  return reps;
}

// ---- points to fit (r.points): each row used or not, with the reason, and scaled replicates.
void points_to_fit(const Dataset& kd, const std::vector<int>& reps, const HandlingMap& handling,
                   FitResult& r) {
  int inertia = 0;
  for (std::size_t i = 0; i < kd.points.size(); ++i) {
    const Measurement& m = kd.points[i];
    FitPoint fp;
    fp.T_C = m.T_C;
    fp.T_iso_C = r.isotherms.label_of_point[i];
    fp.rep = m.rep;
    fp.line = m.line;
    fp.omega_rad_s = m.omega_rad_s;
    fp.modulus_Pa = m.modulus_Pa;
    fp.phase_deg = m.phase_deg;
    fp.used = std::find(reps.begin(), reps.end(), m.rep) != reps.end();
    if (!fp.used) fp.note = "replicate not selected";
    if (m.inertia_affected) {
      fp.used = false;
      fp.note = "phase > 90 deg: inertia-affected, left out";
      ++inertia;
    }
    auto h = handling.find({m.rep, fp.T_iso_C});
    if (fp.used && h != handling.end()) {
      if (h->second.action == "scaled") {
        fp.modulus_Pa = m.modulus_Pa / h->second.factor;
        fp.note = std::string(r.modulus_symbol()) + " divided by replicate factor " +
                  fmt("%.4f", h->second.factor);
      } else {
        fp.used = false;
        fp.note = "replicate excluded: " + h->second.reason;
      }
    }
    r.points.push_back(fp);
  }
  if (inertia > 0)
    r.notes.push_back(std::to_string(inertia) +
                      " inertia-affected point(s) (phase > 90 deg) left out of the fit");
}

// The used points grouped into isotherms, by ascending temperature.
std::vector<Isotherm> isotherms_of(const FitResult& r) {
  std::map<double, Isotherm> iso_map;
  for (const auto& p : r.points)
    if (p.used) {
      Isotherm& I = iso_map[p.T_iso_C];
      I.T_C = p.T_iso_C;
      I.points.push_back(IsothermPoint{p.omega_rad_s, p.modulus_Pa, p.phase_deg});
    }
  if (iso_map.empty())
    throw Error(r.source + ": material '" + r.material + "': no points left to fit");
  std::vector<Isotherm> iso;
  for (auto& [T, I] : iso_map) iso.push_back(I);
  return iso;
}

// Shift factors per fitted temperature (ascending): log10 aT and log10 bT.
struct ShiftTable {
  std::vector<double> T_C, log10_aT, log10_bT;
};

// Why the shifts must be fitted jointly with the model ("" when the pairwise overlap locates
// them): a pair whose best match sits at the overlap limit, as for mixtures tested 15-20 C apart
// over 2-3 decades, whose isotherms barely overlap.
std::string joint_shift_reason(const MasterCurve& mc) {
  std::string pairs;
  for (const auto& pr : mc.pairs)
    if (pr.at_overlap_limit)
      pairs += (pairs.empty() ? "" : ", ") + fmt("%.3g", pr.T_cold_C) + " and " +
               fmt("%.3g", pr.T_warm_C) + " C";
  if (pairs.empty()) return "";
  return "isotherms " + pairs +
         " barely overlap (the pairwise match sits at the minimum overlap), as is usual for "
         "mixtures: the shifts were fitted jointly with the model (starting from the pairwise "
         "ones), not by the pairwise overlap";
}

ShiftFunction free_shift_table(const ShiftTable& st, const FitResult& r) {
  // A Tref between isotherms is a node of the table (log10 aT = 0 there, as the master curve put
  // it by its cubic interpolation), so that the table's own piecewise-linear interpolation has
  // its zero at Tref too and the fitted law is the law at Tref.
  std::vector<double> T = st.T_C, a = st.log10_aT;
  if (r.master) {
    const double Tr = r.master->Tref_C;
    const auto it = std::lower_bound(T.begin(), T.end(), Tr);
    if (it != T.begin() && it != T.end() && *it != Tr) {
      const auto k = it - T.begin();
      T.insert(it, Tr);
      a.insert(a.begin() + k, 0.0);
    }
  }
  try {
    return ShiftFunction::table(T, a);
  } catch (const Error& e) {
    throw Error(r.source + ": material '" + r.material +
                "': the free shift factors do not fall steadily with temperature, so TTS does "
                "not hold for these data (" +
                std::string(e.what()) + ")");
  }
}

// WLF and Arrhenius fitted to the free shifts st (r.wlf, r.arrhenius or their errors).
void fit_shift_functions(const ShiftTable& st, FitResult& r) {
  r.wlf.reset();
  r.arrhenius.reset();
  r.wlf_error.clear();
  r.arrhenius_error.clear();
  try {
    r.wlf = fit_wlf(st.T_C, st.log10_aT, r.master->Tref_C);
  } catch (const Error& e) {
    r.wlf_error = e.what();
  }
  try {
    r.arrhenius = fit_arrhenius(st.T_C, st.log10_aT, r.master->Tref_C);
  } catch (const Error& e) {
    r.arrhenius_error = e.what();
  }
}

// r.shift = the fitted WLF or Arrhenius function (options shift wlf | arrhenius).
void use_shift_function(const FitOptions& opt, FitResult& r) {
  if (opt.shift == "wlf") {
    if (!r.wlf) throw Error(r.source + ": material '" + r.material + "': " + r.wlf_error);
    r.shift = r.wlf->function;
  } else {
    if (!r.arrhenius)
      throw Error(r.source + ": material '" + r.material + "': " + r.arrhenius_error);
    r.shift = r.arrhenius->function;
  }
}

// The pairs' notes (unless the shifts are fitted jointly), vertical shifts and van Gurp-Palmen.
void finish_shifts(const std::vector<Isotherm>& iso, const FitOptions& opt, const ShiftTable& st,
                   FitResult& r) {
  if (r.joint_shift_reason.empty()) {
    for (const auto& pr : r.master->pairs)
      if (!pr.note.empty())
        r.notes.push_back("isotherms " + format_value(pr.T_cold_C) + " and " +
                          format_value(pr.T_warm_C) + " C: " + pr.note);
  } else {
    r.notes.push_back(r.joint_shift_reason);
  }
  if (opt.vertical) r.vertical = io::VerticalShift{st.T_C, st.log10_bT};
  r.vgp = van_gurp_palmen(iso, opt.vertical ? st.log10_bT : std::vector<double>{},
                          opt.vgp_tolerance_deg);
  if (!r.vgp->acceptable) r.notes.push_back(r.vgp->verdict);
}

// ---- shifts: one temperature (shift = none), or the master curve with WLF and Arrhenius fitted
// to its free shifts and the shift function asked for (r.shift, r.master, r.wlf, r.arrhenius,
// r.vertical, r.vgp).
ShiftTable fit_shifts(const std::vector<Isotherm>& iso, const FitOptions& opt, FitResult& r) {
  const auto t0 = std::chrono::steady_clock::now();
  ShiftTable st;
  if (opt.shift == "none") {
    if (iso.size() != 1)
      throw Error(r.source + ": material '" + r.material + "' has " + std::to_string(iso.size()) +
                  " temperatures; shift = none fits one only (use free, wlf or arrhenius)");
    const double T = iso[0].T_C;
    if (opt.Tref_C && *opt.Tref_C != T)
      throw Error("Tref_C = " + format_value(*opt.Tref_C) +
                  " must be the data's only temperature " + format_value(T) +
                  " C when shift = none");
    r.shift = ShiftFunction::none(T);
    st.T_C = {T};
    st.log10_aT = {0.0};
    st.log10_bT = {0.0};
    if (opt.vertical) r.notes.push_back("vertical shifts need two or more temperatures; ignored");
    r.timings.master_curve_s = seconds_since(t0);
    return st;
  }
  if (iso.size() < 2)
    throw Error(r.source + ": material '" + r.material + "' has a single temperature (" +
                format_value(iso[0].T_C) + " C) but shift = " + opt.shift +
                " asks for time-temperature superposition; use shift = none");
  MasterCurveOptions mo = opt.master_options;
  mo.Tref_C = opt.Tref_C;
  mo.vertical = opt.vertical;
  r.master = build_master_curve(iso, mo);
  const MasterCurve& mc = *r.master;
  st.T_C = mc.T_C;
  st.log10_aT = mc.log10_aT;
  st.log10_bT = mc.log10_bT;
  r.joint_shift_reason = joint_shift_reason(mc);
  if (!r.joint_shift_reason.empty() && opt.shift != "free") {
    // Provisional: the free shifts as a table; the joint fit replaces them, and the shift function
    // asked for is then fitted to the joint shifts (fit_material).
    r.shift = free_shift_table(st, r);
  } else {
    fit_shift_functions(st, r);
    if (opt.shift == "free")
      r.shift = free_shift_table(st, r);
    else
      use_shift_function(opt, r);
  }
  finish_shifts(iso, opt, st, r);
  r.timings.master_curve_s = seconds_since(t0);
  return st;
}

double log10_bT_at(const FitResult& r, double T) {
  return r.vertical ? r.vertical->log10_bT_at(T) : 0.0;
}

// The horizontal shift of a point: a shift function (WLF, Arrhenius) at the point's own measured
// temperature; free (table) shifts, one per isotherm, at its isotherm's label.
double log10_aT_of(const FitResult& r, const FitPoint& p) {
  return r.shift.log10_aT(r.shift.kind() == ShiftFunction::Kind::table ? p.T_iso_C : p.T_C);
}

// What the model fit works on: the used points reduced to the master curve, the options, the
// model size asked for (0: chosen by BIC) and the noise floor of the size selection.
struct ModelFitSetup {
  std::vector<MasterPoint> master_points;
  ModelFitOptions options;
  int N = 0;
  double sigma_lnG = 0.0, sigma_phi_rad = 0.0;
};

ModelFitSetup model_fit_setup(const FitOptions& opt, const FitResult& r) {
  ModelFitSetup s;
  for (const auto& p : r.points)
    if (p.used) {
      const double aT = std::pow(10.0, log10_aT_of(r, p)),
                   bT = std::pow(10.0, log10_bT_at(r, p.T_iso_C));
      s.master_points.push_back(MasterPoint{aT * p.omega_rad_s, p.modulus_Pa / bT, p.phase_deg});
    }
  s.options = opt.model_options;
  s.options.objective = parse_objective(opt.objective);
  s.N = parse_model(opt.model);
  // The noise floor of the model-size selection: the replicate scatter (0 without replicates).
  s.sigma_lnG = r.replicates.has_replicates ? r.replicates.sigma_log10G * std::log(10.0) : 0.0;
  s.sigma_phi_rad = r.replicates.has_replicates ? r.replicates.sigma_phase_deg * kRadPerDeg : 0.0;
  return s;
}

// ---- model fit on the reduced data: GK with N by BIC, or the law asked for (r.fit, r.model,
// r.selection, r.model_choice).
void fit_master_model(const FitOptions& opt, const ModelFitSetup& s, FitResult& r) {
  if (s.N == 0) {
    ModelSelection sel =
        select_gk(s.master_points, opt.N_max, s.sigma_lnG, s.sigma_phi_rad, s.options);
    r.fit = std::move(sel.best);
    r.selection = std::move(sel.report);
    r.model_choice =
        std::string(r.fit.model.kind()) + " N = " + std::to_string(r.fit.model.kelvin_count()) +
        " (" + opt.model + ": grid size " +
        std::to_string(
            r.selection.candidates[static_cast<std::size_t>(r.selection.chosen)].grid_size) +
        " chosen by BIC)";
  } else {
    const int N = s.N;
    r.fit =
        N == 1 ? fit_burgers(s.master_points, s.options) : fit_gk(s.master_points, N, s.options);
    r.model_choice =
        std::string(r.fit.model.kind()) + " N = " + std::to_string(r.fit.model.kelvin_count()) +
        " (" + opt.model + ", as asked" +
        (static_cast<int>(r.fit.model.kelvin_count()) < N
             ? "; NNLS dropped " +
                   std::to_string(N - static_cast<int>(r.fit.model.kelvin_count())) + " element(s)"
             : std::string()) +
        ")";
    r.selection.criterion = "none (model given)";
    r.selection.candidates.push_back(selection_candidate(r.fit, N));
    r.selection.chosen = 0;
  }
  r.model = r.fit.model;
}

// Horizontal shifts that fall strictly with temperature over the n fitted temperatures.
bool shifts_fall(const JointFit& f, std::size_t n) {
  bool monotone = true;
  for (std::size_t i = 1; i < n; ++i) monotone = monotone && f.log10_aT[i] < f.log10_aT[i - 1];
  return monotone;
}

// The selection criterion (the BIC of select_gk) evaluated on a joint fit of grid size `grid`.
SelectionCandidate joint_candidate(int grid, const JointFit& f, const std::vector<ShiftedPoint>& sp,
                                   const ModelFitSetup& s) {
  double rssG = 0.0, rssP = 0.0;
  for (const auto& q : sp) {
    const auto g = static_cast<std::size_t>(q.group);
    const auto J = f.fit.model.compliance(std::pow(10.0, f.log10_aT[g]) * q.omega_rad_s);
    const double dl = std::log(std::pow(10.0, f.log10_bT[g]) / std::abs(J) / q.modulus_Pa);
    const double dp = std::atan2(-J.imag(), J.real()) - q.phase_deg * kRadPerDeg;
    rssG += dl * dl;
    rssP += dp * dp;
  }
  SelectionCandidate c = selection_candidate(f.fit, grid);
  const BicValue bv = selection_bic(rssG, rssP, sp.size(), c.k, s.sigma_lnG, s.sigma_phi_rad);
  c.chi2 = bv.chi2;
  c.bic = bv.bic;
  return c;
}

// N was chosen by BIC on the model-free master curve, but the model reported is the joint one:
// choose N again with the same criterion on the joint fits (r.joint_selection). Each grid size is
// fitted to the data reduced with the best joint shifts so far, then refined with the shifts;
// returns the best joint fit.
JointFit select_on_joint_fits(const FitOptions& opt, const ModelFitSetup& s,
                              const std::vector<ShiftedPoint>& sp, int ref, std::size_t n_T,
                              const JointFit& jf, FitResult& r) {
  SelectionReport& js = r.joint_selection;
  js.sigma_lnG = s.sigma_lnG;
  js.sigma_phi_rad = s.sigma_phi_rad;
  const int g0 = r.selection.candidates[static_cast<std::size_t>(r.selection.chosen)].grid_size;
  const int g_max = selection_grid_limit(s.master_points, opt.N_max);
  const int patience = 3;
  js.criterion =
      "the BIC of the selection above, on the joint fits (model and shifts refined together; "
      "the shift parameters are the same for every N), scanned from grid size " +
      std::to_string(g0) + " up and down within 1.." + std::to_string(g_max) + ", stopping after " +
      std::to_string(patience) + " sizes without improvement";
  js.candidates.push_back(joint_candidate(g0, jf, sp, s));
  js.chosen = 0;
  JointFit best = jf;
  for (int dir : {+1, -1}) {
    int since = 0;
    for (int g = g0 + dir; g >= 1 && g <= g_max && since < patience; g += dir) {
      std::vector<MasterPoint> red;
      for (const auto& q : sp) {
        const auto k = static_cast<std::size_t>(q.group);
        red.push_back(MasterPoint{std::pow(10.0, best.log10_aT[k]) * q.omega_rad_s,
                                  q.modulus_Pa / std::pow(10.0, best.log10_bT[k]), q.phase_deg});
      }
      const ModelFit start = g == 1 ? fit_burgers(red, s.options) : fit_gk(red, g, s.options);
      JointFit f = refine_with_shifts(sp, start.model, best.log10_aT, best.log10_bT, ref,
                                      opt.vertical, s.options);
      if (!shifts_fall(f, n_T)) {
        ++since;
        continue;
      }
      js.candidates.push_back(joint_candidate(g, f, sp, s));
      if (js.candidates.back().bic < js.candidates[static_cast<std::size_t>(js.chosen)].bic) {
        js.chosen = static_cast<int>(js.candidates.size()) - 1;
        best = std::move(f);
        since = 0;
      } else {
        ++since;
      }
    }
  }
  return best;
}

// ---- joint refinement (refine_shifts with free shifts): the free shifts and the model refined
// together; kept only when the horizontal shifts still fall with temperature.
void refine_shifts_jointly(const FitOptions& opt, const ModelFitSetup& s, ShiftTable& st,
                           FitResult& r) {
  const std::vector<double>& Ts = st.T_C;
  std::vector<ShiftedPoint> sp;
  for (const auto& p : r.points)
    if (p.used) {
      const int g = static_cast<int>(std::find(Ts.begin(), Ts.end(), p.T_iso_C) - Ts.begin());
      sp.push_back(ShiftedPoint{p.omega_rad_s, p.modulus_Pa, p.phase_deg, g});
    }
  int ref = 0;
  for (std::size_t i = 0; i < Ts.size(); ++i)
    if (std::abs(Ts[i] - r.master->Tref_C) <
        std::abs(Ts[static_cast<std::size_t>(ref)] - r.master->Tref_C))
      ref = static_cast<int>(i);
  JointFit jf =
      refine_with_shifts(sp, r.model, st.log10_aT, st.log10_bT, ref, opt.vertical, s.options);
  const bool monotone = shifts_fall(jf, Ts.size());
  if (monotone && s.N == 0) {
    jf = select_on_joint_fits(opt, s, sp, ref, Ts.size(), jf, r);
    r.model_choice +=
        "; N chosen again by BIC on the joint fits: " + std::string(jf.fit.model.kind()) +
        " N = " + std::to_string(jf.fit.model.kelvin_count());
  }
  if (monotone) {
    r.fit = jf.fit;
    r.model = jf.fit.model;
    st.log10_aT = jf.log10_aT;
    st.log10_bT = jf.log10_bT;
    r.shift = ShiftFunction::table(Ts, st.log10_aT);
    if (opt.vertical) r.vertical = io::VerticalShift{Ts, st.log10_bT};
    r.notes.push_back(
        "shift factors refined jointly with the model (the model-free ones are in the master "
        "curve)");
  } else {
    r.notes.push_back(
        "joint refinement of the shifts gave shift factors that do not fall with temperature; "
        "kept the model-free shifts and the model fitted to them");
  }
}

// A note when the vertical factors exceed what density and temperature can explain: the
// classical vertical factor T rho / (Tref rho_ref) spans at most log10(Tmax/Tmin) (kelvin) over
// the data, density changing less than temperature; larger factors absorb something else.
void note_vertical_size(const std::vector<double>& Ts, FitResult& r) {
  if (!r.vertical) return;
  double bmax = 0.0;
  for (double b : r.vertical->log10_bT) bmax = std::max(bmax, std::abs(b));
  const double phys = std::log10((Ts.back() + kZeroCelsius_K) / (Ts.front() + kZeroCelsius_K));
  if (bmax > phys)
    r.notes.push_back(
        "vertical shift factors reach 10^" + fmt("%.2f", bmax) + " = " +
        fmt("%.3g", std::pow(10.0, bmax)) +
        ", beyond the density-temperature factor T rho / (Tref rho_ref) (at most 10^" +
        fmt("%.2f", phys) +
        " over these temperatures): they absorb the isotherms' "
        "phase mismatch at equal |G*| (van Gurp-Palmen) rather than a physical vertical shift");
}

// ---- errors at the data's own temperatures (each point's fitted values, r.overall and
// r.per_temperature).
void errors_at_own_temperatures(FitResult& r) {
  std::map<double, ErrorAccumulator> perT;
  ErrorAccumulator all;
  for (auto& p : r.points) {
    p.aT = std::pow(10.0, log10_aT_of(r, p));
    p.bT = std::pow(10.0, log10_bT_at(r, p.T_iso_C));
    const auto J = r.model.compliance(p.aT * p.omega_rad_s);
    p.modulus_fit_Pa = p.bT / std::abs(J);
    p.phase_fit_deg = std::atan2(-J.imag(), J.real()) / kRadPerDeg;
    if (!p.used) continue;
    perT[p.T_iso_C].add(p.modulus_Pa, p.modulus_fit_Pa, p.phase_deg, p.phase_fit_deg);
    all.add(p.modulus_Pa, p.modulus_fit_Pa, p.phase_deg, p.phase_fit_deg);
  }
  r.overall = all.summary();
  for (const auto& [T, acc] : perT)
    r.per_temperature.push_back(
        TemperatureErrors{T, r.shift.log10_aT(T), log10_bT_at(r, T), acc.summary()});
}

// Axial data are |E*|: the generic texts of the stages (master curve method, van Gurp-Palmen
// verdict, notes, replicate handling) name |G*|, and are relabelled.
void relabel_axial(FitResult& r) {
  if (r.modulus != "axial") return;
  auto fix = [](std::string& t) {
    for (std::size_t k = t.find("|G*|"); k != std::string::npos; k = t.find("|G*|", k + 4))
      t.replace(k, 4, "|E*|");
  };
  if (r.master) fix(r.master->method);
  fix(r.selection.criterion);
  fix(r.joint_selection.criterion);
  if (r.vgp) fix(r.vgp->verdict);
  for (auto& n : r.notes) fix(n);
  for (auto& h : r.replicate_handling) fix(h.reason);
  for (auto& p : r.points) fix(p.note);
  fix(r.joint_shift_reason);
}

}  // namespace

FitResult fit_material(const Dataset& data, const FitOptions& opt_in) {
  const auto t_start = std::chrono::steady_clock::now();
  opt_in.validate();
  const FitOptions& opt = opt_in;
  FitResult r;
  r.options = opt;
  r.source = data.source;

  const Dataset kd = select_kind(data, opt, r);
  HandlingMap handling;
  const std::vector<int> reps = analyse_fitted_replicates(kd, opt, r, handling);
  points_to_fit(kd, reps, handling, r);
  const std::vector<Isotherm> iso = isotherms_of(r);
  ShiftTable st = fit_shifts(iso, opt, r);

  const auto t0 = std::chrono::steady_clock::now();
  const ModelFitSetup setup = model_fit_setup(opt, r);
  fit_master_model(opt, setup, r);
  const bool joint = !r.joint_shift_reason.empty();
  if ((opt.refine_shifts || joint) && r.master && opt.shift == "free")
    refine_shifts_jointly(opt, setup, st, r);
  if (joint && opt.shift != "free") {
    // The free shifts fitted jointly with the model, the shift function asked for fitted to them,
    // and the model fitted again on the data reduced by that function (at each point's own
    // temperature).
    refine_shifts_jointly(opt, setup, st, r);
    fit_shift_functions(st, r);
    use_shift_function(opt, r);
    r.joint_selection = SelectionReport{};
    fit_master_model(opt, model_fit_setup(opt, r), r);
  }
  r.timings.model_fit_s = seconds_since(t0);
  note_vertical_size(st.T_C, r);

  errors_at_own_temperatures(r);
  relabel_axial(r);
  r.timings.total_s = seconds_since(t_start);
  return r;
}

const char* FitResult::modulus_symbol() const { return modulus == "axial" ? "|E*|" : "|G*|"; }

std::string FitResult::summary() const {
  std::ostringstream o;
  o << "material '" << material << "' (" << modulus << ", " << source << ")\n";
  o << "  model: " << model_choice << "; objective " << options.objective << "; " << fit.optimizer
    << "\n";
  if (master) {
    o << "  shift: " << options.shift << (options.vertical ? " + vertical" : "") << ", Tref "
      << format_value(master->Tref_C) << " C\n";
    if (wlf) o << "    " << wlf->text() << "\n";
    if (arrhenius) o << "    " << arrhenius->text() << "\n";
    if (vgp) o << "    " << vgp->verdict << "\n";
  } else {
    o << "  shift: none (single temperature " << format_value(shift.Tref_C()) << " C)\n";
  }
  o << "  " << replicates.summary();
  for (const auto& h : replicate_handling) o << "    handled: " << h.reason << "\n";
  o << "  errors overall: " << overall.text(modulus_symbol()) << "\n";
  for (const auto& t : per_temperature)
    o << "    " << fmt("%6.1f", t.T_C) << " C  log10 aT " << fmt("%+7.3f", t.log10_aT)
      << (vertical ? "  log10 bT " + fmt("%+6.3f", t.log10_bT) : std::string()) << "  "
      << t.errors.text(modulus_symbol()) << "\n";
  auto list = [&](const char* what, const SelectionReport& sr) {
    if (sr.candidates.size() <= 1) return;
    o << "  " << what << ": " << sr.criterion << "\n   ";
    for (std::size_t i = 0; i < sr.candidates.size(); ++i) {
      const auto& c = sr.candidates[i];
      o << " N" << c.N << ":" << fmt("%.1f", c.bic)
        << (static_cast<int>(i) == sr.chosen ? "*" : "");
    }
    o << "\n";
  };
  list("selection", selection);
  list("selection on the joint fits", joint_selection);
  for (const auto& n : notes) o << "  note: " << n << "\n";
  o << "  time: " << fmt("%.2f", timings.total_s) << " s (replicates "
    << fmt("%.3f", timings.replicates_s) << ", master curve " << fmt("%.3f", timings.master_curve_s)
    << ", model " << fmt("%.2f", timings.model_fit_s) << ")\n";
  return o.str();
}

io::MaterialFile to_material_file(const FitResult& r) {
  io::Provenance p;
  p.source_file = r.source;
  p.material = r.material;
  p.modulus = r.modulus;
  p.model = r.model_choice;
  p.shift = r.options.shift + (r.vertical ? " + vertical" : "");
  p.objective = r.options.objective;
  std::string reps;
  std::set<int> used;
  for (const auto& pt : r.points)
    if (pt.used) used.insert(pt.rep);
  for (int x : used) reps += (reps.empty() ? "" : ", ") + std::to_string(x);
  for (const auto& h : r.replicate_handling)
    reps += "; rep " + std::to_string(h.rep) + " at " + format_value(h.T_C) + " C " + h.action +
            " (factor " + fmt("%.4f", h.factor) + ")";
  p.replicates = reps;
  p.created_by = "vedem fit";
  p.err_Gstar_pct = r.overall.Gstar_pct;
  p.err_phase_pct = r.overall.phase_pct;
  p.err_phase_deg = r.overall.phase_deg;
  return io::MaterialFile{r.model, r.shift, r.vertical, std::nullopt, p};
}

namespace {

// `M`: "Gstar" (shear) or "Estar" (axial data), the key names of the modulus errors.
nlohmann::ordered_json errors_json(const ErrorSummary& e, const std::string& M = "Gstar") {
  return {{"n", e.n},
          {M + "_pct", e.Gstar_pct},
          {"phase_pct", e.phase_pct},
          {"phase_deg", e.phase_deg},
          {"max_" + M + "_pct", e.max_Gstar_pct},
          {"max_phase_deg", e.max_phase_deg}};
}

nlohmann::ordered_json shift_fit_json(const ShiftFit& f) {
  nlohmann::ordered_json j;
  j["kind"] = f.function.kind_name();
  j["Tref_C"] = f.function.Tref_C();
  if (f.function.kind() == ShiftFunction::Kind::wlf) {
    j["C1"] = f.function.C1();
    j["C2"] = f.function.C2_C();
  } else {
    j["Ea_J_mol"] = f.function.Ea_J_mol();
  }
  j["rms_residual_decades"] = f.rms_residual;
  j["max_abs_residual_decades"] = f.max_abs_residual;
  j["T_C"] = f.T_C;
  j["residual_decades"] = f.residual;
  return j;
}

}  // namespace

namespace {

// fit.json: the options, isotherms, model, shifts, checks, replicates, model-size choice, errors,
// timings and notes of a fit.
nlohmann::ordered_json fit_report_json(const FitResult& r) {
  using json = nlohmann::ordered_json;
  const std::string M = r.modulus == "axial" ? "Estar" : "Gstar";  // key names of the modulus
  json j;
  j["material"] = r.material;
  j["source"] = r.source;
  j["modulus"] = r.modulus;
  j["options"] = {{"model", r.options.model},
                  {"shift", r.options.shift},
                  {"vertical", r.options.vertical},
                  {"objective", r.options.objective},
                  {"Tref_C", r.options.Tref_C ? json(*r.options.Tref_C) : json(nullptr)},
                  {"replicates", r.options.replicates},
                  {"replicate_policy", r.options.replicate_policy},
                  {"vgp_tolerance_deg", r.options.vgp_tolerance_deg},
                  {"temp_tolerance_C", r.options.temp_tolerance_C}};
  if (r.isotherms.merged()) {
    // Measured temperatures grouped into isotherms (isotherm_grouping.hpp); listed only when some
    // isotherm holds several measured temperatures.
    json iso = json::array();
    for (const auto& g : r.isotherms.groups)
      iso.push_back({{"T_C", g.label_C},
                     {"T_min_C", g.T_min_C},
                     {"T_max_C", g.T_max_C},
                     {"n_points", g.n_points}});
    j["isotherms"] = {{"rule",
                       "chain of neighbouring measured temperatures closer than temp_tolerance_C; "
                       "labelled by the mean temperature of the points"},
                      {"groups", iso}};
  }
  json model;
  model["kind"] = r.model.kind();
  model["Em_Pa"] = r.model.Em_Pa();
  model["Cm_Pa_s"] = r.model.Cm_Pa_s();
  model["kelvin"] = json::array();
  for (const auto& k : r.model.kelvin())
    model["kelvin"].push_back({{"E_Pa", k.E_Pa}, {"C_Pa_s", k.C_Pa_s}, {"tau_s", k.tau_s()}});
  model["choice"] = r.model_choice;
  model["optimizer"] = r.fit.optimizer;
  model["objective_value"] = r.fit.objective;
  j["model"] = model;

  json shift;
  shift["kind"] = r.shift.kind_name();
  shift["Tref_C"] = r.shift.Tref_C();
  if (r.master) {
    shift["method"] = r.master->method;
    if (!r.joint_shift_reason.empty()) shift["joint_with_model"] = r.joint_shift_reason;
    json fr = json::array();
    for (std::size_t i = 0; i < r.master->T_C.size(); ++i)
      fr.push_back({{"T_C", r.master->T_C[i]},
                    {"log10_aT", r.master->log10_aT[i]},
                    {"log10_bT", r.master->log10_bT[i]},
                    {"log10_aT_used", r.shift.log10_aT(r.master->T_C[i])}});
    shift["free"] = fr;
    json pairs = json::array();
    for (const auto& p : r.master->pairs)
      pairs.push_back({{"T_cold_C", p.T_cold_C},
                       {"T_warm_C", p.T_warm_C},
                       {"log10_aT_step", p.log10_aT_step},
                       {"log10_bT_step", p.log10_bT_step},
                       {"overlap_decades", p.overlap_decades},
                       {"rms_log10G", p.rms_log10G},
                       {"rms_phase_deg", p.rms_phase_deg}});
    shift["pairs"] = pairs;
    shift["noise_scales"] = {{"sigma_log10G", r.master->sigma_log10G},
                             {"sigma_phase_deg", r.master->sigma_phase_deg},
                             {"estimated_from_polynomials", r.master->sigma_estimated}};
  }
  shift["wlf"] = r.wlf ? shift_fit_json(*r.wlf) : json({{"error", r.wlf_error}});
  shift["arrhenius"] =
      r.arrhenius ? shift_fit_json(*r.arrhenius) : json({{"error", r.arrhenius_error}});
  shift["vertical"] = r.vertical
                          ? json({{"T_C", r.vertical->T_C}, {"log10_bT", r.vertical->log10_bT}})
                          : json(nullptr);
  j["shift"] = shift;

  if (r.vgp) {
    json v;
    v["worst_rms_deg"] = r.vgp->worst_rms_deg;
    v["tolerance_deg"] = r.vgp->tolerance_deg;
    v["acceptable"] = r.vgp->acceptable;
    v["verdict"] = r.vgp->verdict;
    v["pairs"] = json::array();
    for (const auto& p : r.vgp->pairs)
      v["pairs"].push_back({{"T_cold_C", p.T_cold_C},
                            {"T_warm_C", p.T_warm_C},
                            {"overlap", p.overlap},
                            {"rms_deg", p.rms_deg},
                            {"max_deg", p.max_deg}});
    j["van_gurp_palmen"] = v;
  } else {
    j["van_gurp_palmen"] = nullptr;
  }

  json rep;
  const ReplicateReport& R = r.replicates;
  rep["replicates"] = R.replicates;
  rep["reference_rep"] = R.reference_rep;
  rep["has_replicates"] = R.has_replicates;
  rep["sigma_log10G"] = R.sigma_log10G;
  rep["sigma_Gstar_pct"] = 100.0 * (std::pow(10.0, R.sigma_log10G) - 1.0);
  rep["sigma_phase_deg"] = R.sigma_phase_deg;
  rep["noise_dof"] = R.noise_dof;
  rep["tolerance_pct"] = R.options.tolerance_pct;
  rep["phase_tolerance_deg"] = R.options.phase_tolerance_deg;
  rep["comparisons"] = json::array();
  for (const auto& c : R.comparisons)
    rep["comparisons"].push_back({{"T_C", c.T_C},
                                  {"rep", c.rep},
                                  {"reference_rep", c.reference_rep},
                                  {"n", c.n},
                                  {"factor", c.factor},
                                  {"factor_min", c.factor_min},
                                  {"factor_max", c.factor_max},
                                  {"phase_offset_deg", c.phase_offset_deg},
                                  {"modulus_disagrees", c.modulus_disagrees},
                                  {"phase_disagrees", c.phase_disagrees}});
  rep["findings"] = json::array();
  for (const auto& f : R.findings)
    rep["findings"].push_back({{"rep", f.rep},
                               {"reference_rep", f.reference_rep},
                               {"T_C", f.T_C},
                               {"factor_min", f.factor_min},
                               {"factor_max", f.factor_max},
                               {"point_factor_min", f.point_factor_min},
                               {"point_factor_max", f.point_factor_max},
                               {"phase_offset_min_deg", f.phase_offset_min_deg},
                               {"phase_offset_max_deg", f.phase_offset_max_deg},
                               {"text", f.text}});
  rep["handling"] = json::array();
  for (const auto& h : r.replicate_handling)
    rep["handling"].push_back({{"rep", h.rep},
                               {"T_C", h.T_C},
                               {"factor", h.factor},
                               {"action", h.action},
                               {"reason", h.reason}});
  j["replicates"] = rep;

  auto selection_json = [&](const SelectionReport& sr) {
    json sel;
    sel["criterion"] = sr.criterion;
    sel["chosen_N"] = sr.chosen >= 0 ? sr.candidates[static_cast<std::size_t>(sr.chosen)].N
                                     : static_cast<int>(r.model.kelvin_count());
    sel["candidates"] = json::array();
    for (std::size_t i = 0; i < sr.candidates.size(); ++i) {
      const auto& c = sr.candidates[i];
      sel["candidates"].push_back({{"grid_size", c.grid_size},
                                   {"N", c.N},
                                   {"k", c.k},
                                   {"objective", c.objective},
                                   {"rss_log", c.rss_log},
                                   {"chi2", c.chi2},
                                   {"bic", c.bic},
                                   {"chosen", static_cast<int>(i) == sr.chosen},
                                   {"errors", errors_json(c.errors, M)},
                                   {"seconds", c.seconds}});
    }
    return sel;
  };
  j["selection"] = selection_json(r.selection);
  if (!r.joint_selection.candidates.empty())
    j["selection_joint"] = selection_json(r.joint_selection);

  json err;
  err["definition"] =
      std::string("seed 002: mean relative error of ") + r.modulus_symbol() +
      " and of phase (%), and mean absolute phase error (deg), against the data at their own "
      "temperatures";
  err["overall"] = errors_json(r.overall, M);
  err["per_temperature"] = json::array();
  for (const auto& t : r.per_temperature) {
    json e = errors_json(t.errors, M);
    e["T_C"] = t.T_C;
    e["log10_aT"] = t.log10_aT;
    e["log10_bT"] = t.log10_bT;
    err["per_temperature"].push_back(e);
  }
  j["errors"] = err;
  j["timings_s"] = {{"replicates", r.timings.replicates_s},
                    {"master_curve", r.timings.master_curve_s},
                    {"model_fit", r.timings.model_fit_s},
                    {"total", r.timings.total_s}};
  j["notes"] = r.notes;
  return j;
}

// fit_points.csv: every point with its shifts, reduced frequency, data and fitted values.
std::string fit_points_csv(const FitResult& r) {
  const std::string M = r.modulus == "axial" ? "Estar" : "Gstar";  // key names of the modulus
  std::ostringstream c;
  const bool merged = r.isotherms.merged();  // then a column T_iso_C, the isotherm's label
  c << "material,rep,T_C," << (merged ? "T_iso_C," : "")
    << "freq_Hz,omega_rad_s,aT,bT,reduced_freq_Hz," << M << "_Pa," << M
    << "_fit_Pa,phase_deg,phase_fit_deg,used,note,line\n";
  for (const auto& p : r.points) {
    c << io::csv_field(r.material) << "," << p.rep << "," << io::csv_number(p.T_C) << ","
      << (merged ? io::csv_number(p.T_iso_C) + "," : std::string())
      << io::csv_number(p.omega_rad_s / (2.0 * kPi)) << "," << io::csv_number(p.omega_rad_s) << ","
      << io::csv_number(p.aT) << "," << io::csv_number(p.bT) << ","
      << io::csv_number(p.aT * p.omega_rad_s / (2.0 * kPi)) << "," << io::csv_number(p.modulus_Pa)
      << "," << io::csv_number(p.modulus_fit_Pa) << "," << io::csv_number(p.phase_deg) << ","
      << io::csv_number(p.phase_fit_deg) << "," << (p.used ? 1 : 0) << "," << io::csv_field(p.note)
      << "," << p.line << "\n";
  }
  return c.str();
}

}  // namespace

void write_fit_outputs(const FitResult& r, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error("cannot create output directory " + dir + ": " + ec.message());
  const std::filesystem::path d(dir);

  io::write_material_file((d / "material.toml").string(), to_material_file(r));

  io::write_file_atomic((d / "fit.json").string(), fit_report_json(r).dump(2) + "\n");
  io::write_file_atomic((d / "fit_points.csv").string(), fit_points_csv(r));
}

}  // namespace vedem::calibrate
