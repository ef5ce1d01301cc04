// vedem::io::VerticalShift: per-temperature vertical shift factors bT of time-temperature
// superposition, as fitted with the master curve and stored in the material file
// ([shift.vertical]).
//   G*(T, w) = bT(T) * G*_ref(aT(T) w)        (bT dimensionless, bT(Tref) = 1 when fitted by vedem)
// log10 bT is piecewise linear in T between the tabulated temperatures [C] and held at the end
// values outside them (extrapolating a vertical shift has no physical basis).
#pragma once

#include <vector>

namespace vedem::io {

struct VerticalShift {
  std::vector<double> T_C;       // strictly increasing, at least one entry
  std::vector<double> log10_bT;  // same length, finite

  // Throws vedem::Error (naming `what`, the index, the value and the rule) when malformed.
  void validate(const char* what = "vertical shift") const;
  double log10_bT_at(double T_C) const;
  double bT(double T_C) const;
};

}  // namespace vedem::io
