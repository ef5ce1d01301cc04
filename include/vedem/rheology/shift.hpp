// vedem::ShiftFunction: horizontal shift factors aT for time-temperature superposition.
// The reduced angular frequency is w_r = aT(T) w; aT(Tref) = 1 and aT > 1 below Tref.
//   WLF        log10 aT = -C1 (T - Tref) / (C2 + T - Tref)          (T in C; needs C2 + T - Tref >
//   0) Arrhenius  log10 aT = Ea / (R ln 10) (1/T - 1/Tref)              (T in K inside, Ea in
//   J/mol) table      log10 aT piecewise linear in T (free shifts), linear beyond the ends
// Each has an exact inverse temperature_C(log10_aT).
#pragma once

#include <string>
#include <vector>

namespace vedem {

class ShiftFunction {
 public:
  enum class Kind { none, wlf, arrhenius, table };

  static ShiftFunction none(double Tref_C);
  static ShiftFunction wlf(double Tref_C, double C1, double C2_C);
  static ShiftFunction arrhenius(double Tref_C, double Ea_J_mol);
  // T_C strictly increasing, log10_aT strictly decreasing, at least 2 points; Tref is where the
  // interpolant crosses 0.
  static ShiftFunction table(std::vector<double> T_C, std::vector<double> log10_aT);

  Kind kind() const { return kind_; }
  std::string kind_name() const;  // "none" | "wlf" | "arrhenius" | "table"
  double Tref_C() const { return Tref_C_; }
  double C1() const { return p1_; }
  double C2_C() const { return p2_; }
  double Ea_J_mol() const { return p1_; }
  const std::vector<double>& table_T_C() const { return T_; }
  const std::vector<double>& table_log10_aT() const { return logaT_; }

  // Throws vedem::Error outside the function's domain (WLF below its asymptote, none off Tref).
  double log10_aT(double T_C) const;
  double aT(double T_C) const;
  double temperature_C(double log10_aT) const;

 private:
  Kind kind_ = Kind::none;
  double Tref_C_ = 0.0;
  double p1_ = 0.0, p2_ = 0.0;
  std::vector<double> T_, logaT_;
};

constexpr double kGasConstant_J_molK = 8.314462618;
constexpr double kZeroCelsius_K = 273.15;

}  // namespace vedem
