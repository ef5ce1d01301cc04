#include "vedem/calibrate/shift_fit.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "vedem/core/error.hpp"
#include "vedem/core/golden_section.hpp"

namespace vedem::calibrate {

namespace {

void check(const std::vector<double>& T, const std::vector<double>& y, const char* what) {
  if (T.size() != y.size())
    throw Error(std::string(what) + " fit: " + std::to_string(T.size()) + " temperatures but " +
                std::to_string(y.size()) + " shifts");
  if (T.size() < 2)
    throw Error(std::string(what) + " fit: needs at least 2 temperatures, has " +
                std::to_string(T.size()));
  for (std::size_t i = 0; i < T.size(); ++i) {
    require_finite(std::string(what) + " fit T_C[" + std::to_string(i) + "]", T[i]);
    require_finite(std::string(what) + " fit log10_aT[" + std::to_string(i) + "]", y[i]);
  }
}

void finish(ShiftFit& f, const std::vector<double>& T, const std::vector<double>& y) {
  f.T_C = T;
  f.log10_aT_free = y;
  double ss = 0.0;
  for (std::size_t i = 0; i < T.size(); ++i) {
    const double v = f.function.log10_aT(T[i]);
    f.log10_aT_fit.push_back(v);
    f.residual.push_back(v - y[i]);
    ss += (v - y[i]) * (v - y[i]);
    f.max_abs_residual = std::max(f.max_abs_residual, std::abs(v - y[i]));
  }
  f.rms_residual = std::sqrt(ss / static_cast<double>(T.size()));
}

}  // namespace

std::string ShiftFit::text() const {
  char buf[240];
  if (function.kind() == ShiftFunction::Kind::wlf)
    std::snprintf(buf, sizeof buf,
                  "WLF C1 = %.4g, C2 = %.4g C (Tref %.4g C): rms residual %.3g decades (max %.3g)",
                  function.C1(), function.C2_C(), function.Tref_C(), rms_residual,
                  max_abs_residual);
  else if (function.kind() == ShiftFunction::Kind::arrhenius)
    std::snprintf(buf, sizeof buf,
                  "Arrhenius Ea = %.4g kJ/mol (Tref %.4g C): rms residual %.3g decades (max %.3g)",
                  function.Ea_J_mol() / 1e3, function.Tref_C(), rms_residual, max_abs_residual);
  else
    std::snprintf(buf, sizeof buf, "%s shift", function.kind_name().c_str());
  return buf;
}

ShiftFit fit_wlf(const std::vector<double>& T, const std::vector<double>& y, double Tref) {
  check(T, y, "WLF");
  require_finite("WLF fit Tref_C", Tref);
  double dmin = std::numeric_limits<double>::infinity();
  for (double t : T) dmin = std::min(dmin, t - Tref);
  const double c2min = std::max(0.0, -dmin);  // C2 > 0 and C2 + T - Tref > 0 at every T

  // For a given C2 the best C1 is linear least squares; returns the residual sum of squares.
  auto sse = [&](double C2, double* C1out) {
    double sgy = 0.0, sgg = 0.0;
    for (std::size_t i = 0; i < T.size(); ++i) {
      const double d = T[i] - Tref, g = -d / (C2 + d);
      sgy += g * y[i];
      sgg += g * g;
    }
    const double C1 = sgg > 0 ? sgy / sgg : 0.0;
    double s = 0.0;
    for (std::size_t i = 0; i < T.size(); ++i) {
      const double d = T[i] - Tref, r = y[i] + C1 * d / (C2 + d);
      s += r * r;
    }
    if (C1out) *C1out = C1;
    return s;
  };
  // C2 - c2min from 1e-3 to 1e5 C in ln space.
  const double ua = std::log(1e-3), ub = std::log(1e5);
  const int steps = 400;
  double best_u = ua, best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= steps; ++i) {
    const double u = ua + (ub - ua) * i / steps;
    const double s = sse(c2min + std::exp(u), nullptr);
    if (s < best) {
      best = s;
      best_u = u;
    }
  }
  const double h = (ub - ua) / steps;
  GoldenSectionOptions go;
  go.tolerance = 0.0;  // no width test: all 80 iterations
  go.max_iterations = 80;
  go.choice = GoldenSectionChoice::midpoint;
  const GoldenSectionResult g =
      golden_section_minimise([&](double u) { return sse(c2min + std::exp(u), nullptr); },
                              std::max(ua, best_u - h), std::min(ub, best_u + h), go);
  const double u = g.f > best ? best_u : g.x;
  const double C2 = c2min + std::exp(u);
  double C1 = 0.0;
  sse(C2, &C1);
  if (!(C1 > 0.0))
    throw Error("WLF fit: the free shifts do not fall with temperature (best C1 = " +
                format_value(C1) + "); no WLF function with positive constants fits them");
  ShiftFit f;
  f.function = ShiftFunction::wlf(Tref, C1, C2);
  finish(f, T, y);
  return f;
}

ShiftFit fit_arrhenius(const std::vector<double>& T, const std::vector<double>& y, double Tref) {
  check(T, y, "Arrhenius");
  require_finite("Arrhenius fit Tref_C", Tref);
  double sgy = 0.0, sgg = 0.0;
  const double TrK = Tref + kZeroCelsius_K;
  for (std::size_t i = 0; i < T.size(); ++i) {
    const double TK = T[i] + kZeroCelsius_K;
    if (!(TK > 0))
      throw Error("Arrhenius fit: T_C[" + std::to_string(i) + "] = " + format_value(T[i]) +
                  " is below absolute zero");
    const double g = (1.0 / TK - 1.0 / TrK) / (kGasConstant_J_molK * std::log(10.0));
    sgy += g * y[i];
    sgg += g * g;
  }
  const double Ea = sgg > 0 ? sgy / sgg : 0.0;
  if (!(Ea > 0.0))
    throw Error("Arrhenius fit: the free shifts do not fall with temperature (best Ea = " +
                format_value(Ea) + " J/mol); no positive activation energy fits them");
  ShiftFit f;
  f.function = ShiftFunction::arrhenius(Tref, Ea);
  finish(f, T, y);
  return f;
}

}  // namespace vedem::calibrate
