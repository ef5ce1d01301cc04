// run_simulation: `vedem simulate` as a library function (simulate.hpp).
#include "vedem/scenario/simulate.hpp"

#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include "vedem/core/error.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/integrate/cvode_integrator.hpp"
#include "vedem/integrate/explicit_integrator.hpp"
#include "vedem/integrate/frequency_solver.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/io/csv.hpp"
#include "vedem/rheology/prony.hpp"
#include "vedem/scenario/build.hpp"
#include "vedem/scenario/material_at.hpp"
#include "vedem/scenario/plot.hpp"
#include "vedem/scenario/version.hpp"
#include "vedem/specimen/specimen_stats.hpp"

namespace vedem {

namespace {

using json = nlohmann::json;
using cplx = std::complex<double>;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string g4(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

json counters_json(const IntegratorSummary& s) {
  return {{"integrator", s.integrator},     {"linear_solver", s.linear_solver}, {"steps", s.steps},
          {"rhs_evals", s.rhs_evals},       {"jac_evals", s.jac_evals},         {"factorizations", s.factorizations},
          {"newton_iters", s.newton_iters}, {"newton_conv_fails", s.newton_conv_fails},
          {"error_test_fails", s.error_test_fails}, {"last_order", s.last_order}, {"last_step_s", s.last_step_s},
          {"dt_s", s.dt_s},                 {"mass_scale", s.mass_scale},       {"wall_s", s.wall_s}};
}

void add_counters(IntegratorSummary& total, const IntegratorSummary& s) {
  if (total.integrator.empty()) total.integrator = s.integrator;
  if (total.linear_solver.empty()) total.linear_solver = s.linear_solver;
  total.steps += s.steps;
  total.rhs_evals += s.rhs_evals;
  total.jac_evals += s.jac_evals;
  total.factorizations += s.factorizations;
  total.newton_iters += s.newton_iters;
  total.newton_conv_fails += s.newton_conv_fails;
  total.error_test_fails += s.error_test_fails;
  total.last_order = s.last_order;
  total.last_step_s = s.last_step_s;
  total.dt_s = s.dt_s;
  total.mass_scale = s.mass_scale;
  total.wall_s += s.wall_s;
}

// strain: the test's strain amplitude (creep: an estimate), which sets CVODE's tolerance scales
// through scales_for_plate_test on the system each run is given.
IntegratorFactory make_factory(const IntegratorSpec& spec, double strain) {
  if (spec.kind == IntegratorKind::cvode) {
    CvodeOptions o;
    o.rtol = spec.rtol;
    o.max_order = spec.max_order;
    o.linear_solver = spec.linear_solver == LinearSolverKind::klu ? LinearSolver::klu : LinearSolver::condensed;
    o.validate();
    return [o, strain](const DemSystem& s, PlateInput in) {
      return std::make_unique<CvodeIntegrator>(s, std::move(in), scales_for_plate_test(s, strain, o));
    };
  }
  ExplicitOptions o;
  o.safety = spec.safety;
  o.validate();
  return [o](const DemSystem& s, PlateInput in) { return std::make_unique<ExplicitIntegrator>(s, std::move(in), o); };
}

// The steady state at the instant the plate is at its peak, s = s0, from the frequency-domain
// solution: q = Re(Q) s0, v = Re(i w Q) s0, and every chain's internal displacements from its
// complex force f = k*(w) u: u_i = f / (k_i + i w c_i), u_vp = f / (i w c_m) (GKChain order).
std::vector<double> steady_state_snapshot(const DemSystem& sys, double omega, bool inertia, double s0,
                                          cplx* plate_stiffness) {
  FrequencySolver solver(sys, inertia);
  *plate_stiffness = solver.solve(omega).plate_stiffness;
  const auto& Q = solver.displacement();
  const std::int64_t nd = sys.dof();
  std::vector<double> y(static_cast<std::size_t>(sys.state_size()), 0.0), yim(y.size(), 0.0);
  for (std::int64_t k = 0; k < nd; ++k) {
    y[k] = Q[k].real() * s0;
    yim[k] = Q[k].imag() * s0;
    y[nd + k] = (cplx(0.0, omega) * Q[k]).real() * s0;
  }
  const auto& contacts = sys.contacts();
  for (std::size_t ci = 0; ci < contacts.size(); ++ci) {
    const auto& c = contacts[ci];
    const auto ure = sys.contact_displacement(static_cast<int>(ci), y.data(), s0);
    const auto uim = sys.contact_displacement(static_cast<int>(ci), yim.data(), 0.0);
    const auto& law = sys.laws()[c.law];
    std::int64_t off = 2 * nd + c.z_offset;
    for (int d = 0; d < 3; ++d) {
      const GKChain& ch = d == 0 ? law.normal : law.tangential;
      const cplx u(ure[d], uim[d]);
      cplx J = 1.0 / ch.k_m();
      if (ch.has_dashpot()) J += 1.0 / (cplx(0.0, omega) * ch.c_m());
      for (int i = 0; i < ch.kelvin_count(); ++i) J += 1.0 / cplx(ch.k()[i], omega * ch.c()[i]);
      const cplx f = u / J;
      for (int i = 0; i < ch.kelvin_count(); ++i) y[off + i] = (f / cplx(ch.k()[i], omega * ch.c()[i])).real();
      if (ch.has_dashpot()) y[off + ch.kelvin_count()] = (f / (cplx(0.0, omega) * ch.c_m())).real();
      off += ch.internal_count();
    }
  }
  return y;
}

std::string particles_vtk(const Specimen& sp, const std::vector<Vec3>& u, const std::vector<std::array<double, 6>>& sig,
                          const std::string& title) {
  std::ostringstream o;
  o.precision(9);
  const std::size_t n = sp.particles.size();
  o << "# vtk DataFile Version 3.0\n" << title << "\nASCII\nDATASET POLYDATA\nPOINTS " << n << " double\n";
  for (const auto& p : sp.particles) o << p.x_m[0] << ' ' << p.x_m[1] << ' ' << p.x_m[2] << '\n';
  o << "VERTICES " << n << ' ' << 2 * n << '\n';
  for (std::size_t i = 0; i < n; ++i) o << "1 " << i << '\n';
  o << "POINT_DATA " << n << "\nSCALARS phase int 1\nLOOKUP_TABLE default\n";
  for (const auto& p : sp.particles) o << p.phase << '\n';
  o << "SCALARS radius_m double 1\nLOOKUP_TABLE default\n";
  for (const auto& p : sp.particles) o << p.radius_m << '\n';
  o << "VECTORS displacement_m double\n";
  for (const auto& d : u) o << d[0] << ' ' << d[1] << ' ' << d[2] << '\n';
  o << "TENSORS stress_Pa double\n";  // {xx, yy, zz, xy, xz, yz} as a symmetric 3x3
  for (const auto& s : sig)
    o << s[0] << ' ' << s[3] << ' ' << s[4] << '\n'
      << s[3] << ' ' << s[1] << ' ' << s[5] << '\n'
      << s[4] << ' ' << s[5] << ' ' << s[2] << "\n\n";
  return o.str();
}

}  // namespace

SimulationRun run_simulation(const Scenario& sc, const SimulateOptions& opt) {
  if (opt.out_dir.empty()) throw Error("--out must name an output directory");
  const auto t_start = std::chrono::steady_clock::now();
  auto progress = [&](const std::string& line) {
    if (opt.progress) opt.progress(line);
  };
  if (!sc.material.law.normal.data)
    throw Error(sc.source + ": [material] file \"" + sc.material.law.normal.file + "\" was not loaded");

  // ---- build (input errors surface here, before anything is written)
  const BuiltSpecimen built = build_specimen(sc);
  const Specimen& sp = built.specimen;
  const BondMaterials materials = make_bond_materials(sc, sp);
  const auto t_sys = std::chrono::steady_clock::now();
  const DemSystem sys(sp, materials, make_system_options(sc));
  const double system_s = seconds_since(t_sys);
  if (sys.free_particles() == 0)
    throw Error(sc.source + ": [specimen] every particle touches a plate (no free particle): the test needs a "
                "specimen at least three particle layers high");
  const MaterialAtTemperature macro = material_at_temperature(*sc.material.law.normal.data, sc.test.temp_C, "[test] temp_C");
  const bool dynamic = sc.test.kind == TestKind::dsr || sc.test.kind == TestKind::uniaxial;
  const bool axial = sys.options().mode == PlateMode::axial;
  const std::string mod = axial ? "Estar_Pa" : "Gstar_Pa";
  const bool time_domain = sc.integrator.kind != IntegratorKind::frequency;
  IntegratorFactory factory;
  // The strain that sets the tolerance scales: the test's amplitude, or for creep the macroscopic
  // creep strain at the end of the run (the DEM's differs from it by the factor delta absorbs).
  const double strain_scale = sc.test.kind == TestKind::creep
                                  ? *sc.test.stress_Pa * macro.model.creep_compliance(*sc.test.duration_s)
                                  : sc.test.strain;
  if (time_domain) factory = make_factory(sc.integrator, strain_scale);
  DynamicTestOptions dyn;
  dyn.strain = sc.test.strain;
  dyn.ramp_cycles = sc.test.ramp_cycles;
  dyn.steady_cycles = sc.test.cycles;
  dyn.fit_cycles = std::max(1, std::min(2, sc.test.cycles - 1));
  dyn.samples_per_cycle = sc.test.samples_per_cycle;
  if (dynamic && time_domain) dyn.validate();
  const SpecimenStats st = specimen_stats(sp);

  // ---- outputs
  std::error_code ec;
  std::filesystem::create_directories(opt.out_dir, ec);
  if (ec) throw Error("--out = \"" + opt.out_dir + "\": cannot create the directory: " + ec.message());
  const std::filesystem::path dir(opt.out_dir);
  const std::string summary_path = (dir / "summary.json").string();
  const std::string csv_path = (dir / "results.csv").string();
  SimulationRun run;
  run.files = {summary_path, csv_path};

  json j;
  j["vedem_version"] = kVersion;
  j["command"] = "simulate";
  j["status"] = "running";
  j["inputs"] = scenario_to_json(sc);
  j["test"] = {{"kind", test_kind_name(sc.test.kind)},
               {"mode", plate_mode_name(sys.options().mode)},
               {"temp_C", macro.T_C ? json(*macro.T_C) : json(nullptr)},
               {"integrator", integrator_kind_name(sc.integrator.kind)},
               {"inertia", sc.integrator.inertia}};
  j["specimen"] = {{"kind", sp.kind},
                   {"particles", st.particles},
                   {"bonds", st.bonds},
                   {"bonds_per_particle", st.bonds_per_particle},
                   {"build_wall_s", built.wall_s}};
  const SystemLayout& L = sys.layout();
  j["system"] = {{"free_particles", L.free_particles},
                 {"active_contacts", L.active_contacts},
                 {"wall_contacts", L.wall_contacts},
                 {"state_size", L.state},
                 {"state_split", {{"positions", L.dof}, {"velocities", L.dof}, {"internal_variables", L.internal}}},
                 {"jacobian_nnz", sys.jacobian().nnz()},
                 {"assembly_wall_s", system_s},
                 {"modulus_factor", modulus_factor(sys)}};
  j["macro_model"] = {{"what", "the [material] law at the test temperature (time-temperature shifted)"},
                      {"model", gk_model_to_json(macro.model)},
                      {"aT", macro.aT},
                      {"bT", macro.bT}};
  j["results"] = json::array();
  IntegratorSummary total;
  std::ostringstream csv;
  if (dynamic)
    csv << "freq_Hz," << mod << ",phase_deg,macro_" << mod << ",macro_phase_deg,ratio_to_macro,phase_minus_macro_deg,"
        << "integrator,steps,wall_s,steady\n";
  else if (sc.test.kind == TestKind::creep)
    csv << "t_s,J_1_Pa,macro_J_1_Pa,ratio_to_macro,strain,stress_Pa\n";
  else
    csv << "t_s,G_Pa,macro_G_Pa,ratio_to_macro,strain,stress_Pa\n";

  auto flush = [&]() {
    j["integrator_totals"] = time_domain ? counters_json(total) : json({{"integrator", "frequency"}, {"steps", 0}});
    j["wall_s"] = seconds_since(t_start);
    j["files"] = run.files;
    io::write_file_atomic(csv_path, csv.str());
    io::write_file_atomic(summary_path, j.dump(2) + "\n");
  };
  flush();
  progress("vedem simulate: " + std::to_string(st.particles) + " particles, " + std::to_string(L.active_contacts) +
           " contacts, state " + std::to_string(L.state) + ", system built in " + g4(system_s) + " s; " +
           test_kind_name(sc.test.kind) + " with " + integrator_kind_name(sc.integrator.kind));

  try {
    if (dynamic) {
      const std::size_t n = sc.test.freq_Hz.size();
      for (std::size_t i = 0; i < n; ++i) {
        const double f = sc.test.freq_Hz[i];
        const FrequencyPoint p = time_domain ? frequency_point_time(sys, f, dyn, factory)
                                             : frequency_point_exact(sys, f, sc.integrator.inertia);
        const double w = omega_from_hz(f);
        const double mG = macro.model.modulus_abs_Pa(w), mphi = macro.model.phase_deg(w);
        json e{{"freq_Hz", f},
               {mod, p.modulus_Pa},
               {"phase_deg", p.phase_deg},
               {"macro_" + mod, mG},
               {"macro_phase_deg", mphi},
               {"ratio_to_macro", p.modulus_Pa / mG},
               {"phase_minus_macro_deg", p.phase_deg - mphi},
               {"integrator", p.integrator},
               {"steps", time_domain ? p.summary.steps : 0L},
               {"wall_s", p.wall_s}};
        if (time_domain) {
          e["counters"] = counters_json(p.summary);
          e["cycles_used"] = p.cycles_used;
          e["cycle_amplitude_change"] = p.cycle_amplitude_change;
          e["cycle_phase_change_deg"] = p.cycle_phase_change_deg;
          e["steady"] = p.steady;
          add_counters(total, p.summary);
        }
        j["results"].push_back(e);
        csv << io::csv_number(f) << ',' << io::csv_number(p.modulus_Pa) << ',' << io::csv_number(p.phase_deg) << ','
            << io::csv_number(mG) << ',' << io::csv_number(mphi) << ',' << io::csv_number(p.modulus_Pa / mG) << ','
            << io::csv_number(p.phase_deg - mphi) << ',' << p.integrator << ','
            << (time_domain ? p.summary.steps : 0L) << ',' << io::csv_number(p.wall_s) << ',' << (p.steady ? 1 : 0)
            << '\n';
        flush();
        progress("vedem simulate: point " + std::to_string(i + 1) + "/" + std::to_string(n) + ": " + g4(f) + " Hz, |" +
                 (axial ? "E" : "G") + "*| " + g4(p.modulus_Pa) + " Pa (macro " + g4(mG) + "), phase " +
                 g4(p.phase_deg) + " deg (macro " + g4(mphi) + "), " + p.integrator + ", " +
                 std::to_string(time_domain ? p.summary.steps : 0L) + " steps, " + g4(p.wall_s) + " s" +
                 (time_domain && !p.steady ? " (NOT steady)" : ""));
      }
    } else {
      const bool creep = sc.test.kind == TestKind::creep;
      IntegratorSummary s;
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<HistoryPoint> h;
      if (creep) {
        CreepOptions c;
        c.stress_Pa = *sc.test.stress_Pa;
        c.output_times_s = sc.test.output_times_s;
        h = creep_test(sys, c, factory, &s);
      } else {
        RelaxationOptions r;
        r.strain = sc.test.strain;
        r.output_times_s = sc.test.output_times_s;
        h = relaxation_test(sys, r, factory, &s);
      }
      add_counters(total, s);
      const PronySeries prony = creep ? PronySeries{} : to_prony(macro.model);
      for (const auto& p : h) {
        const double m = creep ? macro.model.creep_compliance(p.t_s) : prony.relaxation_modulus_Pa(p.t_s);
        j["results"].push_back({{"t_s", p.t_s},
                                {creep ? "J_1_Pa" : "G_Pa", p.value},
                                {creep ? "macro_J_1_Pa" : "macro_G_Pa", m},
                                {"ratio_to_macro", p.value / m},
                                {"strain", p.strain},
                                {"stress_Pa", p.stress_Pa},
                                {"integrator", s.integrator},
                                {"steps", s.steps},
                                {"wall_s", s.wall_s}});
        csv << io::csv_number(p.t_s) << ',' << io::csv_number(p.value) << ',' << io::csv_number(m) << ','
            << io::csv_number(p.value / m) << ',' << io::csv_number(p.strain) << ',' << io::csv_number(p.stress_Pa)
            << '\n';
      }
      flush();
      progress("vedem simulate: " + std::string(creep ? "creep" : "relaxation") + ", " + std::to_string(h.size()) +
               " output times to " + g4(h.empty() ? 0.0 : h.back().t_s) + " s, " + std::to_string(s.steps) +
               " steps, " + g4(seconds_since(t0)) + " s");
    }
  } catch (const std::exception& e) {
    j["status"] = std::string("failed: ") + e.what();
    flush();
    throw;
  }

  // ---- particles (VTK): the steady state at the last frequency, at peak plate motion
  if (sc.output.vtk && dynamic) {
    const double f = sc.test.freq_Hz.back(), s0 = plate_amplitude(sys, sc.test.strain);
    cplx R;
    const std::vector<double> y = steady_state_snapshot(sys, omega_from_hz(f), sc.integrator.inertia, s0, &R);
    const double reaction = sys.plate_reaction(y.data(), s0);
    const double check = std::abs(reaction - R.real() * s0) / (std::abs(R) * s0);
    const std::string vtk = (dir / "particles.vtk").string();
    io::write_file_atomic(vtk, particles_vtk(sp, sys.particle_displacement(y.data(), s0),
                                             sys.particle_stress(y.data(), s0),
                                             "vedem simulate: steady state at " + g4(f) + " Hz, peak plate motion"));
    run.files.push_back(vtk);
    j["vtk"] = {{"file", vtk},
                {"freq_Hz", f},
                {"instant", "peak plate motion, s = s0 (steady state from the frequency-domain solution)"},
                {"plate_amplitude", s0},
                {"reaction_check_rel", check}};
  } else if (sc.output.vtk) {
    j["vtk"] = "not written: the particle view is for dsr and uniaxial tests";
  }

  // ---- plot
  if (sc.output.plots) {
    std::vector<PlotRequest> plots;
    if (dynamic) {
      const std::string M = axial ? "|E*|" : "|G*|";
      plots.push_back(
          {"results.png",
           "set multiplot layout 2,1 title " + gnuplot_quote(std::string("vedem simulate: ") + test_kind_name(sc.test.kind) +
                                                            ", " + integrator_kind_name(sc.integrator.kind) + ", " +
                                                            std::to_string(st.particles) + " particles") +
               "\nset logscale xy\nset format x '10^{%T}'\nset format y '10^{%T}'\nset xlabel 'frequency (Hz)'\nset ylabel '" + M +
               " (Pa)'\nplot 'results.csv' every ::1 using 1:2 with linespoints pt 7 lw 2 title 'DEM', "
               "'results.csv' every ::1 using 1:4 with linespoints pt 6 lw 1 dt 2 title 'macro law'\n"
               "unset logscale y\nset format y '%g'\nset ylabel 'phase angle (deg)'\n"
               "plot 'results.csv' every ::1 using 1:3 with linespoints pt 7 lw 2 title 'DEM', "
               "'results.csv' every ::1 using 1:5 with linespoints pt 6 lw 1 dt 2 title 'macro law'\nunset multiplot"});
    } else {
      const bool creep = sc.test.kind == TestKind::creep;
      plots.push_back({"results.png", std::string("set logscale xy\nset format x '10^{%T}'\nset xlabel 't (s)'\n") +
                                          "set ylabel '" + (creep ? "J(t) (1/Pa)" : "G(t) (Pa)") +
                                          "'\nplot 'results.csv' every ::1 using 1:2 with linespoints pt 7 lw 2 "
                                          "title 'DEM', 'results.csv' every ::1 using 1:3 with lines dt 2 lw 1 "
                                          "title 'macro law'"});
    }
    const PlotOutcome po = draw_plots(opt.out_dir, "results_plot.gp", plots);
    for (const auto& f : po.files) run.files.push_back(f);
    j["plots"] = po.note;
    run.lines.push_back("  " + po.note);
  }

  if (dynamic && !j["results"].empty()) {
    // The headline of the DEM identity: one DEM/macro modulus ratio, equal phases.
    double rmin = 0, rmax = 0, dmax = 0;
    for (std::size_t i = 0; i < j["results"].size(); ++i) {
      const double r = j["results"][i]["ratio_to_macro"].get<double>();
      const double dphi = std::abs(j["results"][i]["phase_minus_macro_deg"].get<double>());
      rmin = i == 0 ? r : std::min(rmin, r);
      rmax = i == 0 ? r : std::max(rmax, r);
      dmax = std::max(dmax, dphi);
    }
    j["identity"] = {{"ratio_to_macro_min", rmin}, {"ratio_to_macro_max", rmax}, {"max_abs_phase_minus_macro_deg", dmax}};
    run.lines.push_back("  DEM / macro " + std::string(axial ? "|E*|" : "|G*|") + " ratio " + g4(rmin) +
                        (rmax != rmin ? " to " + g4(rmax) : std::string()) + ", largest |phase - macro phase| " +
                        g4(dmax) + " deg");
  }
  j["status"] = "complete";
  flush();
  run.summary = j;
  run.lines.insert(run.lines.begin(), "vedem simulate: " + std::to_string(j["results"].size()) + " results in " +
                                          g4(seconds_since(t_start)) + " s -> " + opt.out_dir + "/summary.json");
  return run;
}

}  // namespace vedem
