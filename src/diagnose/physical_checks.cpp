// Model-free checks of measured sweeps (physical_checks.hpp).
#include "vedem/diagnose/physical_checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"

namespace vedem::diagnose {

namespace {

constexpr double kLn10 = 2.302585092994046;

struct SweepPoint {
  double x = 0;      // log10 w
  double lnG = 0;    // ln |X*|
  double phase = 0;  // deg
  int m = 0;         // replicates averaged
};
using Sweep = std::vector<SweepPoint>;

// (kind, T) -> sweep sorted by frequency, replicates averaged at equal frequency.
std::map<std::pair<int, double>, Sweep> sweeps_of(const std::vector<DataPoint>& pts) {
  std::map<std::pair<int, double>, std::map<long long, SweepPoint>> acc;
  for (const auto& p : pts) {
    const double x = std::log10(p.omega_rad_s);
    auto& s = acc[{static_cast<int>(p.kind), p.T_C}][std::llround(x * 1e6)];
    s.x += x;
    s.lnG += std::log(p.modulus_Pa);
    s.phase += p.phase_deg;
    s.m += 1;
  }
  std::map<std::pair<int, double>, Sweep> out;
  for (auto& [key, m] : acc) {
    Sweep& s = out[key];
    for (auto& [k, v] : m) {
      v.x /= v.m;
      v.lnG /= v.m;
      v.phase /= v.m;
      s.push_back(v);
    }
  }
  return out;
}

// Least-squares slope of y on x and sum of squared x deviations.
std::pair<double, double> slope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i] / x.size();
    my += y[i] / y.size();
  }
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  return {sxx > 0 ? sxy / sxx : 0.0, sxx};
}

}  // namespace

void PhysicalCheckOptions::validate() const {
  if (window < 3) throw Error("window = " + std::to_string(window) + " must be at least 3 points");
  if (storage_window < 3)
    throw Error("storage_window = " + std::to_string(storage_window) +
                " must be at least 3 points");
  require_positive_finite("z_critical", z_critical);
  require_non_negative_finite("min_vgp_tolerance_deg", min_vgp_tolerance_deg);
}

calibrate::VgpCheck vgp_after_vertical(const std::vector<DataPoint>& pts,
                                       const std::vector<double>& T_C,
                                       const std::vector<double>& log10_bT, double tol) {
  const auto sw = sweeps_of(pts);
  std::vector<calibrate::Isotherm> iso;
  std::vector<double> b;
  for (const auto& [key, s] : sw) {
    if (key.first != static_cast<int>(calibrate::ModulusKind::shear) || s.size() < 3) continue;
    const auto it = std::find(T_C.begin(), T_C.end(), key.second);
    if (it == T_C.end())
      throw Error("vgp_after_vertical: no vertical shift for " + format_value(key.second) + " C");
    calibrate::Isotherm I;
    I.T_C = key.second;
    for (const auto& q : s)
      I.points.push_back(calibrate::IsothermPoint{std::pow(10.0, q.x), std::exp(q.lnG), q.phase});
    iso.push_back(I);
    b.push_back(log10_bT[static_cast<std::size_t>(it - T_C.begin())]);
  }
  return calibrate::van_gurp_palmen(iso, b, tol);
}

namespace {

// G' must not fall with frequency (a sliding window's slope of ln G' against ln w, judged
// against the noise), and the Booij-Thoone relation phase = 90 deg x dlog|G*|/dlog w at each
// window's centre (first-order Kramers-Kronig).
void check_storage_and_booij_thoone(PhysicalChecks& c,
                                    const std::map<std::pair<int, double>, Sweep>& sw,
                                    const NoiseModel& nz, const PhysicalCheckOptions& opt,
                                    int flagged) {
  const double sG = nz.sigma_lnG, sP = nz.sigma_phase_rad;
  const int shear = static_cast<int>(calibrate::ModulusKind::shear);
  const int W = opt.window;
  // ---- G' must not fall; Booij-Thoone
  double bt_ss = 0;
  int bt_n = 0;
  for (const auto& [key, s] : sw) {
    if (static_cast<int>(s.size()) < W) continue;
    const double T = key.second;
    BooijThoone bt;
    bt.T_C = T;
    int nbt = 0;
    StorageFall seg;
    bool open = false;
    for (std::size_t i = 0; i + static_cast<std::size_t>(W) <= s.size(); ++i) {
      std::vector<double> x, y, yg;
      double var = 0;
      bool ok = true;
      for (int j = 0; j < W; ++j) {
        const auto& q = s[i + static_cast<std::size_t>(j)];
        const double Gp = std::exp(q.lnG) * std::cos(q.phase * kRadPerDeg);
        if (!(Gp > 0)) ok = false;
        x.push_back(q.x * kLn10);
        y.push_back(ok ? std::log(Gp) : 0.0);
        yg.push_back(q.lnG);
        const double t = std::tan(std::min(q.phase, 89.9) * kRadPerDeg);
        var += (sG * sG + t * t * sP * sP) / std::max(1, q.m) / W;
      }
      // Booij-Thoone at the window's centre
      const auto [sl, sxx] = slope(x, yg);
      const auto& mid = s[i + static_cast<std::size_t>(W / 2)];
      const double dev = mid.phase - 90.0 * sl;
      bt_ss += dev * dev;
      ++bt_n;
      bt.rms_deg += dev * dev;
      bt.max_deg = std::max(bt.max_deg, std::abs(dev));
      ++nbt;
      (void)ok;
    }
    if (nbt > 0 && key.first == shear) {
      bt.rms_deg = std::sqrt(bt.rms_deg / nbt);
      c.booij_thoone.push_back(bt);
    }
    const int SW = opt.storage_window;
    if (static_cast<int>(s.size()) < SW) continue;
    for (std::size_t i = 0; i + static_cast<std::size_t>(SW) <= s.size(); ++i) {
      std::vector<double> x, y;
      double var = 0;
      bool ok = true;
      for (int j = 0; j < SW; ++j) {
        const auto& q = s[i + static_cast<std::size_t>(j)];
        const double Gp = std::exp(q.lnG) * std::cos(q.phase * kRadPerDeg);
        if (!(Gp > 0)) ok = false;
        x.push_back(q.x * kLn10);
        y.push_back(ok ? std::log(Gp) : 0.0);
        const double t = std::tan(std::min(q.phase, 89.9) * kRadPerDeg);
        var += (sG * sG + t * t * sP * sP) / std::max(1, q.m) / SW;
      }
      if (!ok) continue;
      const auto [sp, sx] = slope(x, y);
      const double se = std::sqrt(var / sx);
      const double z = se > 0 ? sp / se : (sp < 0 ? -1e9 : 0.0);
      const bool falls = sp < 0 && z < -opt.z_critical;
      const double flo = std::pow(10.0, s[i].x) / (2 * kPi),
                   fhi = std::pow(10.0, s[i + SW - 1].x) / (2 * kPi);
      if (falls) {
        if (!open) {
          seg = StorageFall{T, flo, fhi, sp, z};
          open = true;
        } else {
          seg.f_hi_Hz = fhi;
          if (z < seg.z) {
            seg.z = z;
            seg.slope = sp;
          }
        }
      } else if (open) {
        if (key.first == shear) c.storage_falls.push_back(seg);
        open = false;
      }
    }
    if (open && key.first == shear) c.storage_falls.push_back(seg);
  }
  c.storage_ok = c.storage_falls.empty();
  c.booij_thoone_rms_deg = bt_n ? std::sqrt(bt_ss / bt_n) : 0.0;
  if (c.storage_ok) {
    c.lines.push_back(
        "storage modulus G' rises with frequency in every sweep (no fall beyond the noise)");
  } else {
    std::string s =
        "storage modulus G' FALLS with frequency (impossible for a passive material; the signature "
        "of "
        "uncorrected instrument inertia) at";
    for (const auto& f : c.storage_falls)
      s += " " + format_significant(f.T_C, 3) + " C " + format_significant(f.f_lo_Hz, 3) + "-" +
           format_significant(f.f_hi_Hz, 3) + " Hz (slope " + format_significant(f.slope, 3) +
           ", z " + format_significant(f.z, 3) + ");";
    c.lines.push_back(s);
  }
  if (flagged > 0)
    c.lines.push_back(std::to_string(flagged) +
                      " point(s) with phase > 90 deg in the file (left out of the fits): "
                      "the measured torque is dominated by inertia there");
  bool has_shear = false;  // the modulus named: |G*| with shear sweeps, |E*| for axial only
  for (const auto& kv : sw) has_shear = has_shear || kv.first.first == shear;
  c.lines.push_back(std::string("Booij-Thoone (phase vs 90 deg x slope of log") +
                    (has_shear || sw.empty() ? "|G*|" : "|E*|") + "): rms deviation " +
                    format_significant(c.booij_thoone_rms_deg, 3) +
                    " deg over all sweeps (first-order Kramers-Kronig; a few degrees is normal)");
}

// The van Gurp-Palmen overlap of the shear isotherms, with a tolerance from the noise and the
// curves' interpolation error.
void check_van_gurp_palmen(PhysicalChecks& c, const std::map<std::pair<int, double>, Sweep>& sw,
                           const NoiseModel& nz, const PhysicalCheckOptions& opt) {
  const double sG = nz.sigma_lnG, sP = nz.sigma_phase_rad;
  const int shear = static_cast<int>(calibrate::ModulusKind::shear);
  // ---- van Gurp-Palmen
  std::vector<calibrate::Isotherm> iso;
  std::vector<double> allG, allP;
  double interp_ss = 0;  // linear-interpolation error of the phase curves, ~ second difference / 8
  int interp_n = 0;
  int m = 1;
  for (const auto& [key, s] : sw) {
    if (key.first != shear || s.size() < 3) continue;
    calibrate::Isotherm I;
    I.T_C = key.second;
    for (const auto& q : s) {
      I.points.push_back(calibrate::IsothermPoint{std::pow(10.0, q.x), std::exp(q.lnG), q.phase});
      allG.push_back(q.lnG / kLn10);
      allP.push_back(q.phase);
      m = std::max(m, q.m);
    }
    for (std::size_t i = 1; i + 1 < s.size(); ++i) {
      const double d2 = s[i - 1].phase - 2 * s[i].phase + s[i + 1].phase;
      interp_ss += d2 * d2 / 64.0;
      ++interp_n;
    }
    iso.push_back(I);
  }
  if (iso.size() >= 2) {
    const double vslope = slope(allG, allP).first;  // deg per decade of |G*|
    const double sP_deg = sP / kRadPerDeg, sL10 = sG / kLn10;
    // Noise of the averaged points plus the interpolation error of each curve (the second
    // differences also hold noise, 6 sigma^2 / 64: a little more allowance, never less).
    const double sinterp2 = interp_n ? interp_ss / interp_n : 0.0;
    const double seff = std::sqrt((sP_deg * sP_deg + vslope * vslope * sL10 * sL10) / m + sinterp2);
    // The rms of a difference of two such curves over an overlap holding ~m_o independent points
    // is sqrt(2) seff sqrt(chi2_{m_o} / m_o); its z_crit upper bound is
    // sqrt(2) seff sqrt(1 + z_crit sqrt(2 / m_o)), with m_o half the shorter isotherm.
    std::size_t shortest = iso.front().points.size();
    for (const auto& I : iso) shortest = std::min(shortest, I.points.size());
    const double mo = std::max(3.0, 0.5 * static_cast<double>(shortest));
    const double tol =
        std::max(opt.min_vgp_tolerance_deg,
                 std::sqrt(2.0) * seff * std::sqrt(1.0 + opt.z_critical * std::sqrt(2.0 / mo)));
    c.vgp = calibrate::van_gurp_palmen(iso, {}, tol);
    c.vgp_ok = c.vgp->acceptable;
    c.lines.push_back(c.vgp->verdict + " (tolerance from the noise)");
  }
}

// The phase slope over the lowest frequencies of the warmest shear sweep: an elastic plateau
// (phase falling toward low frequency beyond the noise) or flow.
void check_plateau(PhysicalChecks& c, const std::map<std::pair<int, double>, Sweep>& sw,
                   const NoiseModel& nz, const PhysicalCheckOptions& opt) {
  const double sP = nz.sigma_phase_rad;
  const int shear = static_cast<int>(calibrate::ModulusKind::shear);
  // ---- plateau on the warmest shear sweep
  const Sweep* warm = nullptr;
  for (const auto& [key, s] : sw)
    if (key.first == shear && s.size() >= 4) {
      warm = &s;
      c.plateau_T_C = key.second;
    }
  if (warm) {
    std::vector<double> x, y;
    const std::size_t half = std::max<std::size_t>(4, warm->size() / 2);
    int mm = 1;
    for (std::size_t i = 0; i < std::min(half, warm->size()); ++i) {
      x.push_back((*warm)[i].x);
      y.push_back((*warm)[i].phase);
      mm = std::max(mm, (*warm)[i].m);
    }
    const auto [b, sxx] = slope(x, y);
    const double se = (sP / kRadPerDeg) / std::sqrt(static_cast<double>(mm)) / std::sqrt(sxx);
    c.plateau_slope_deg_per_decade = b;
    c.plateau_z = se > 0 ? b / se : 0.0;
    c.plateau = b > 0 && c.plateau_z > opt.z_critical;
    c.lines.push_back(
        std::string("lowest frequencies of the warmest sweep (") +
        format_significant(c.plateau_T_C, 3) + " C): phase " + (b > 0 ? "falls" : "rises") +
        " toward low frequency by " + format_significant(std::abs(b), 3) + " deg per decade (z " +
        format_significant(c.plateau_z, 3) + "): " +
        (c.plateau ? "an elastic plateau (no terminal flow in sight)" : "consistent with flow"));
  }
}

// Shear and axial rows at equal (T, f): whether |E*|/|G*| and the phase difference stay constant
// (one chain can carry both) or change with frequency.
void check_shear_axial(PhysicalChecks& c, const std::map<std::pair<int, double>, Sweep>& sw,
                       const NoiseModel& nz, const PhysicalCheckOptions& opt) {
  const double sG = nz.sigma_lnG, sP = nz.sigma_phase_rad;
  const int shear = static_cast<int>(calibrate::ModulusKind::shear),
            axial = static_cast<int>(calibrate::ModulusKind::axial);
  // ---- shear / axial
  bool has_s = false, has_a = false;
  for (const auto& [key, s] : sw) (key.first == shear ? has_s : has_a) = true;
  c.has_shear_and_axial = has_s && has_a;
  if (c.has_shear_and_axial) {
    double sxr = 0, sxxr = 0, sxp = 0, sum_r = 0, sum_p = 0;
    int n = 0, mm = 1;
    for (const auto& [key, s] : sw) {
      if (key.first != axial) continue;
      auto it = sw.find({shear, key.second});
      if (it == sw.end()) continue;
      std::vector<double> x, r, p;
      for (const auto& qa : s)
        for (const auto& qs : it->second)
          if (std::abs(qa.x - qs.x) < 1e-6) {
            x.push_back(qa.x);
            r.push_back(qa.lnG - qs.lnG);
            p.push_back(qa.phase - qs.phase);
            mm = std::max({mm, qa.m, qs.m});
          }
      if (x.size() < 3) {
        for (std::size_t i = 0; i < x.size(); ++i) {
          sum_r += r[i];
          sum_p += p[i];
          ++n;
        }
        continue;
      }
      double mx = 0, mr = 0, mp = 0;
      for (std::size_t i = 0; i < x.size(); ++i) {
        mx += x[i] / x.size();
        mr += r[i] / x.size();
        mp += p[i] / x.size();
        sum_r += r[i];
        sum_p += p[i];
        ++n;
      }
      for (std::size_t i = 0; i < x.size(); ++i) {
        sxxr += (x[i] - mx) * (x[i] - mx);
        sxr += (x[i] - mx) * (r[i] - mr);
        sxp += (x[i] - mx) * (p[i] - mp);
      }
    }
    c.shear_axial_matched = n;
    if (n >= 3 && sxxr > 0) {
      const double s_r = std::sqrt(2.0 / mm) * sG, s_p = std::sqrt(2.0 / mm) * sP / kRadPerDeg;
      c.ratio_slope_per_decade = sxr / sxxr;
      c.phase_diff_slope_deg = sxp / sxxr;
      c.ratio_z = s_r > 0 ? c.ratio_slope_per_decade / (s_r / std::sqrt(sxxr)) : 0.0;
      c.phase_diff_z = s_p > 0 ? c.phase_diff_slope_deg / (s_p / std::sqrt(sxxr)) : 0.0;
      c.ratio_mean = std::exp(sum_r / n);
      c.phase_diff_mean_deg = sum_p / n;
      const double zmean =
          s_p > 0 ? c.phase_diff_mean_deg / (s_p / std::sqrt(static_cast<double>(n))) : 0.0;
      c.shear_axial_vary = std::abs(c.ratio_z) > opt.z_critical ||
                           std::abs(c.phase_diff_z) > opt.z_critical ||
                           std::abs(zmean) > opt.z_critical;
      c.lines.push_back(
          "shear and axial sweeps at " + std::to_string(n) +
          " equal (T, f): |E*|/|G*| = " + format_significant(c.ratio_mean, 3) + ", changing by " +
          format_significant(100 * c.ratio_slope_per_decade, 3) + " % per decade (z " +
          format_significant(c.ratio_z, 3) + "); phase difference " +
          format_significant(c.phase_diff_mean_deg, 3) + " deg, changing " +
          format_significant(c.phase_diff_slope_deg, 3) + " deg per decade (z " +
          format_significant(c.phase_diff_z, 3) +
          "): " + (c.shear_axial_vary ? "one chain cannot carry both" : "one chain carries both"));
    } else {
      c.lines.push_back("shear and axial rows share too few (T, f) points to compare directly");
    }
  }
}

}  // namespace

PhysicalChecks physical_checks(const std::vector<DataPoint>& pts, const NoiseModel& nz, int reps,
                               int flagged, const PhysicalCheckOptions& opt) {
  opt.validate();
  (void)reps;
  PhysicalChecks c;
  c.inertia_flagged_points = flagged;
  const auto sw = sweeps_of(pts);
  check_storage_and_booij_thoone(c, sw, nz, opt, flagged);
  check_van_gurp_palmen(c, sw, nz, opt);
  check_plateau(c, sw, nz, opt);
  check_shear_axial(c, sw, nz, opt);
  return c;
}

}  // namespace vedem::diagnose
