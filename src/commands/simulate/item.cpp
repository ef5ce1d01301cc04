// One work item of a simulate study (study.hpp): a dsr / uniaxial point, or a creep / relaxation
// / mscr run, on the system of its seed and temperature, its result as JSON text.
#include <filesystem>
#include <functional>
#include <optional>

#include "commands/simulate/study.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/experiment/ramp_convolution.hpp"
#include "vedem/rheology/prony.hpp"
#include "vedem/run/checkpoint.hpp"
#include "vedem/run/finite_results.hpp"
#include "vedem/run/integrator_factory.hpp"
#include "vedem/run/integrator_json.hpp"
#include "vedem/run/mass_scale_json.hpp"
#include "vedem/run/thread_cpu.hpp"
#include "vedem/specimen/specimen_stats.hpp"

namespace vedem::simulate_command {

// The progress line inside a long point, from whichever rank and thread runs it.
void Study::point_progress(const WorkItem& w, CheckpointPolicy& pol) const {
  pol.progress_every_s = opt_.point_progress_every_s;
  const std::string what =
      head() + (world_.size > 1 ? "rank " + std::to_string(world_.rank) + ", " : std::string()) +
      w.id + " (" +
      (dynamic_ ? format_significant(w.freq_Hz, 4) + " Hz"
                : std::string(test_kind_name(sc_.test.kind))) +
      (multi_T_ ? ", " + temp_text(w.temp_C) : std::string()) +
      (ensemble_ ? ", seed " + std::to_string(w.seed) : std::string()) + "): ";
  pol.progress = [this, what](const TestProgress& p) {
    std::lock_guard<std::mutex> g(line_mutex());
    opt_.progress(what + "simulated " + format_significant(p.t_s, 4) + " of " +
                  format_significant(p.end_s, 4) + " s, " + std::to_string(p.steps) + " steps, " +
                  format_significant(p.wall_s, 3) + " s, about " + format_significant(p.left_s, 3) +
                  " s left in this point");
  };
}

namespace {
// `sys` with every mass and inertia times `scale` (same specimen and bonds).
std::unique_ptr<DemSystem> scaled_system(const CaseSystem& S, double scale) {
  SystemOptions o = S.sys->options();
  o.mass_scale = scale;
  return std::make_unique<DemSystem>(S.built->specimen, S.materials, o);
}
}  // namespace

MassScaleOptions Study::mass_scale_options(bool history) const {
  MassScaleOptions o;
  o.target = sc_.integrator.accuracy(history);
  if (history) o.budget_fraction = kHistoryInertiaBudget;
  return o;
}

json Study::dynamic_entries(const WorkItem& w, const CaseSystem& S, CheckpointPolicy& pol,
                            json& r) {
  const MaterialAtTemperature& macro = macros_[w.temp_k];
  const double f = w.freq_Hz;
  // mass_scale = "auto": the scale chosen on the physical system at this frequency, and a system
  // with it for the run.
  std::optional<MassScaleChoice> choice;
  std::unique_ptr<DemSystem> scaled;
  if (sc_.integrator.mass_scale_auto) {
    // Flow-memory bonds: chosen on their linear law (inertia acts through the linear dynamics).
    if (S.materials.has_memory())
      choice = choose_mass_scale(
          DemSystem(S.built->specimen, S.materials.without_memory(), S.sys->options()), f,
          mass_scale_options(false));
    else
      choice = choose_mass_scale(*S.sys, f, mass_scale_options(false));
    scaled = scaled_system(S, choice->mass_scale);
  }
  const DemSystem& sys = scaled ? *scaled : *S.sys;
  const FrequencyPoint p = time_domain_
                               ? frequency_point_time(sys, f, dyn_, factories_[w.temp_k], pol)
                               : frequency_point_exact(sys, f, sc_.integrator.inertia,
                                                       frequency_options(sc_.integrator));
  const double om = omega_from_hz(f);
  const double mG = macro.model.modulus_abs_Pa(om), mphi = macro.model.phase_deg(om);
  json e{{"freq_Hz", f},
         {"temp_C", temp_json(macro.T_C)},
         {mod_, p.modulus_Pa},
         {"phase_deg", p.phase_deg},
         {"macro_" + mod_, mG},
         {"macro_phase_deg", mphi},
         {"ratio_to_macro", p.modulus_Pa / mG},
         {"phase_minus_macro_deg", p.phase_deg - mphi},
         {"integrator", p.integrator},
         {"steps", time_domain_ ? p.summary.steps : 0L},
         {"wall_s", p.wall_s}};
  if (ensemble_) e["seed"] = w.seed;
  if (choice) e["mass_scale_choice"] = mass_scale_choice_to_json(*choice);
  if (rtol_auto()) e["rtol"] = sc_.integrator.rtol;
  if (delta_scales_) e["delta_for_macro"] = delta_ * mG / p.modulus_Pa;
  if (time_domain_) {
    e["counters"] = integrator_summary_to_json(p.summary);
    e["cycles_used"] = p.cycles_used;
    e["cycle_amplitude_change"] = p.cycle_amplitude_change;
    e["cycle_phase_change_deg"] = p.cycle_phase_change_deg;
    e["steady"] = p.steady;
    r["counters"] = integrator_summary_to_json(p.summary);
  }
  return json::array({e});
}

std::optional<MassScaleChoice> Study::history_mass_scale(const CaseSystem& S, double t1_s,
                                                         std::unique_ptr<DemSystem>& scaled) const {
  // mass_scale = "auto": chosen at t1's equivalent frequency on a prescribed-plate system of the
  // same specimen (the frequency-domain solver drives the plate), with a loaded plate (creep,
  // mscr) added through its inertia.
  std::optional<MassScaleChoice> choice;
  if (!sc_.integrator.mass_scale_auto) return choice;
  MassScaleOptions mo = mass_scale_options(true);
  const double f = history_equivalent_frequency_Hz(t1_s);
  // Flow-memory bonds: chosen on their linear law (inertia acts through the linear dynamics).
  if (S.sys->plate_node() >= 0) {
    mo.loaded_plate_inertia = S.sys->plate_inertia();
    SystemOptions po = S.sys->options();
    po.drive = PlateDrive::prescribed;
    const DemSystem probe(S.built->specimen, S.materials.without_memory(), po);
    choice = choose_mass_scale(probe, f, mo);
  } else if (S.materials.has_memory()) {
    const DemSystem probe(S.built->specimen, S.materials.without_memory(), S.sys->options());
    choice = choose_mass_scale(probe, f, mo);
  } else {
    choice = choose_mass_scale(*S.sys, f, mo);
  }
  scaled = scaled_system(S, choice->mass_scale);
  return choice;
}

json Study::history_entries(const WorkItem& w, const CaseSystem& S, CheckpointPolicy& pol,
                            json& r) {
  // mass_scale = "auto": chosen at the first output time (history_mass_scale).
  std::unique_ptr<DemSystem> scaled;
  const std::optional<MassScaleChoice> choice =
      history_mass_scale(S, sc_.test.output_times_s.front(), scaled);
  const DemSystem& sys = scaled ? *scaled : *S.sys;
  const MaterialAtTemperature& macro = macros_[w.temp_k];
  const IntegratorFactory no_factory;  // frequency kind: the test names the missing integrator
  const IntegratorFactory& factory = time_domain_ ? factories_[w.temp_k] : no_factory;
  const bool creep = sc_.test.kind == TestKind::creep;
  IntegratorSummary s;
  std::vector<HistoryPoint> h;
  if (creep) {
    CreepOptions c;
    c.stress_Pa = *sc_.test.stress_Pa;
    c.output_times_s = sc_.test.output_times_s;
    h = creep_test(sys, c, factory, &s, pol);
  } else {
    RelaxationOptions rl;
    rl.strain = sc_.test.strain;
    rl.output_times_s = sc_.test.output_times_s;
    h = relaxation_test(sys, rl, factory, &s, pol);
  }
  const PronySeries prony = creep ? PronySeries{} : to_prony(macro.model);
  json entries = json::array();
  // The macroscopic law's response to the same smooth load ramp (experiment/ramp_convolution.hpp),
  // from the ramp's end on: what a DEM that carries the law exactly gives, up to a constant factor.
  const double ramp_s = creep ? CreepOptions{}.ramp_s : RelaxationOptions{}.ramp_s;
  const std::function<double(double)> step = [&](double t) {
    return creep ? macro.model.creep_compliance(t) : prony.relaxation_modulus_Pa(t);
  };
  for (const auto& p : h) {
    const double m = step(p.t_s);
    json e{{"t_s", p.t_s},
           {"temp_C", temp_json(macro.T_C)},
           {creep ? "J_1_Pa" : "G_Pa", p.value},
           {creep ? "macro_J_1_Pa" : "macro_G_Pa", m},
           {"ratio_to_macro", p.value / m},
           {"strain", p.strain},
           {"stress_Pa", p.stress_Pa},
           {"integrator", s.integrator},
           {"steps", s.steps},
           {"wall_s", s.wall_s}};
    if (ensemble_) e["seed"] = w.seed;
    if (p.t_s >= ramp_s) {
      const double mr = ramp_convolution(step, p.t_s, ramp_s);
      e[creep ? "macro_ramped_J_1_Pa" : "macro_ramped_G_Pa"] = mr;
      e["ratio_to_macro_ramped"] = p.value / mr;
    }
    if (choice) e["mass_scale_choice"] = mass_scale_choice_to_json(*choice);
    if (rtol_auto()) e["rtol"] = sc_.integrator.rtol;
    entries.push_back(e);
  }
  r["counters"] = integrator_summary_to_json(s);
  return entries;
}

namespace {

// "0.1", "3.2", "1.6": a stress in kPa, shortest, as the MSCR data file's column names carry it.
std::string kPa_label(double stress_Pa) { return format_value(stress_Pa / 1e3); }

// R and Jnr per stress under the data file's names (R_0.1kPa_fraction, Jnr_0.1kPa_1_kPa), and the
// two differences.
json mscr_named_values(const MscrResult& m) {
  json j = json::object();
  for (const MscrStressResult& s : m.per_stress) {
    const std::string k = kPa_label(s.stress_Pa);
    j["R_" + k + "kPa_fraction"] = s.R_fraction;
    j["Jnr_" + k + "kPa_1_kPa"] = s.Jnr_1_kPa();
  }
  j["R_diff_fraction"] = m.R_diff_fraction;
  j["Jnr_diff_fraction"] = m.Jnr_diff_fraction;
  return j;
}

}  // namespace

json Study::mscr_entries(const WorkItem& w, const CaseSystem& S, CheckpointPolicy& pol, json& r) {
  MscrTestOptions opt;
  opt.protocol = sc_.test.mscr;
  opt.ramp_s = sc_.test.ramp_s;
  opt.samples_per_phase = sc_.test.samples_per_phase;
  // mass_scale = "auto": chosen as for a creep run read from t1 = ramp_s on (the rule's
  // calibration: t1 = ramp_s = 1e-3 s). Every ramp must span many periods of the scaled inertial
  // modes, or each pulse leaves ringing at the readings; chosen at t1 = min(creep_s, recovery_s)
  // instead (1e5 on a 148-particle cubic array, 20 ms pulses) the strains read were 8-19 % off.
  std::unique_ptr<DemSystem> scaled;
  const std::optional<MassScaleChoice> choice = history_mass_scale(S, opt.ramp_s, scaled);
  const DemSystem& sys = scaled ? *scaled : *S.sys;
  const MaterialAtTemperature& macro = macros_[w.temp_k];
  const MscrTestResult dem = mscr_test(sys, opt, factories_[w.temp_k], pol);
  // The macroscopic law under the same ramped load (exact: ramp convolutions superposed), and
  // under T 350's ideal steps.
  FlowMemoryLaw law;
  law.model = macro.model;
  law.memory_strain = sc_.material.law.memory_strain;  // the [material] law's extension
  const MscrPrediction ramped = mscr_ramped_prediction(law, opt);
  const MscrResult ideal = predict_mscr(law, opt.protocol);

  json e = mscr_named_values(dem.mscr);
  e["temp_C"] = temp_json(macro.T_C);
  e["stresses_Pa"] = opt.protocol.stresses_Pa;
  json per = json::array();
  for (std::size_t i = 0; i < dem.mscr.per_stress.size(); ++i) {
    const MscrStressResult& d = dem.mscr.per_stress[i];
    const MscrStressResult& m = ramped.mscr.per_stress[i];
    const MscrStressResult& s = ideal.per_stress[i];
    per.push_back({{"stress_Pa", d.stress_Pa},
                   {"R_fraction", d.R_fraction},
                   {"Jnr_1_kPa", d.Jnr_1_kPa()},
                   {"macro_ramped_R_fraction", m.R_fraction},
                   {"macro_ramped_Jnr_1_kPa", m.Jnr_1_kPa()},
                   {"Jnr_ratio_to_macro_ramped", d.Jnr_1_Pa / m.Jnr_1_Pa},
                   {"macro_ideal_R_fraction", s.R_fraction},
                   {"macro_ideal_Jnr_1_kPa", s.Jnr_1_kPa()}});
  }
  e["per_stress"] = per;
  json mr = mscr_named_values(ramped.mscr);
  mr["what"] =
      "the [material] law at the test temperature under the same smoothly ramped load "
      "(ramp_s), exact (ramp convolutions superposed); with one law in every bond and rigid "
      "plates the DEM gives its strains times one constant (R equal, Jnr_ratio_to_macro_ramped "
      "constant)";
  e["macro_ramped"] = mr;
  json mi = mscr_named_values(ideal);
  mi["what"] = "the same law under T 350's ideal load steps (predict_mscr)";
  e["macro_ideal"] = mi;
  // Every reading against the ramped law (e0 of the first cycle is the rest state, 0 in both).
  double rmin = 0.0, rmax = 0.0;
  bool first = true;
  json cycles = json::array();
  for (std::size_t k = 0; k < dem.mscr.cycles.size(); ++k) {
    const MscrCycle& c = dem.mscr.cycles[k];
    const MscrCycle& m = ramped.mscr.cycles[k];
    const std::pair<double, double> readings[2] = {{c.ec, m.ec}, {c.er, m.er}};
    for (const auto& [a, b] : readings) {
      const double q = a / b;
      rmin = first ? q : std::min(rmin, q);
      rmax = first ? q : std::max(rmax, q);
      first = false;
    }
    cycles.push_back({{"cycle", c.k + 1},
                      {"stress_Pa", c.stress_Pa},
                      {"conditioning", c.stress_index < 0},
                      {"e0", c.e0},
                      {"ec", c.ec},
                      {"er", c.er},
                      {"R_fraction", c.R()},
                      {"Jnr_1_kPa", c.Jnr_1_Pa() * 1e3},
                      {"macro_ramped_e0", m.e0},
                      {"macro_ramped_ec", m.ec},
                      {"macro_ramped_er", m.er}});
  }
  e["strain_ratio_to_macro_ramped"] = {
      {"what", "DEM / macro_ramped strain at every ec and er reading"},
      {"min", rmin},
      {"max", rmax}};
  e["cycles"] = cycles;
  e["ramp_s"] = opt.ramp_s;
  e["integrator"] = dem.summary.integrator;
  e["steps"] = dem.summary.steps;
  e["wall_s"] = dem.wall_s;
  e["counters"] = integrator_summary_to_json(dem.summary);
  if (ensemble_) e["seed"] = w.seed;
  if (choice) e["mass_scale_choice"] = mass_scale_choice_to_json(*choice);
  if (rtol_auto()) e["rtol"] = sc_.integrator.rtol;
  // The strain-time curve (the item file keeps it for mscr_curve.csv; summary.json does not).
  json t = json::array(), g = json::array(), st = json::array(), mg = json::array();
  for (std::size_t i = 0; i < dem.curve.size(); ++i) {
    t.push_back(dem.curve[i].t_s);
    g.push_back(dem.curve[i].strain);
    st.push_back(dem.curve[i].stress_Pa);
    mg.push_back(i == 0 ? 0.0 : ramped.strain[i - 1]);
  }
  r["mscr_curve"] = {{"t_s", t}, {"strain", g}, {"stress_Pa", st}, {"macro_ramped_strain", mg}};
  r["counters"] = integrator_summary_to_json(dem.summary);
  return json::array({e});
}

std::string Study::work(std::size_t idx) {
  const WorkItem& w = items_[idx];
  json r{{"id", w.id}, {"inputs", w.inputs}, {"rank", world_.rank}};
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = thread_cpu_s();
  const std::string ck_path = (ck_dir_ / (w.id + ".ckpt")).string();
  try {
    const CaseSystem& S = systems_->get(w.seed_k, w.temp_k);
    const SpecimenStats st = specimen_stats(S.built->specimen);
    r["specimen"] = {{"seed", w.seed},
                     {"particles", st.particles},
                     {"bonds", st.bonds},
                     {"state_size", S.sys->layout().state}};
    std::optional<CheckpointFile> ck;
    CheckpointPolicy pol;
    pol.every_s = sc_.run.checkpoint_every_s;
    if (std::filesystem::exists(ck_path)) {
      const std::string what_to_do =
          "; delete " + ck_path +
          " (the item then starts from rest) or rerun with --overwrite (a fresh run)";
      try {
        ck = read_checkpoint_file(ck_path);
      } catch (const Error& e) {
        throw Error(e.what() + what_to_do);
      }
      if (ck->item != w.id)
        throw Error("checkpoint " + ck_path + " belongs to item " + ck->item + ", not " + w.id +
                    what_to_do);
      pol.resume = &ck->state;
      r["resumed_from_t_s"] = ck->state.t_s;
    }
    pol.save = [&](const TestCheckpoint& c) {
      write_checkpoint_file(ck_path, CheckpointFile{w.id, c});
    };
    // This process's own request (a signal), or rank 0's (MPI: the signal went to rank 0 only).
    pol.stop_requested = [this] {
      return (opt_.stop_requested && opt_.stop_requested()) || stop_requested_by_root();
    };
    if (opt_.progress) point_progress(w, pol);
    r["entries"] = dynamic_ ? dynamic_entries(w, S, pol, r)
                   : mscr_  ? mscr_entries(w, S, pol, r)
                            : history_entries(w, S, pol, r);
    require_finite_json(r["entries"], "item " + w.id + " results");
    if (mscr_) require_finite_json(r["mscr_curve"], "item " + w.id + " mscr_curve");
    r["status"] = "ok";
    std::error_code ec;
    std::filesystem::remove(ck_path, ec);
  } catch (const TestStopped& e) {
    r["status"] = "stopped";
    r["error"] = e.what();
  } catch (const std::exception& e) {
    r["status"] = "failed";
    r["error"] = e.what();
  }
  r["wall_s"] = seconds_since(t0);
  r["cpu_s"] = thread_cpu_s() - cpu0;
  return r.dump();
}

}  // namespace vedem::simulate_command
