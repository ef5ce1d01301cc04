#include "vedem/scenario/material_at.hpp"

#include <cmath>

#include "vedem/core/error.hpp"

namespace vedem {

MaterialAtTemperature material_at_temperature(const io::MaterialFile& material,
                                              std::optional<double> T_C, const std::string& what) {
  if (!T_C) return MaterialAtTemperature{material.model, std::nullopt, 1.0, 1.0, {}};

  const double T = *T_C;
  const std::string head = what + " = " + format_value(T) + " ";
  if (!std::isfinite(T) || !(T > -kZeroCelsius_K))
    throw Error(head + "must be a finite temperature above absolute zero (-273.15 C)");
  if (!material.shift)
    throw Error(head +
                "cannot be used: the material has no [shift] table, so its model holds only "
                "at the temperature it was fitted at (add [shift] kind = \"none\", Tref_C = <that "
                "temperature>, or a wlf/arrhenius/table shift)");
  const ShiftFunction& shift = *material.shift;
  if (shift.kind() == ShiftFunction::Kind::none && T != shift.Tref_C())
    throw Error(head + "must equal the material's Tref_C = " + format_value(shift.Tref_C()) +
                " (its [shift] kind = \"none\": no time-temperature superposition)");

  double aT = 1.0, bT = 1.0;
  try {
    aT = shift.aT(T);
    if (material.vertical) bT = material.vertical->bT(T);
  } catch (const Error& e) {
    throw Error(head + "is outside the material's shift function: " + e.what());
  }
  if (!(aT > 0.0) || !std::isfinite(aT))
    throw Error(head + "gives a shift factor aT = " + format_value(aT) +
                "; it must be positive and finite");
  if (!(bT > 0.0) || !std::isfinite(bT))
    throw Error(head + "gives a vertical shift factor bT = " + format_value(bT) +
                "; it must be positive and finite");
  GKModel model = material.model.time_scaled(aT);
  if (bT != 1.0) model = model.scaled(bT);
  MaterialAtTemperature out{model, T, aT, bT, {}};
  if (shift.kind() == ShiftFunction::Kind::table && !shift.table_T_C().empty()) {
    const double lo = shift.table_T_C().front(), hi = shift.table_T_C().back();
    if (T < lo || T > hi)
      out.warnings.push_back(head +
                             "lies outside the temperatures of the material's table shift (" +
                             format_value(lo) + " to " + format_value(hi) +
                             " C): log10 aT = " + format_value(std::log10(aT)) +
                             " is extrapolated linearly from the end segment, and the law there is "
                             "a guess");
  }
  return out;
}

}  // namespace vedem
