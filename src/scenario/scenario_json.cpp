// scenario_to_json: every scenario value, defaults filled in, for summary.json "inputs".
#include <nlohmann/json.hpp>

#include "vedem/scenario/scenario.hpp"

namespace vedem {

namespace {

using nlohmann::json;

json shift_to_json(const ShiftFunction& f) {
  json j{{"kind", f.kind_name()}, {"Tref_C", f.Tref_C()}};
  switch (f.kind()) {
    case ShiftFunction::Kind::wlf:
      j["C1"] = f.C1();
      j["C2"] = f.C2_C();
      break;
    case ShiftFunction::Kind::arrhenius:
      j["Ea_J_mol"] = f.Ea_J_mol();
      break;
    case ShiftFunction::Kind::table:
      j["T_C"] = f.table_T_C();
      j["log10_aT"] = f.table_log10_aT();
      break;
    case ShiftFunction::Kind::none:
      break;
  }
  return j;
}

json material_ref_to_json(const MaterialRef& m) {
  json j{{"file", m.file}, {"path", m.path}};
  if (m.data) {
    j["model"] = gk_model_to_json(m.data->model);
    j["shift"] = m.data->shift ? shift_to_json(*m.data->shift) : json(nullptr);
    if (m.data->vertical)
      j["vertical_shift"] =
          json{{"T_C", m.data->vertical->T_C}, {"log10_bT", m.data->vertical->log10_bT}};
  }
  return j;
}

json law_to_json(const ContactLawSpec& l) {
  json j{{"normal", material_ref_to_json(l.normal)},
         {"delta", l.delta},
         {"delta_source", l.delta_source}};
  if (l.tangential) {
    j["tangential"] = material_ref_to_json(*l.tangential);
    j["model"] = "I";
  } else {
    j["alpha"] = l.alpha;
    j["alpha_source"] = l.alpha_source;
    j["model"] = "II";
  }
  if (l.memory_strain) j["memory_strain"] = *l.memory_strain;
  if (l.friction_mu) {
    j["friction_mu"] = *l.friction_mu;
    j["slip_time_s"] = l.slip_time_s ? json(*l.slip_time_s)
                                     : json("default (cvode 1e-6 s, explicit rate independent)");
  }
  return j;
}

json specimen_to_json(const SpecimenSpec& s) {
  json j{{"kind", specimen_kind_name(s.kind)}};
  if (!s.file.empty()) {
    j["file"] = s.file;
    j["file_path"] = s.file_path;
  }
  if (s.kind == SpecimenSpec::Kind::cubic) {
    const CubicArrayOptions& c = s.cubic;
    j["diameter_m"] = c.diameter_m;
    j["height_m"] = c.height_m;
    j["radius_m"] = c.radius_m;
    j["area"] = c.area == CubicArrayOptions::ContactArea::circle ? "circle" : "square";
    j["mass_basis"] = c.mass_basis == CubicArrayOptions::MassBasis::sphere ? "sphere" : "cell";
    j["density_kg_m3"] = c.density_kg_m3;
  } else {
    const RandomPackingOptions& p = s.random;
    j["diameter_m"] = p.diameter_m;
    j["height_m"] = p.height_m;
    j["particles"] = p.particles;
    j["diameter_min_m"] = p.diameter_min_m;
    j["diameter_max_m"] = p.diameter_max_m;
    j["seed"] = p.seed;
    if (!s.seeds.empty()) j["seeds"] = s.seeds;
    j["density_kg_m3"] = p.density_kg_m3;
    j["packing_fraction"] = p.packing_fraction;
    j["max_overlap_fraction"] = p.max_overlap_fraction;
    j["expansion_stages"] = p.expansion_stages;
    // Listed only when set away from their defaults (older summaries do not hold them, and a
    // resumed run compares the inputs key by key).
    const RandomPackingOptions defaults;
    if (p.max_relaxation_iterations != defaults.max_relaxation_iterations)
      j["max_relaxation_iterations"] = p.max_relaxation_iterations;
    if (p.max_placement_attempts != defaults.max_placement_attempts)
      j["max_placement_attempts"] = p.max_placement_attempts;
  }
  json phases = json::array();
  for (const auto& ph : s.phases)
    phases.push_back(
        {{"name", ph.name}, {"volume_fraction", ph.volume_fraction}, {"seed", ph.seed}});
  j["phases"] = phases;
  return j;
}

json test_to_json(const TestSpec& t) {
  json j{{"kind", test_kind_name(t.kind)}, {"temp_C", t.temp_C ? json(*t.temp_C) : json(nullptr)}};
  if (!t.temperatures_C.empty()) j["temperatures_C"] = t.temperatures_C;
  if (t.kind == TestKind::dsr || t.kind == TestKind::uniaxial) {
    j["freq_Hz"] = t.freq_Hz;
    j["strain"] = t.strain;
    j["cycles"] = t.cycles;
    j["ramp_cycles"] = t.ramp_cycles;
    j["samples_per_cycle"] = t.samples_per_cycle;
  } else if (t.kind == TestKind::mscr) {
    j["stresses_Pa"] = t.mscr.stresses_Pa;
    j["cycles"] = t.mscr.cycles;
    j["creep_s"] = t.mscr.creep_s;
    j["recovery_s"] = t.mscr.recovery_s;
    j["conditioning_cycles"] = t.mscr.conditioning_cycles;
    j["ramp_s"] = t.ramp_s;
    j["samples_per_phase"] = t.samples_per_phase;
  } else {
    if (t.kind == TestKind::creep) j["stress_Pa"] = *t.stress_Pa;
    if (t.kind == TestKind::relaxation) j["strain"] = t.strain;
    j["duration_s"] = *t.duration_s;
    j["output_times_s"] = t.output_times_s;
    j["output_times_default"] = t.output_times_default;
  }
  j["mode"] = plate_mode_name(t.mode);
  return j;
}

}  // namespace

nlohmann::json gk_model_to_json(const GKModel& m) {
  json j{{"kind", m.kind()}};
  if (m.has_free_spring()) j["Em_Pa"] = m.Em_Pa();
  if (m.has_free_dashpot()) j["Cm_Pa_s"] = m.Cm_Pa_s();
  json k = json::array();
  for (const auto& e : m.kelvin()) k.push_back({{"E_Pa", e.E_Pa}, {"C_Pa_s", e.C_Pa_s}});
  j["kelvin"] = k;
  return j;
}

nlohmann::json scenario_to_json(const Scenario& s) {
  json j;
  j["source"] = s.source;
  j["specimen"] = specimen_to_json(s.specimen);

  json mat = law_to_json(s.material.law);
  json pairs = json::array();
  for (const auto& p : s.material.pairs) {
    json pj = law_to_json(p.law);
    pj["phase_a"] = p.phase_a;
    pj["phase_b"] = p.phase_b;
    pairs.push_back(pj);
  }
  mat["pairs"] = pairs;
  j["material"] = mat;

  j["test"] = test_to_json(s.test);

  json plates{{"contact", plate_bonding_name(s.plates.contact)}};
  if (s.plates.contact == PlateBonding::elastic) {
    plates["wall_E_Pa"] = s.plates.wall_E_Pa;
    plates["wall_delta"] = s.plates.wall_delta;
    plates["wall_alpha"] = s.plates.wall_alpha;
  }
  j["plates"] = plates;

  const IntegratorSpec& in = s.integrator;
  json integ{{"kind", integrator_kind_name(in.kind)},
             {"inertia", in.inertia},
             {"mass_scale", in.mass_scale_auto ? json("auto") : json(in.mass_scale)}};
  const bool rtol_auto = in.kind == IntegratorKind::cvode && in.rtol_auto;
  if (rtol_auto || in.mass_scale_auto) {
    const bool history = is_history_test(s.test.kind);
    if (!history) integ["accuracy_deg"] = in.accuracy_deg;
    integ["accuracy_rel"] = in.accuracy_rel ? json(*in.accuracy_rel) : json(nullptr);
  }
  if (in.kind == IntegratorKind::cvode) {
    integ["rtol"] = in.rtol_auto ? json("auto") : json(in.rtol);
    // The tolerance chosen for "auto" (experiment/accuracy_target.hpp), which the run uses.
    if (in.rtol_auto) integ["rtol_chosen"] = in.rtol;
    integ["linear_solver"] = linear_solver_name(in.linear_solver);
    integ["max_order"] = in.max_order;
  } else if (in.kind == IntegratorKind::explicit_verlet) {
    integ["safety"] = in.safety;
  } else {
    // The frequency domain's preconditioner (CHOLMOD's factor or multigrid).
    integ["linear_solver"] = in.linear_solver == LinearSolverKind::amg ? "amg" : "direct";
  }
  j["integrator"] = integ;
  j["output"] = {{"vtk", s.output.vtk}, {"plots", s.output.plots}};
  j["run"] = {{"checkpoint_every_s", s.run.checkpoint_every_s}};
  return j;
}

}  // namespace vedem
