// measure_system: counts and timings of the assembled DEM system (system_report.hpp).
#include "vedem/run/system_report.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <string>

#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/specimen/specimen_stats.hpp"

namespace vedem {

nlohmann::json SystemReport::to_json() const {
  nlohmann::json j;
  j["particles"] = particles;
  j["bonds"] = bonds;
  j["contacts_per_particle"] = contacts_per_particle;
  j["contacts_per_particle_rule"] =
      "bonds / particles, each bond counted once (coordination number = 2x)";
  j["plate_contacts"] = {{"bottom", plate_contacts_bottom}, {"top", plate_contacts_top}};
  j["sphere_porosity"] = sphere_porosity;
  j["plate_cells"] = {{"fixed_bottom", layout.fixed_particles},
                      {"moving_with_top", layout.plate_particles}};
  j["free_particles"] = layout.free_particles;
  j["contacts"] = {{"active", layout.active_contacts},
                   {"inactive", layout.inactive_contacts},
                   {"wall", layout.wall_contacts}};
  j["kelvin_elements_per_chain"] = kelvin_per_chain;
  j["state_size"] = state;
  j["state_split"] = {
      {"positions", positions}, {"velocities", velocities}, {"internal_variables", internal}};
  j["jacobian_nnz"] = jacobian_nnz;
  j["jacobian_density"] = jacobian_density;
  j["assembly_s"] = {{"each", assembly_s},
                     {"best", assembly_best_s},
                     {"mean", assembly_mean_s},
                     {"what",
                      "one DemSystem construction: contacts, laws, masses and layout (the Jacobian "
                      "is assembled on demand: jacobian_assembly_s)"}};
  j["jacobian_assembly_s"] = {
      {"each", jacobian_assembly_s},
      {"best", jacobian_assembly_best_s},
      {"mean", jacobian_assembly_mean_s},
      {"what", "DemSystem::assemble_jacobian into existing storage (values and pattern)"}};
  j["rhs_s"] = {{"evaluations", rhs_evaluations}, {"best", rhs_best_s}, {"mean", rhs_mean_s}};
  return j;
}

SystemReport measure_system(const Specimen& specimen, const BondMaterials& materials,
                            const SystemOptions& options, int repeats, int rhs_repeats,
                            std::unique_ptr<DemSystem>* keep) {
  if (repeats < 1)
    throw Error("assembly repeats = " + std::to_string(repeats) + " must be at least 1");
  if (rhs_repeats < 1)
    throw Error("rhs repeats = " + std::to_string(rhs_repeats) + " must be at least 1");
  SystemReport r;
  const SpecimenStats st = specimen_stats(specimen);
  r.particles = st.particles;
  r.bonds = st.bonds;
  r.contacts_per_particle = st.bonds_per_particle;
  r.plate_contacts_bottom = st.plate_contacts_bottom;
  r.plate_contacts_top = st.plate_contacts_top;
  double v_spheres_m3 = 0.0;
  for (const Particle& p : specimen.particles)
    v_spheres_m3 += 4.0 / 3.0 * kPi * std::pow(p.radius_m, 3);
  const double R = 0.5 * specimen.diameter_m;
  r.sphere_porosity = 1.0 - v_spheres_m3 / (kPi * R * R * specimen.height_m);

  std::unique_ptr<DemSystem> sys;
  for (int k = 0; k < repeats; ++k) {
    sys.reset();  // free the previous assembly first: the seed 002 system is large
    const auto t0 = std::chrono::steady_clock::now();
    sys = std::make_unique<DemSystem>(specimen, materials, options);
    r.assembly_s.push_back(seconds_since(t0));
  }
  r.assembly_best_s = *std::min_element(r.assembly_s.begin(), r.assembly_s.end());
  r.assembly_mean_s = std::accumulate(r.assembly_s.begin(), r.assembly_s.end(), 0.0) / repeats;

  // Re-assembly of the Jacobian alone into storage that already exists (the first pass
  // allocates it and is not counted).
  // Its nonzeros are counted on this copy: DemSystem::jacobian() would assemble a second one.
  std::int64_t jacobian_nnz = 0;
  {
    CscMatrix J;
    sys->assemble_jacobian(J);
    jacobian_nnz = J.nnz();
    for (int k = 0; k < repeats; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      sys->assemble_jacobian(J);
      r.jacobian_assembly_s.push_back(seconds_since(t0));
    }
    r.jacobian_assembly_best_s =
        *std::min_element(r.jacobian_assembly_s.begin(), r.jacobian_assembly_s.end());
    r.jacobian_assembly_mean_s =
        std::accumulate(r.jacobian_assembly_s.begin(), r.jacobian_assembly_s.end(), 0.0) / repeats;
  }
  r.layout = sys->layout();
  r.positions = sys->dof();
  r.velocities = sys->dof();
  r.internal = r.layout.internal;
  r.state = sys->state_size();
  r.jacobian_nnz = jacobian_nnz;
  r.jacobian_density =
      r.state > 0 ? static_cast<double>(r.jacobian_nnz) / (static_cast<double>(r.state) * r.state)
                  : 0;
  if (!sys->laws().empty())
    r.kelvin_per_chain = static_cast<int>(sys->laws().front().normal.kelvin_count());

  // A small non-zero state (1e-9 m scale): the cost of F does not depend on the values.
  std::vector<double> y(static_cast<std::size_t>(r.state)), ydot(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = 1e-9 * std::sin(0.37 * static_cast<double>(i));
  const double s_plate = 1e-6;
  double sum = 0.0, best = 0.0;
  for (int k = 0; k < rhs_repeats; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    sys->rhs(y.data(), s_plate, ydot.data());
    const double dt = seconds_since(t0);
    sum += dt;
    best = k == 0 ? dt : std::min(best, dt);
  }
  r.rhs_evaluations = rhs_repeats;
  r.rhs_best_s = best;
  r.rhs_mean_s = sum / rhs_repeats;
  if (keep) *keep = std::move(sys);
  return r;
}

}  // namespace vedem
