// The simulate study: items, prepare, accept and finish (study.hpp).
#include "commands/simulate/study.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>

#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/core/version.hpp"
#include "vedem/experiment/steady_state.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/run/integrator_factory.hpp"
#include "vedem/run/output_dir.hpp"
#include "vedem/run/packing_progress.hpp"
#include "vedem/specimen/specimen_stats.hpp"

namespace vedem::simulate_command {

Study::Study(const Scenario& sc, std::string out_dir, std::string label, const SimulateOptions& opt)
    : sc_(sc),
      opt_(opt),
      opt_dir_(std::move(out_dir)),
      label_(std::move(label)),
      world_(process_world()) {
  root_ = world_.rank == 0;
  if (!sc.material.law.normal.data)
    throw Error(sc.source + ": [material] file \"" + sc.material.law.normal.file +
                "\" was not loaded");
  ensemble_ = !sc.specimen.seeds.empty();
  seeds_ = ensemble_ ? sc.specimen.seeds : std::vector<unsigned>{sc.specimen.random.seed};
  multi_T_ = !sc.test.temperatures_C.empty();
  if (multi_T_)
    for (double T : sc.test.temperatures_C) temps_.emplace_back(T);
  else
    temps_.push_back(sc.test.temp_C);
  dynamic_ = sc.test.kind == TestKind::dsr || sc.test.kind == TestKind::uniaxial;
  mscr_ = sc.test.kind == TestKind::mscr;
  if (mscr_ && ensemble_)  // the scenario reader refuses it; a programmatic Scenario may not
    throw Error(sc.source + ": [test] kind = \"mscr\" does not run an ensemble ([specimen] seeds)");

  make_items();

  // ---- build (input errors surface here, before anything is written); rank 0 needs the first
  // case's system for the summary, the others build a case's system when they get its first item.
  // The random packings report progress (rank 0) and honour a stop within a second.
  const auto stop = opt_.stop_requested;
  systems_ = std::make_unique<CaseSystems>(
      sc, seeds_, temps_,
      packing_progress_monitor([this](const std::string& line) { say(line); },
                               [stop] { return stop && stop(); }, head()));
  if (root_) first_ = &systems_->get(0, 0);
  for (const auto& T : temps_)
    macros_.push_back(material_at_temperature(
        *sc.material.law.normal.data, T, multi_T_ ? "[test] temperatures_C" : "[test] temp_C"));
  for (const auto& m : macros_)
    for (const auto& w : m.warnings)
      if (std::find(warnings_.begin(), warnings_.end(), w) == warnings_.end()) {
        warnings_.push_back(w);
        if (root_ && opt_.warning) opt_.warning((label_.empty() ? "" : "[" + label_ + "] ") + w);
      }
  time_domain_ = sc.integrator.kind != IntegratorKind::frequency;
  axial_ = sc.test.kind == TestKind::uniaxial || (!dynamic_ && sc.test.mode == PlateMode::axial);
  mod_ = axial_ ? "Estar_Pa" : "Gstar_Pa";
  // The strain that sets the tolerance scales: the test's amplitude, or for creep the macroscopic
  // creep strain at the end of the run (the DEM's differs from it by the factor delta absorbs);
  // with rtol = "auto" at the first output time instead, which the accuracy target is promised
  // from (experiment/accuracy_target.hpp). mscr: the smallest strain it reads, one creep phase at
  // the lowest stress (the accumulated strain is larger: there rtol governs).
  if (time_domain_)
    for (const auto& macro : macros_) {
      double strain_scale = sc.test.strain;
      if (sc.test.kind == TestKind::creep) {
        const double at_s =
            sc.integrator.rtol_auto ? sc.test.output_times_s.front() : *sc.test.duration_s;
        strain_scale = *sc.test.stress_Pa * macro.model.creep_compliance(at_s);
      }
      if (mscr_) {
        const auto& st = sc.test.mscr.stresses_Pa;
        strain_scale = *std::min_element(st.begin(), st.end()) *
                       macro.model.creep_compliance(sc.test.mscr.creep_s);
      }
      factories_.push_back(integrator_factory(sc.integrator, strain_scale));
    }
  dyn_.strain = sc.test.strain;
  dyn_.ramp_cycles = sc.test.ramp_cycles;
  dyn_.steady_cycles = sc.test.cycles;
  dyn_.fit_cycles = std::max(1, std::min(2, sc.test.cycles - 1));
  dyn_.samples_per_cycle = sc.test.samples_per_cycle;
  if (dynamic_ && time_domain_) dyn_.validate();
  delta_scales_ = sc.material.pairs.empty() && sc.plates.contact == PlateBonding::rigid;
  delta_ = sc.material.law.delta;

  dir_ = std::filesystem::path(opt_dir_);
  items_dir_ = dir_ / "items";
  ck_dir_ = dir_ / "checkpoints";
  summary_path_ = (dir_ / "summary.json").string();
  csv_path_ = (dir_ / "results.csv").string();
  ens_path_ = (dir_ / "ensemble.csv").string();
  cycles_path_ = (dir_ / "mscr_cycles.csv").string();
  curve_path_ = (dir_ / "mscr_curve.csv").string();
  inputs_ = scenario_to_json(sc);
  results_.resize(items_.size());
}

std::size_t Study::finished_count() const {
  std::size_t n = 0;
  for (const auto& r : results_) n += r ? 1 : 0;
  return n;
}

void Study::say(const std::string& line) const {
  if (!opt_.progress || !root_) return;
  std::lock_guard<std::mutex> g(line_mutex());
  opt_.progress(line);
}

std::string Study::head() const {
  return label_.empty() ? "vedem simulate: " : "vedem simulate [" + label_ + "]: ";
}

void Study::make_items() {
  const Scenario& sc = sc_;
  // seed, then temperature, then frequency (the order of the results)
  for (std::size_t k = 0; k < seeds_.size(); ++k)
    for (std::size_t tk = 0; tk < temps_.size(); ++tk) {
      const std::string prefix =
          (ensemble_ ? "seed" + std::to_string(seeds_[k]) + "_" : std::string()) +
          (multi_T_ ? temp_tag(*temps_[tk]) + "_" : std::string());
      const long nf = dynamic_ ? static_cast<long>(sc.test.freq_Hz.size()) : 1;
      for (long i = 0; i < nf; ++i) {
        WorkItem w;
        w.seed_k = k;
        w.temp_k = tk;
        w.seed = seeds_[k];
        w.temp_C = temps_[tk];
        w.inputs = {{"test", test_kind_name(sc.test.kind)}};
        if (ensemble_) w.inputs["seed"] = seeds_[k];
        if (multi_T_) w.inputs["temp_C"] = *temps_[tk];
        if (dynamic_) {
          char b[32];
          std::snprintf(b, sizeof b, "f%03ld", i);
          w.freq_k = i;
          w.freq_Hz = sc.test.freq_Hz[static_cast<std::size_t>(i)];
          w.id = prefix + b;
          w.inputs["freq_Hz"] = w.freq_Hz;
        } else {
          w.id = prefix + test_kind_name(sc.test.kind);
        }
        w.inputs["id"] = w.id;
        items_.push_back(w);
      }
    }
}

void Study::prepare() {
  if (!root_) return;
  read_resumed_items();
  claim_out_dir();
  std::error_code ec;
  std::filesystem::create_directories(items_dir_, ec);
  if (!ec) std::filesystem::create_directories(ck_dir_, ec);
  if (ec)
    throw Error("--out = \"" + opt_dir_ +
                "\": cannot create items/ or checkpoints/: " + ec.message());
  files_ = {summary_path_, csv_path_};
  if (ensemble_) files_.push_back(ens_path_);
  if (mscr_) files_.insert(files_.end(), {cycles_path_, curve_path_});
  summary_head();
  const SystemLayout& L = first_->sys->layout();
  say(head() + std::to_string(specimen_stats(first_->built->specimen).particles) + " particles, " +
      std::to_string(L.active_contacts) + " contacts, state " + std::to_string(L.state) +
      ", system built in " + format_significant(first_->system_s, 4) + " s; " +
      test_kind_name(sc_.test.kind) + " with " + integrator_kind_name(sc_.integrator.kind) +
      (multi_T_ ? " at " + std::to_string(temps_.size()) + " temperatures" : std::string()) + "; " +
      std::to_string(items_.size()) + " items on " + std::to_string(world_.size) + " rank(s) x " +
      std::to_string(opt_.threads) + " thread(s)");
  flush("running");
}

void Study::summary_head() {
  const DemSystem& sys = *first_->sys;
  const Specimen& sp = first_->built->specimen;
  const SpecimenStats st = specimen_stats(sp);
  j_["vedem_version"] = kVersion;
  j_["command"] = "simulate";
  j_["status"] = "running";
  j_["inputs"] = inputs_;
  j_["warnings"] = warnings_;  // plausibility warnings (also on stderr)
  j_["test"] = {{"kind", test_kind_name(sc_.test.kind)},
                {"mode", plate_mode_name(sys.options().mode)},
                {"temp_C", multi_T_ ? json(nullptr) : temp_json(macros_[0].T_C)},
                {"integrator", integrator_kind_name(sc_.integrator.kind)},
                {"inertia", sc_.integrator.inertia}};
  if (multi_T_) j_["test"]["temperatures_C"] = sc_.test.temperatures_C;
  j_["specimen"] = {{"kind", sp.kind},
                    {"particles", st.particles},
                    {"bonds", st.bonds},
                    {"bonds_per_particle", st.bonds_per_particle},
                    {"build_wall_s", first_->built->wall_s}};
  if (ensemble_) j_["specimen"]["seed"] = seeds_.front();
  const SystemLayout& L = sys.layout();
  j_["system"] = {
      {"free_particles", L.free_particles},
      {"active_contacts", L.active_contacts},
      {"wall_contacts", L.wall_contacts},
      {"state_size", L.state},
      {"state_split",
       {{"positions", L.dof}, {"velocities", L.dof}, {"internal_variables", L.internal}}},
      {"jacobian_nnz", sys.jacobian_assembled()
                           ? nlohmann::json(sys.jacobian().nnz())
                           : nlohmann::json("not assembled (not needed by the solver)")},
      {"assembly_wall_s", first_->system_s},
      {"modulus_factor", modulus_factor(sys)}};
  if (multi_T_) {
    json per = json::array();
    for (const auto& m : macros_)
      per.push_back({{"temp_C", temp_json(m.T_C)},
                     {"model", gk_model_to_json(m.model)},
                     {"aT", m.aT},
                     {"bT", m.bT}});
    j_["macro_model"] = {
        {"what", "the [material] law at each test temperature (time-temperature shifted)"},
        {"temperatures", per}};
  } else {
    j_["macro_model"] = {
        {"what", "the [material] law at the test temperature (time-temperature shifted)"},
        {"model", gk_model_to_json(macros_[0].model)},
        {"aT", macros_[0].aT},
        {"bT", macros_[0].bT}};
  }
  j_["work"] = {{"items", items_.size()},
                {"ranks", world_.size},
                {"threads", opt_.threads},
                {"mpi_built", mpi_built()},
                {"resumed", resuming_}};
}

bool Study::accept(std::size_t idx, const json& r, const std::string& time_left) {
  const WorkItem& w = items_[idx];
  const std::string status = r["status"];
  if (status == "stopped") return false;
  write_json_file((items_dir_ / (w.id + ".json")).string(), r);
  results_[idx] = r;
  flush_running_due();
  const std::string n = std::to_string(finished_count()) + "/" + std::to_string(items_.size());
  const std::string who =
      (ensemble_ ? "seed " + std::to_string(w.seed) + ", " : std::string()) +
      (world_.size > 1 ? "rank " + std::to_string(r["rank"].get<int>()) + ", " : std::string());
  const std::string at_T = multi_T_ ? " at " + temp_text(w.temp_C) : std::string();
  if (status != "ok") {
    say(head() + "item " + n + " " + w.id + " FAILED (" + who + w.inputs.dump() +
        "): " + r["error"].get<std::string>());
    return true;
  }
  if (dynamic_) {
    const json& e = r["entries"][0];
    say(head() + "point " + n + ": " + who + format_significant(w.freq_Hz, 4) + " Hz" + at_T +
        ", |" + (axial_ ? "E" : "G") + "*| " + format_significant(e[mod_], 4) + " Pa (macro " +
        format_significant(e["macro_" + mod_], 4) + "), phase " +
        format_significant(e["phase_deg"], 4) + " deg (macro " +
        format_significant(e["macro_phase_deg"], 4) + "), " + e["integrator"].get<std::string>() +
        ", " + std::to_string(e["steps"].get<long>()) + " steps, " +
        format_significant(e["wall_s"], 4) + " s" +
        (e.value("steady", true) ? "" : " (NOT steady)") + time_left);
  } else if (mscr_) {
    const json& e = r["entries"][0];
    std::string vals;
    for (const json& p : e["per_stress"])
      vals += (vals.empty() ? "" : "; ") + format_significant(p["stress_Pa"], 4) + " Pa: R " +
              format_significant(p["R_fraction"], 4) + " (macro " +
              format_significant(p["macro_ramped_R_fraction"], 4) + "), Jnr " +
              format_significant(p["Jnr_1_kPa"], 4) + " 1/kPa (macro " +
              format_significant(p["macro_ramped_Jnr_1_kPa"], 4) + ")";
    say(head() + "mscr" + at_T + ", " + who + vals + "; " +
        std::to_string(r["counters"]["steps"].get<long>()) + " steps, " +
        format_significant(r["wall_s"], 4) + " s" + time_left);
  } else {
    const json& es = r["entries"];
    say(head() + std::string(test_kind_name(sc_.test.kind)) + at_T + ", " + who +
        std::to_string(es.size()) + " output times to " +
        format_significant(es.empty() ? 0.0 : es.back()["t_s"].get<double>(), 4) + " s, " +
        std::to_string(r["counters"]["steps"].get<long>()) + " steps, " +
        format_significant(r["wall_s"], 4) + " s" + time_left);
  }
  return true;
}

void Study::flush_running_due() {
  if (seconds_since(t_flush_) >= opt_.summary_every_s) flush("running");
}

void Study::claim_out_dir() {
  OutputDirPolicy policy;
  policy.overwrite = opt_.overwrite;
  policy.resume = resuming_;
  policy.resume_allowed = true;
  OutputDir out(opt_dir_, "vedem simulate", policy);
  out.commit();  // the items are the record from here on: the old run is replaced now
  std::error_code ec;
  if (resuming_) {
    // The old run's end-of-run files (plots, VTK): finish() writes them again when still asked
    // for; none of the old ones may survive beside the new results.
    for (const std::string& f : summary_listed_files(summary_path_)) {
      const std::filesystem::path p(f), rel = p.lexically_relative(dir_);
      const std::string top = rel.empty() ? "" : rel.begin()->string();
      if (top == "items" || top == "checkpoints" || top == ".." || top.empty()) continue;
      if (f == summary_path_ || f == csv_path_ || f == ens_path_) continue;
      std::filesystem::remove(p, ec);
    }
  } else {
    // A fresh run: no checkpoint of an item of this name may be taken for its own.
    for (const WorkItem& w : items_) std::filesystem::remove(ck_dir_ / (w.id + ".ckpt"), ec);
  }
}

void Study::finish() {
  rebuild_summary(
      "running");  // results and failed_items of every item (the last flush may be older)
  write_vtk();
  // the plot draws results.csv (mscr: mscr_curve.csv): complete before it (flush() below rewrites
  // it with summary.json)
  write_tables();
  if (sc_.output.plots) {
    if (mscr_)
      write_mscr_plot();
    else
      write_plot();
  }
  if (dynamic_ && !j_["results"].empty() && !ensemble_) identity_headline();
  if (mscr_ && !j_["results"].empty()) mscr_headline();
  const std::size_t nfailed = j_["failed_items"].size();
  flush(nfailed ? "complete: " + std::to_string(nfailed) + " of " + std::to_string(items_.size()) +
                      " items failed"
                : "complete");
}

namespace {

// contacts.vtk's content at state y and plate input s0: every contact a line (bond: centre to
// centre; wall contact: centre to contact point) with the force f it resists with
// (DemSystem::contact_force, from the relative displacement of j with respect to i) in the
// global frame [N] and its normal component [N], positive when the bond is stretched.
ContactView contact_view(const Specimen& sp, const DemSystem& sys, const double* y, double s0,
                         std::string title) {
  ContactView v;
  v.specimen = &sp;
  v.title = std::move(title);
  const auto& contacts = sys.contacts();
  std::size_t w = sp.particles.size();  // the wall points follow the particles
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const auto& c = contacts[k];
    if (c.j < 0) v.wall_points_m.push_back(c.point);
    v.lines.emplace_back(static_cast<std::size_t>(c.i),
                         c.j < 0 ? w++ : static_cast<std::size_t>(c.j));
    v.wall.push_back(c.j < 0 ? 1 : 0);
    const std::array<double, 3> f = sys.contact_force(static_cast<int>(k), y, s0);
    v.normal_force_N.push_back(f[0]);
    std::array<double, 3> g{};
    for (int a = 0; a < 3; ++a)  // local (n, t1, t2) components to the global frame
      g[a] = f[0] * c.frame[0][a] + f[1] * c.frame[1][a] + f[2] * c.frame[2][a];
    v.force_N.push_back(g);
  }
  return v;
}

}  // namespace

// particles.vtk and contacts.vtk: the steady state at the last frequency, at peak plate motion
// (first seed and temperature).
void Study::write_vtk() {
  if (!sc_.output.vtk) return;
  if (!dynamic_) {
    j_["vtk"] = "not written: the particle view is for dsr and uniaxial tests";
    return;
  }
  const Specimen& sp = first_->built->specimen;
  const DemSystem& sys = *first_->sys;
  const double f = sc_.test.freq_Hz.back(), s0 = plate_amplitude(sys, sc_.test.strain);
  const SteadyStateSnapshot snap =
      steady_state_snapshot(sys, omega_from_hz(f), sc_.integrator.inertia, s0);
  const std::vector<double>& y = snap.y;
  const std::complex<double> R = snap.plate_stiffness;
  const double reaction = sys.plate_reaction(y.data(), s0);
  const double check = std::abs(reaction - R.real() * s0) / (std::abs(R) * s0);
  const std::string at =
      format_significant(f, 4) + " Hz" + (multi_T_ ? ", " + temp_text(temps_[0]) : std::string());
  ParticleView pv;
  pv.specimen = &sp;
  pv.displacement_m = sys.particle_displacement(y.data(), s0);
  pv.stress_Pa = sys.particle_stress(y.data(), s0);
  pv.title = "vedem simulate: steady state at " + at + ", peak plate motion";
  const std::string vtk = (dir_ / "particles.vtk").string();
  io::write_file_atomic(vtk, particles_vtk(pv));
  files_.push_back(vtk);
  const std::string cvtk = (dir_ / "contacts.vtk").string();
  io::write_file_atomic(cvtk, contacts_vtk(contact_view(sp, sys, y.data(), s0,
                                                        "vedem simulate: contact forces at " + at +
                                                            ", peak plate motion")));
  files_.push_back(cvtk);
  j_["vtk"] = {
      {"file", vtk},
      {"contacts_file", cvtk},
      {"freq_Hz", f},
      {"instant", "peak plate motion, s = s0 (steady state from the frequency-domain solution)"},
      {"plate_amplitude", s0},
      {"reaction_check_rel", check}};
  if (multi_T_) j_["vtk"]["temp_C"] = *temps_[0];
}

void Study::write_mscr_plot() {
  std::vector<double> temps;
  if (multi_T_)
    for (const auto& T : temps_) temps.push_back(*T);
  const std::string title =
      "vedem simulate: mscr, " + std::string(integrator_kind_name(sc_.integrator.kind)) + ", " +
      std::to_string(specimen_stats(first_->built->specimen).particles) + " particles";
  const PlotOutcome po = draw_mscr_plot(opt_dir_, temps, title);
  for (const auto& f : po.files) files_.push_back(f);
  j_["plots"] = po.note;
  lines_.push_back("  " + po.note);
}

void Study::write_plot() {
  ResultsPlot p;
  p.kind = dynamic_ ? TableKind::dynamic
                    : (sc_.test.kind == TestKind::creep ? TableKind::creep : TableKind::relaxation);
  p.axial = axial_;
  p.lead_columns = (ensemble_ ? 1 : 0) + (multi_T_ ? 1 : 0);
  if (multi_T_)
    for (const auto& T : temps_) p.temperatures_C.push_back(*T);
  p.title = std::string("vedem simulate: ") + test_kind_name(sc_.test.kind) + ", " +
            integrator_kind_name(sc_.integrator.kind) + ", " +
            std::to_string(specimen_stats(first_->built->specimen).particles) + " particles";
  const PlotOutcome po = draw_results_plot(opt_dir_, p);
  for (const auto& f : po.files) files_.push_back(f);
  j_["plots"] = po.note;
  lines_.push_back("  " + po.note);
}

// The headline of an mscr run: DEM / macro strain ratio over every reading of every item (one
// constant when the DEM carries one law with rigid plates), the largest |R - macro R|.
void Study::mscr_headline() {
  double rmin = 0, rmax = 0, dR = 0;
  for (std::size_t i = 0; i < j_["results"].size(); ++i) {
    const json& e = j_["results"][i];
    const double lo = e["strain_ratio_to_macro_ramped"]["min"].get<double>();
    const double hi = e["strain_ratio_to_macro_ramped"]["max"].get<double>();
    rmin = i == 0 ? lo : std::min(rmin, lo);
    rmax = i == 0 ? hi : std::max(rmax, hi);
    for (const json& p : e["per_stress"])
      dR = std::max(
          dR, std::abs(p["R_fraction"].get<double>() - p["macro_ramped_R_fraction"].get<double>()));
  }
  j_["identity"] = {{"strain_ratio_to_macro_ramped_min", rmin},
                    {"strain_ratio_to_macro_ramped_max", rmax},
                    {"max_abs_R_minus_macro_ramped_fraction", dR}};
  lines_.push_back("  DEM / macro strain ratio " + format_significant(rmin, 6) +
                   (rmax != rmin ? " to " + format_significant(rmax, 6) : std::string()) +
                   " over every reading, largest |R - macro R| " + format_significant(dR, 3));
}

// The headline of the DEM identity: one DEM/macro modulus ratio, equal phases.
void Study::identity_headline() {
  double rmin = 0, rmax = 0, dmax = 0;
  for (std::size_t i = 0; i < j_["results"].size(); ++i) {
    const double r = j_["results"][i]["ratio_to_macro"].get<double>();
    const double dphi = std::abs(j_["results"][i]["phase_minus_macro_deg"].get<double>());
    rmin = i == 0 ? r : std::min(rmin, r);
    rmax = i == 0 ? r : std::max(rmax, r);
    dmax = std::max(dmax, dphi);
  }
  j_["identity"] = {{"ratio_to_macro_min", rmin},
                    {"ratio_to_macro_max", rmax},
                    {"max_abs_phase_minus_macro_deg", dmax}};
  lines_.push_back("  DEM / macro " + std::string(axial_ ? "|E*|" : "|G*|") + " ratio " +
                   format_significant(rmin, 4) +
                   (rmax != rmin ? " to " + format_significant(rmax, 4) : std::string()) +
                   ", largest |phase - macro phase| " + format_significant(dmax, 4) + " deg");
}

}  // namespace vedem::simulate_command
