#include "vedem/rheology/shift.hpp"

#include <cmath>

#include "vedem/core/error.hpp"

namespace vedem {

namespace {
const double kLn10 = std::log(10.0);
}

ShiftFunction ShiftFunction::none(double Tref_C) {
  require_finite("Tref_C", Tref_C);
  ShiftFunction s;
  s.kind_ = Kind::none;
  s.Tref_C_ = Tref_C;
  return s;
}

ShiftFunction ShiftFunction::wlf(double Tref_C, double C1, double C2_C) {
  require_finite("Tref_C", Tref_C);
  require_positive_finite("C1", C1);
  require_positive_finite("C2", C2_C);
  ShiftFunction s;
  s.kind_ = Kind::wlf;
  s.Tref_C_ = Tref_C;
  s.p1_ = C1;
  s.p2_ = C2_C;
  return s;
}

ShiftFunction ShiftFunction::arrhenius(double Tref_C, double Ea_J_mol) {
  require_finite("Tref_C", Tref_C);
  if (Tref_C <= -kZeroCelsius_K)
    throw Error("Tref_C = " + format_value(Tref_C) + " must be above absolute zero");
  require_positive_finite("Ea_J_mol", Ea_J_mol);
  ShiftFunction s;
  s.kind_ = Kind::arrhenius;
  s.Tref_C_ = Tref_C;
  s.p1_ = Ea_J_mol;
  return s;
}

ShiftFunction ShiftFunction::table(std::vector<double> T_C, std::vector<double> log10_aT) {
  if (T_C.size() != log10_aT.size())
    throw Error("shift table: T_C has " + std::to_string(T_C.size()) +
                " entries but log10_aT has " + std::to_string(log10_aT.size()) +
                "; they must match");
  if (T_C.size() < 2)
    throw Error("shift table: needs at least 2 temperatures, has " + std::to_string(T_C.size()));
  for (std::size_t i = 0; i < T_C.size(); ++i) {
    require_finite("shift table T_C[" + std::to_string(i) + "]", T_C[i]);
    require_finite("shift table log10_aT[" + std::to_string(i) + "]", log10_aT[i]);
    if (i > 0 && !(T_C[i] > T_C[i - 1]))
      throw Error("shift table: T_C[" + std::to_string(i) + "] = " + format_value(T_C[i]) +
                  " must be greater than T_C[" + std::to_string(i - 1) +
                  "] = " + format_value(T_C[i - 1]));
    if (i > 0 && !(log10_aT[i] < log10_aT[i - 1]))
      throw Error("shift table: log10_aT[" + std::to_string(i) +
                  "] = " + format_value(log10_aT[i]) + " must be less than log10_aT[" +
                  std::to_string(i - 1) + "] = " + format_value(log10_aT[i - 1]) +
                  " (aT falls as temperature rises)");
  }
  ShiftFunction s;
  s.kind_ = Kind::table;
  s.T_ = std::move(T_C);
  s.logaT_ = std::move(log10_aT);
  s.Tref_C_ = 0.0;
  s.Tref_C_ = s.temperature_C(0.0);
  return s;
}

std::string ShiftFunction::kind_name() const {
  switch (kind_) {
    case Kind::none:
      return "none";
    case Kind::wlf:
      return "wlf";
    case Kind::arrhenius:
      return "arrhenius";
    case Kind::table:
      return "table";
  }
  return "none";
}

double ShiftFunction::log10_aT(double T) const {
  require_finite("temperature T_C", T);
  switch (kind_) {
    case Kind::none:
      if (std::abs(T - Tref_C_) > 1e-9)
        throw Error("temperature " + format_value(T) +
                    " C asked of a material with no shift function "
                    "(it holds at Tref = " +
                    format_value(Tref_C_) + " C only)");
      return 0.0;
    case Kind::wlf: {
      const double d = T - Tref_C_;
      if (!(p2_ + d > 0.0))
        throw Error("WLF: T = " + format_value(T) +
                    " C must be above Tref - C2 = " + format_value(Tref_C_ - p2_) + " C");
      return -p1_ * d / (p2_ + d);
    }
    case Kind::arrhenius: {
      const double TK = T + kZeroCelsius_K, TrK = Tref_C_ + kZeroCelsius_K;
      if (!(TK > 0.0))
        throw Error("Arrhenius: T = " + format_value(T) + " C must be above absolute zero");
      return p1_ / (kGasConstant_J_molK * kLn10) * (1.0 / TK - 1.0 / TrK);
    }
    case Kind::table: {
      std::size_t k = 0;
      while (k + 2 < T_.size() && T > T_[k + 1]) ++k;
      const double w = (T - T_[k]) / (T_[k + 1] - T_[k]);
      return logaT_[k] + w * (logaT_[k + 1] - logaT_[k]);
    }
  }
  return 0.0;
}

double ShiftFunction::aT(double T) const { return std::pow(10.0, log10_aT(T)); }

double ShiftFunction::temperature_C(double y) const {
  require_finite("log10_aT", y);
  switch (kind_) {
    case Kind::none:
      if (y != 0.0)
        throw Error("log10_aT = " + format_value(y) +
                    " asked of a material with no shift function");
      return Tref_C_;
    case Kind::wlf:
      // y (C2 + d) = -C1 d  =>  d = -y C2 / (y + C1); y > -C1 (the asymptote as T -> inf).
      if (!(y + p1_ > 0.0))
        throw Error("WLF inverse: log10_aT = " + format_value(y) +
                    " must be greater than -C1 = " + format_value(-p1_));
      return Tref_C_ - y * p2_ / (y + p1_);
    case Kind::arrhenius: {
      const double inv = 1.0 / (Tref_C_ + kZeroCelsius_K) + y * kGasConstant_J_molK * kLn10 / p1_;
      if (!(inv > 0.0))
        throw Error("Arrhenius inverse: log10_aT = " + format_value(y) + " has no temperature");
      return 1.0 / inv - kZeroCelsius_K;
    }
    case Kind::table: {
      // log10_aT decreases: find the segment holding y, extrapolate linearly beyond the ends.
      std::size_t k = 0;
      while (k + 2 < T_.size() && y < logaT_[k + 1]) ++k;
      const double w = (y - logaT_[k]) / (logaT_[k + 1] - logaT_[k]);
      return T_[k] + w * (T_[k + 1] - T_[k]);
    }
  }
  return Tref_C_;
}

}  // namespace vedem
