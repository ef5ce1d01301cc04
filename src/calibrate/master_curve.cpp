#include "vedem/calibrate/master_curve.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "polyfit.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/golden_section.hpp"
#include "vedem/rheology/gk_model.hpp"

namespace vedem::calibrate {

namespace {

struct Curves {
  double T_C;
  detail::Curve logG, phase;
};

struct PairEval {
  double D = std::numeric_limits<double>::infinity();
  double v = 0.0, overlap = 0.0, rms_logG = 0.0, rms_phase = 0.0;
};

constexpr int kQuad = 64;  // midpoint nodes over the overlap

// Mismatch of A moved by s against B. `phase_only`: D is the phase term alone (the vertical-shift
// mode); otherwise both terms with A unshifted vertically. v, the mean log10|G*| offset that a
// vertical shift would remove, is returned either way.
PairEval eval_pair(const Curves& A, const Curves& B, double s, bool phase_only, double sG,
                   double sP) {
  PairEval e;
  const double lo = std::max(A.logG.lo + s, B.logG.lo), hi = std::min(A.logG.hi + s, B.logG.hi);
  if (!(hi > lo)) return e;
  e.overlap = hi - lo;
  double dG[kQuad], dP[kQuad];
  double mean_dG = 0.0;
  for (int k = 0; k < kQuad; ++k) {
    const double x = lo + (k + 0.5) * (hi - lo) / kQuad;
    dG[k] = A.logG(x - s) - B.logG(x);
    dP[k] = A.phase(x - s) - B.phase(x);
    mean_dG += dG[k] / kQuad;
  }
  e.v = -mean_dG;
  const double vG = phase_only ? e.v : 0.0;
  double sg = 0.0, sp = 0.0;
  for (int k = 0; k < kQuad; ++k) {
    sg += (dG[k] + vG) * (dG[k] + vG) / kQuad;
    sp += dP[k] * dP[k] / kQuad;
  }
  e.rms_logG = std::sqrt(sg);
  e.rms_phase = std::sqrt(sp);
  e.D = phase_only ? sp / (sP * sP) : sg / (sG * sG) + sp / (sP * sP);
  return e;
}

// Minimises D over s in [s_lo, s_hi]: a scan with step h, then golden section within one step of
// the best point. *at_limit: the best scan point is the first or last (the optimum is not inside).
double minimise(const Curves& A, const Curves& B, double s_lo, double s_hi, double step,
                bool phase_only, double sG, double sP, bool* at_limit) {
  const int steps = std::max(2, static_cast<int>(std::ceil((s_hi - s_lo) / step)));
  const double h = (s_hi - s_lo) / steps;
  int best_i = 0;
  double best_D = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= steps; ++i) {
    const double D = eval_pair(A, B, s_lo + i * h, phase_only, sG, sP).D;
    if (D < best_D) {
      best_D = D;
      best_i = i;
    }
  }
  *at_limit = best_i == 0 || best_i == steps;
  const double best_s = s_lo + best_i * h;
  auto f = [&](double s) { return eval_pair(A, B, s, phase_only, sG, sP).D; };
  GoldenSectionOptions go;
  go.tolerance = 1e-9;
  go.max_iterations = 60;
  go.choice = GoldenSectionChoice::midpoint;
  const GoldenSectionResult g =
      golden_section_minimise(f, std::max(s_lo, best_s - h), std::min(s_hi, best_s + h), go);
  return g.f <= best_D ? g.x : best_s;
}

}  // namespace

void MasterCurveOptions::validate() const {
  if (Tref_C) require_finite("master curve Tref_C", *Tref_C);
  require_non_negative_finite("master curve sigma_log10G", sigma_log10G);
  require_non_negative_finite("master curve sigma_phase_deg", sigma_phase_deg);
  if (poly_degree < 0 || poly_degree > 6)
    throw Error("master curve poly_degree = " + std::to_string(poly_degree) +
                " must be between 0 (piecewise-linear interpolation) and 6");
  if (!(min_overlap_fraction > 0.0 && min_overlap_fraction <= 1.0))
    throw Error("master curve min_overlap_fraction = " + format_value(min_overlap_fraction) +
                " must be in (0, 1]");
  if (!(scan_step_decades > 0.0 && scan_step_decades <= 0.1))
    throw Error("master curve scan_step_decades = " + format_value(scan_step_decades) +
                " must be in (0, 0.1]");
  if (tref_support_T_C.size() != tref_support_log10_aT.size())
    throw Error("master curve tref_support: " + std::to_string(tref_support_T_C.size()) +
                " temperatures but " + std::to_string(tref_support_log10_aT.size()) +
                " shifts (one shift per temperature)");
  if (tref_support_T_C.size() == 1)
    throw Error("master curve tref_support holds one temperature; it needs two or more (or none)");
  for (std::size_t i = 0; i < tref_support_T_C.size(); ++i) {
    require_finite("master curve tref_support_T_C", tref_support_T_C[i]);
    require_finite("master curve tref_support_log10_aT", tref_support_log10_aT[i]);
    if (i > 0 && !(tref_support_T_C[i] > tref_support_T_C[i - 1]))
      throw Error("master curve tref_support_T_C must be strictly ascending: " +
                  format_value(tref_support_T_C[i]) + " C follows " +
                  format_value(tref_support_T_C[i - 1]) + " C");
  }
}

namespace {

// The Lagrange polynomial through the (up to) four points (x, y) nearest to t, at t.
double lagrange_nearest4(const std::vector<double>& x, const std::vector<double>& y, double t) {
  std::vector<std::size_t> idx(x.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
    return std::abs(x[a] - t) < std::abs(x[b] - t);
  });
  idx.resize(std::min<std::size_t>(idx.size(), 4));
  double v = 0.0;
  for (std::size_t a : idx) {
    double w = 1.0;
    for (std::size_t b : idx)
      if (b != a) w *= (t - x[b]) / (x[a] - x[b]);
    v += w * y[a];
  }
  return v;
}

}  // namespace

MasterCurve build_master_curve(const std::vector<Isotherm>& isotherms_in,
                               const MasterCurveOptions& opt) {
  opt.validate();
  if (isotherms_in.size() < 2) {
    std::string t =
        isotherms_in.empty() ? "none" : "T = " + format_value(isotherms_in[0].T_C) + " C";
    throw Error("time-temperature superposition needs at least 2 temperatures; the data have " +
                std::to_string(isotherms_in.size()) + " (" + t +
                "): fit without shifting (shift none) or add temperatures");
  }
  std::vector<Isotherm> iso = isotherms_in;
  std::sort(iso.begin(), iso.end(),
            [](const Isotherm& a, const Isotherm& b) { return a.T_C < b.T_C; });

  // 1. Isotherm polynomials.
  std::vector<Curves> cv;
  for (std::size_t i = 0; i < iso.size(); ++i) {
    const Isotherm& I = iso[i];
    require_finite("isotherm T_C", I.T_C);
    if (i > 0 && I.T_C == iso[i - 1].T_C)
      throw Error("two isotherms at T = " + format_value(I.T_C) + " C; merge them into one");
    std::vector<double> x, g, p;
    for (const auto& pt : I.points) {
      const std::string at = "isotherm " + format_value(I.T_C) + " C: ";
      require_positive_finite(at + "omega_rad_s", pt.omega_rad_s);
      require_positive_finite(at + "modulus_Pa", pt.modulus_Pa);
      require_finite(at + "phase_deg", pt.phase_deg);
      x.push_back(std::log10(pt.omega_rad_s));
      g.push_back(std::log10(pt.modulus_Pa));
      p.push_back(pt.phase_deg);
    }
    std::vector<double> xs = x;
    std::sort(xs.begin(), xs.end());
    const auto distinct = std::unique(xs.begin(), xs.end()) - xs.begin();
    if (distinct < 3)
      throw Error("isotherm " + format_value(I.T_C) + " C has " + std::to_string(distinct) +
                  " distinct frequencies; shifting needs at least 3");
    cv.push_back(Curves{I.T_C, detail::make_curve(x, g, opt.poly_degree),
                        detail::make_curve(x, p, opt.poly_degree)});
  }

  MasterCurve mc;
  mc.vertical = opt.vertical;
  double sG = opt.sigma_log10G, sP = opt.sigma_phase_deg;
  mc.sigma_estimated = !(sG > 0.0 && sP > 0.0);
  if (mc.sigma_estimated) {
    sG = 1.0 / std::log(10.0);
    sP = kDegPerRad;
  }
  mc.sigma_log10G = sG;
  mc.sigma_phase_deg = sP;

  // 2. Pairwise shifts.
  const std::size_t n = cv.size();
  std::vector<double> step_a(n - 1), step_b(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const Curves& A = cv[k];
    const Curves& B = cv[k + 1];
    const double rA = A.logG.hi - A.logG.lo, rB = B.logG.hi - B.logG.lo;
    const double Lmin = opt.min_overlap_fraction * std::min(rA, rB);
    const double s_lo = B.logG.lo - A.logG.hi + Lmin, s_hi = B.logG.hi - A.logG.lo - Lmin;
    if (!(s_hi >= s_lo))
      throw Error("isotherms " + format_value(A.T_C) + " C and " + format_value(B.T_C) +
                  " C cannot overlap by " + format_value(Lmin) + " decades");
    bool at_limit = false;
    double s = minimise(A, B, s_lo, s_hi, opt.scan_step_decades, opt.vertical, sG, sP, &at_limit);
    std::string note;
    if (opt.vertical && at_limit) {
      // Phase alone does not locate the shift here (its best match is at the edge of the allowed
      // overlap: a phase plateau, or isotherms whose phase curves differ in shape). Shifting along
      // such a curve trades horizontal for vertical shift without limit, so the pair is shifted
      // as without vertical shifts, and v is only the mean |G*| offset left at that position.
      s = minimise(A, B, s_lo, s_hi, opt.scan_step_decades, false, sG, sP, &at_limit);
      note =
          "phase alone does not locate this shift (best phase match at the overlap limit); "
          "shifted by |G*| and phase, vertical factor = mean |G*| offset there";
    }
    if (at_limit && note.empty())
      note = "best match at the overlap limit: the isotherms do not superpose well";
    const PairEval e = eval_pair(A, B, s, opt.vertical, sG, sP);
    step_a[k] = s;
    step_b[k] = opt.vertical ? -e.v : 0.0;  // v = log bT(warm) - log bT(cold)
    PairShift ps;
    ps.T_cold_C = A.T_C;
    ps.T_warm_C = B.T_C;
    ps.log10_aT_step = s;
    ps.log10_bT_step = step_b[k];
    ps.note = note;
    ps.at_overlap_limit = at_limit;
    ps.overlap_decades = e.overlap;
    ps.rms_log10G = e.rms_logG;
    ps.rms_phase_deg = e.rms_phase;
    mc.pairs.push_back(ps);
  }

  // 3. Accumulate from the warmest (0) and refer to Tref.
  mc.T_C.resize(n);
  mc.log10_aT.assign(n, 0.0);
  mc.log10_bT.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) mc.T_C[i] = cv[i].T_C;
  for (std::size_t k = n - 1; k-- > 0;) {
    mc.log10_aT[k] = mc.log10_aT[k + 1] + step_a[k];
    mc.log10_bT[k] = mc.log10_bT[k + 1] + step_b[k];
  }
  mc.Tref_C = opt.Tref_C ? *opt.Tref_C : mc.T_C[(n - 1) / 2];
  // The shift at a Tref between isotherms: the Lagrange polynomial through the (up to) four
  // isotherms nearest to it. Shifts curve with T (WLF), so a straight line between the two
  // neighbours is biased: on a WLF law (C1 10, C2 100 C) with isotherms 12 C apart it put
  // log aT 0.036 decades (9 % in time) off at the midpoint, the cubic 0.001. With a support (a
  // wider set of isotherms), its polynomial, moved onto this curve's shifts by their mean offset.
  double a0 = lagrange_nearest4(mc.T_C, mc.log10_aT, mc.Tref_C);
  const double b0 = lagrange_nearest4(mc.T_C, mc.log10_bT, mc.Tref_C);
  if (!opt.tref_support_T_C.empty()) {
    const auto& sT = opt.tref_support_T_C;
    const auto& sa = opt.tref_support_log10_aT;
    if (mc.Tref_C < sT.front() || mc.Tref_C > sT.back())
      throw Error("master curve Tref_C = " + format_value(mc.Tref_C) +
                  " C lies outside the tref_support temperatures " + format_value(sT.front()) +
                  ".." + format_value(sT.back()) +
                  " C (the support interpolates, never extrapolates)");
    double offset = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      offset += mc.log10_aT[i] - lagrange_nearest4(sT, sa, mc.T_C[i]);
    offset /= static_cast<double>(n);
    a0 = lagrange_nearest4(sT, sa, mc.Tref_C) + offset;
  }
  for (std::size_t i = 0; i < n; ++i) {
    mc.log10_aT[i] -= a0;
    mc.log10_bT[i] -= b0;
    if (mc.T_C[i] == mc.Tref_C) mc.log10_aT[i] = mc.log10_bT[i] = 0.0;  // exact at Tref
  }

  std::ostringstream m;
  m << "pairwise overlap of adjacent isotherms ("
    << (opt.poly_degree == 0 ? std::string("piecewise-linear interpolation")
                             : "degree-" + std::to_string(opt.poly_degree) + " polynomials")
    << " of log10|G*| and phase per isotherm, mean squared distance over the overlap, "
    << (mc.sigma_estimated
            ? "complex-log metric: ln|G*| and phase in rad"
            : "scales sG = " + format_value(sG) + " log10 Pa, sP = " + format_value(sP) + " deg")
    << ", minimum overlap " << format_value(opt.min_overlap_fraction) << " of the shorter isotherm"
    << (opt.vertical ? "; vertical shifts: s from the phase, v from |G*|"
                     : "; horizontal shifts only")
    << ")";
  mc.method = m.str();
  return mc;
}

}  // namespace vedem::calibrate
