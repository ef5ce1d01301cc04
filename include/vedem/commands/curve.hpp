// vedem::run_curve: what `vedem curve --material M.toml --freq-hz SPEC --out F.csv` does: the
// macroscopic law of a material file (at --temp by its shift functions, else as written) evaluated
// at a list of frequencies, written atomically as CSV.
// Columns (SI): freq_Hz, omega_rad_s = 2 pi f, Gstar_Pa = |G*|, phase_deg = atan2(G'', G'),
// Gp_Pa = G' = Re G*, Gpp_Pa = G'' = Im G*, Jp_1_Pa = J' = Re J*, Jpp_1_Pa = J'' = -Im J*
// (J* = 1/G* = J' - i J'', so J'' >= 0), every number with 17 significant digits.
// The frequency lists: parse_frequency_spec (run/frequency_list.hpp), log_spaced
// (core/log_spaced.hpp).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "vedem/rheology/gk_model.hpp"
#include "vedem/run/frequency_list.hpp"
#include "vedem/scenario/material_at.hpp"

namespace vedem {

struct CurveOptions {
  std::string material;          // --material: material file (TOML)
  std::string freq_hz;           // --freq-hz: "0.1,1,10" or "LO:HI:N" (run/frequency_list.hpp)
  std::optional<double> temp_C;  // --temp [C]; nullopt: the material's model as written
  std::string out;               // --out: the CSV file
  // Throws vedem::Error (run/option_error.hpp form) for an empty material or out, a temperature
  // that is not finite, or a frequency list that does not parse.
  void validate() const;
};

struct CurveRun {
  std::vector<double> freq_Hz;  // the frequencies written
  MaterialAtTemperature law;    // the law at the temperature
  std::string line;             // the one-line report
};

// Validates, evaluates and writes options.out.
CurveRun run_curve(const CurveOptions& options);

inline constexpr const char* kCurveHeader =
    "freq_Hz,omega_rad_s,Gstar_Pa,phase_deg,Gp_Pa,Gpp_Pa,Jp_1_Pa,Jpp_1_Pa";

// The CSV text (header line, one row per frequency).
std::string curve_csv(const GKModel& model, const std::vector<double>& freq_Hz);

}  // namespace vedem
