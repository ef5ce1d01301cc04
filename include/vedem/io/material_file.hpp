// vedem::io material file: the TOML file that `vedem fit` writes and every other command reads
// (docs/DESIGN.md section 4). SI units throughout: Pa, Pa s, degrees Celsius, J/mol.
//   [model]       kind = "gk" | "burgers" | "maxwell" | "kelvin" | "solid_gk"; Em_Pa, Cm_Pa_s,
//                 kelvin = [ { E_Pa, C_Pa_s }, ... ]       J*(w) = 1/Em + 1/(i w Cm) + sum 1/(Ei +
//                 i w Ci)
//   [shift]       optional; kind = "wlf" (Tref_C, C1, C2) | "arrhenius" (Tref_C, Ea_J_mol) |
//                 "table" (T_C = [...], log10_aT = [...], optional Tref_C checked against the
//                 table) | "none" (Tref_C): horizontal shift, w_reduced = aT(T) w
//   [shift.vertical]  optional; T_C = [...], log10_bT = [...]: G*(T, w) = bT(T) G*_ref(aT w)
//   [dem]         optional; delta (contact = macro * A/L * delta), alpha (tangential / normal)
//   [provenance]  optional; where the parameters came from: strings source_file, material,
//                 modulus ("shear" | "axial"), model, shift, objective, replicates, created_by,
//                 note; numbers err_Gstar_pct, err_phase_pct, err_phase_deg (seed 002 error
//                 definitions)
// Reading rejects unknown keys and checks every value: messages read
// "<file>:<line>: [table] key = value must be <rule>".
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "vedem/io/vertical_shift.hpp"
#include "vedem/rheology/gk_model.hpp"
#include "vedem/rheology/shift.hpp"

namespace vedem::io {

struct DemFactors {
  std::optional<double> delta;  // > 0
  std::optional<double> alpha;  // > 0
};

struct Provenance {
  // Empty strings and empty optionals are absent from the file.
  std::string source_file, material, modulus, model, shift, objective, replicates, created_by, note;
  std::optional<double> err_Gstar_pct, err_phase_pct, err_phase_deg;  // >= 0
};

struct MaterialFile {
  GKModel model;
  std::optional<ShiftFunction> shift;
  std::optional<VerticalShift> vertical;  // needs `shift`
  std::optional<DemFactors> dem;
  std::optional<Provenance> provenance;
};

// `source` names the text in error messages (normally the file path).
MaterialFile parse_material_toml(std::string_view text, const std::string& source);
MaterialFile read_material_file(const std::string& path);

// The TOML text (numbers in shortest round-trip form, so reading it back gives the same doubles).
// Throws vedem::Error for a vertical shift without a shift function or a malformed one.
std::string material_toml(const MaterialFile& material);
// material_toml() written with write_file_atomic().
void write_material_file(const std::string& path, const MaterialFile& material);

}  // namespace vedem::io
