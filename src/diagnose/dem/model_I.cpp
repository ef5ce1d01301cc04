#include "vedem/diagnose/dem/model_I.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <functional>
#include <optional>
#include <utility>

#include "vedem/calibrate/fit_model.hpp"
#include "vedem/core/constants.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/diagnose/dem/frequencies.hpp"
#include "vedem/diagnose/dem/moduli.hpp"
#include "vedem/experiment/plate_tests.hpp"

namespace vedem::diagnose::dem {

namespace {

using Complex = std::complex<double>;

// A Maxwell law whose complex modulus at w is z (phase in (0, 90) deg): 1/z = 1/E + 1/(i w C),
// E = |z| / cos(phi), C = |z| / (w sin(phi)). Empty outside that range (no passive Maxwell law).
std::optional<GKModel> maxwell_with(Complex z, double w) {
  const double phi = std::atan2(z.imag(), z.real());
  if (!(phi > 0.0 && phi < kPi / 2) || !(std::abs(z) > 0.0)) return std::nullopt;
  return GKModel::maxwell(std::abs(z) / std::cos(phi), std::abs(z) / (w * std::sin(phi)));
}

// The quasi-static DEM moduli (G*_DEM in torsion, E*_DEM in axial loading) of Model I bonds N, T
// (delta 1) at the frequency f [Hz].
using TorsionAxial =
    std::function<std::pair<Complex, Complex>(const GKModel& N, const GKModel& T, double f)>;

// The bond moduli n, t at one frequency (see model_I.hpp): ok, or the note why not.
struct BondModuli {
  bool ok = false;
  std::string note;
  Complex rho, n, t;
};

// The ratio rho = t / n that gives G*_DEM / E*_DEM = Gt / Et at f, from rho_prev (0: none), by
// the secant iteration, then n, t scaled to Et.
BondModuli bond_moduli_at(const TorsionAxial& moduli, double f, Complex Gt, Complex Et,
                          Complex rho_prev) {
  BondModuli out;
  const double w = omega_from_hz(f);
  const Complex target = Gt / Et;
  // h(rho) = G*_DEM / E*_DEM - target with n = E*_law, t = rho E*_law; nullopt: not passive.
  std::pair<Complex, Complex> last;
  auto h = [&](Complex rho) -> std::optional<Complex> {
    const auto N = maxwell_with(Et, w), T = maxwell_with(rho * Et, w);
    if (!N || !T) return std::nullopt;
    last = moduli(*N, *T, f);
    return last.first / last.second - target;
  };
  // Start from the last frequency's ratio, else from t = G*_law (both bonds then passive).
  Complex r0 = rho_prev == 0.0 ? target : rho_prev;
  std::optional<Complex> h0 = h(r0);
  if (!h0 && r0 != target) h0 = h(r0 = target);
  if (!h0) {
    out.note = "the starting bond moduli at " + format_significant(f, 3) + " Hz are not passive";
    return out;
  }
  Complex r1 = r0 * target / (*h0 + target);  // a fixed-point step to start
  bool ok = false;
  for (int it = 0; it < 40; ++it) {
    const std::optional<Complex> h1 = h(r1);
    if (!h1) break;
    // 1e-8: far below the GK fits to the bond moduli that follow (~1e-4 relative).
    if (std::abs(*h1) <= 1e-8 * std::abs(target)) {
      ok = true;
      break;
    }
    // The secant step, halved while it would make the tangential bond non-passive.
    Complex step = *h1 * (r1 - r0) / (*h1 - *h0);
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
    out.note = "no passive bond moduli (phase 0-90 deg) reproduce G*/E* = " +
               format_significant(std::abs(target), 3) + " at " +
               format_significant(arg_deg(target), 3) + " deg (phase of G* minus phase of E*) at " +
               format_significant(f, 3) +
               " Hz (reduced): with passive Maxwell bonds this packing gives |G*/E*| = " +
               format_significant(lo_ratio, 3) + " (tangential 1e-3 x normal) to " +
               format_significant(hi_ratio, 3) +
               " (equal) (an unconfined isotropic material with a positive bulk modulus has "
               "|G/E| >= 1/3)";
    return out;
  }
  const Complex k = Et / last.second;
  out.rho = r1;
  out.n = k * Et;
  out.t = k * r1 * Et;
  const double pn_deg = arg_deg(out.n), pt_deg = arg_deg(out.t);
  if (!(pn_deg > 0.0 && pn_deg <= 90.0 && pt_deg > 0.0 && pt_deg <= 90.0)) {
    out.note = "the calibrated bond moduli at " + format_significant(f, 3) +
               " Hz (reduced) are not passive (normal " + format_significant(pn_deg, 3) +
               " deg, tangential " + format_significant(pt_deg, 3) + " deg)";
    return out;
  }
  out.ok = true;
  return out;
}

// The GK fits to the bond moduli found and the calibrated bonds' DEM on the grid (c.done).
void fit_bond_laws(const std::vector<calibrate::MasterPoint>& pn,
                   const std::vector<calibrate::MasterPoint>& pt, const std::vector<double>& grid,
                   const ExtendedModel& m, const TorsionAxial& moduli, ModelICalibration& c) {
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
    const Complex Gt = m.shear.modulus(w), Et = m.axial->modulus(w);
    es.add(std::abs(Gt), std::abs(G), arg_deg(Gt), arg_deg(G));
    ea.add(std::abs(Et), std::abs(E), arg_deg(Et), arg_deg(E));
  }
  c.shear = es.summary();
  c.axial = ea.summary();
  c.done = true;
  c.note = "calibrated at " + std::to_string(c.grid_points) + " reduced frequencies";
}

}  // namespace

ModelICalibration calibrate_model_I(const Specimen& specimen, const SystemOptions& so_in,
                                    const ExtendedModel& m, const std::vector<DataPoint>& points) {
  const auto t0 = std::chrono::steady_clock::now();
  ModelICalibration c;
  SystemOptions so_t = so_in, so_a = so_in;
  so_t.mode = PlateMode::torsion;
  so_a.mode = PlateMode::axial;
  const auto [lo, hi] = reduced_range(m, points);
  const std::vector<double> grid = calibration_grid(lo, hi);
  c.grid_Hz = grid;
  const TorsionAxial moduli = [&](const GKModel& N, const GKModel& T, double f) {
    const BondMaterials bm(BondMaterial{N, T, 1.0, 1.0});
    const FrequencyPoint a = frequency_point_exact(DemSystem(specimen, bm, so_t), f, false);
    const FrequencyPoint b = frequency_point_exact(DemSystem(specimen, bm, so_a), f, false);
    c.solves += 2;
    return std::make_pair(complex_modulus(a), complex_modulus(b));
  };
  std::vector<calibrate::MasterPoint> pn, pt;
  Complex rho_prev = 0.0;
  c.alpha_min = 1e300;
  for (double f : grid) {
    const double w = omega_from_hz(f);
    const BondModuli b =
        bond_moduli_at(moduli, f, m.shear.modulus(w), m.axial->modulus(w), rho_prev);
    if (!b.ok) {
      c.note = b.note;
      break;
    }
    c.bond_n.push_back(b.n);
    c.bond_t.push_back(b.t);
    pn.push_back({w, std::abs(b.n), arg_deg(b.n)});
    pt.push_back({w, std::abs(b.t), arg_deg(b.t)});
    c.alpha_min = std::min(c.alpha_min, std::abs(b.t / b.n));
    c.alpha_max = std::max(c.alpha_max, std::abs(b.t / b.n));
    rho_prev = b.rho;
  }
  c.grid_points = static_cast<int>(grid.size());
  if (pn.size() == grid.size()) fit_bond_laws(pn, pt, grid, m, moduli, c);
  c.wall_s = seconds_since(t0);
  return c;
}

DemLawRun model_I_run(const Specimen& specimen, const SystemOptions& so, bool inertia,
                      const ExtendedModel& m, const ModelICalibration& c,
                      const std::vector<DataPoint>& points, calibrate::ModulusKind kind,
                      int per_T) {
  const auto t0 = std::chrono::steady_clock::now();
  DemLawRun r;
  r.law = m.describe();
  r.delta = 1.0;
  r.solves = c.solves;
  dem_points(
      m, points, kind, per_T, inertia,
      [&](std::size_t g) {
        const double bT = m.vertical ? std::pow(10.0, m.log10_bT[g]) : 1.0;
        const double aT = std::pow(10.0, m.log10_aT[g]);
        return DemSystem(
            specimen,
            BondMaterials(BondMaterial{c.normal.scaled(bT).time_scaled(aT),
                                       c.tangential.scaled(bT).time_scaled(aT), 1.0, 1.0}),
            so);
      },
      r);
  r.wall_s = c.wall_s + seconds_since(t0);
  return r;
}

}  // namespace vedem::diagnose::dem
