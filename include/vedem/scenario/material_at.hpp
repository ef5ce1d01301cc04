// vedem::material_at_temperature: the macroscopic law of a material file at a test temperature,
// by time-temperature superposition:
//   G*_T(w) = bT(T) G*_ref(aT(T) w)      (aT from [shift], bT from [shift.vertical], both 1 at
//   Tref)
// i.e. every dashpot times aT, then every spring and dashpot times bT (GKModel::time_scaled,
// GKModel::scaled). Units: T in degrees C, aT and bT dimensionless.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "vedem/io/material_file.hpp"
#include "vedem/rheology/gk_model.hpp"

namespace vedem {

struct MaterialAtTemperature {
  GKModel model;              // the law at T
  std::optional<double> T_C;  // the temperature (nullopt: the file's model as it stands)
  double aT = 1.0, bT = 1.0;
  // Plausibility warnings (the caller prints them on stderr and lists them in its JSON
  // "warnings"): a temperature outside the temperatures a table shift was fitted at is an
  // extrapolation of log10 aT by its end segments.
  std::vector<std::string> warnings;
};

// T_C = nullopt: the model as written (at the shift's Tref when there is one).
// A temperature without a [shift] table, a temperature other than Tref with kind = "none", or one
// outside the shift function's domain throws vedem::Error naming `what` (e.g. "--temp" or
// "[test] temp_C"), the temperature and the rule.
MaterialAtTemperature material_at_temperature(const io::MaterialFile& material,
                                              std::optional<double> T_C, const std::string& what);

}  // namespace vedem
