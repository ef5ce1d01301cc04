// vedem::calibrate::Dataset: measured oscillatory data (frequency sweeps at several temperatures)
// read from the CSV contract of docs/DESIGN.md section 4.
//   required columns: T_C [C]; freq_Hz [Hz] or omega_rad_s [rad/s] (w = 2 pi f); Gstar_Pa (shear)
//   and/or Estar_Pa (axial) [Pa], exactly one filled per row; phase_deg [deg]
//   optional: material, rep (replicate, positive integer, default 1), strain_pct, stress_Pa,
//   torque_mNm, Gp_Pa, Gpp_Pa; any column order; lines starting with '#' are comments.
// Checks (errors name file, line and column): missing column, non-numeric or non-finite value,
// modulus <= 0, phase outside (0, 180], duplicated rows (same material, rep, modulus kind, T and
// frequency). A phase in (90, 180] is physically impossible for a passive material at rest and
// means the instrument's inertia dominated: the row is kept, flagged `inertia_affected` and
// warned about; fits leave such points out.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vedem::calibrate {

enum class ModulusKind { shear, axial };
const char* modulus_kind_name(ModulusKind k);  // "shear" | "axial"

struct Measurement {
  std::string material;  // "" when the file has no material column
  int rep = 1;
  double T_C = 0.0;
  double omega_rad_s = 0.0;
  ModulusKind kind = ModulusKind::shear;
  double modulus_Pa = 0.0;  // |G*| or |E*|
  double phase_deg = 0.0;
  std::optional<double> Gp_Pa, Gpp_Pa, strain_pct, stress_Pa, torque_mNm;
  bool inertia_affected = false;  // phase > 90 deg
  std::size_t line = 0;           // line in the source file

  double freq_Hz() const;
};

struct Dataset {
  std::string source;  // the file the data came from
  std::vector<Measurement> points;
  std::vector<std::string> warnings;

  std::vector<std::string> materials() const;                      // in order of appearance
  std::vector<int> replicates(const std::string& material) const;  // sorted
  std::vector<double> temperatures() const;                        // sorted, distinct
  // The points of one material (every one when `material` is empty and the file has a single
  // material) and, when `reps` is not empty, of those replicates only. Throws vedem::Error when
  // the material or a replicate is absent, naming what is present.
  Dataset select(const std::string& material, const std::vector<int>& reps = {}) const;
};

Dataset parse_dataset(std::string_view text, const std::string& source);
Dataset read_dataset(const std::string& path);

}  // namespace vedem::calibrate
