#include "vedem/calibrate/dataset.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/io/csv.hpp"
#include "vedem/rheology/gk_model.hpp"
#include "vedem/rheology/shift.hpp"

namespace vedem::calibrate {

const char* modulus_kind_name(ModulusKind k) { return k == ModulusKind::shear ? "shear" : "axial"; }

double Measurement::freq_Hz() const { return omega_rad_s / (2.0 * kPi); }

namespace {

struct Columns {
  std::optional<std::size_t> T, f, w, G, E, phase, material, rep, Gp, Gpp, strain, stress, torque;
};

const std::set<std::string> kKnown{
    "T_C", "freq_Hz",    "omega_rad_s", "Gstar_Pa",   "Estar_Pa", "phase_deg", "material",
    "rep", "strain_pct", "stress_Pa",   "torque_mNm", "Gp_Pa",    "Gpp_Pa"};

}  // namespace

namespace {

// A plausibility check: phases in degrees of an asphalt binder or mixture lie between a few
// degrees (glassy, mixtures) and 90; when every phase of a material and modulus kind is at most
// pi/2 = 1.5708, the column was almost surely written in radians (phase_deg is in degrees).
// Three points at least, so that a file of one or two odd rows is not flagged.
void warn_if_radians(Dataset& ds) {
  constexpr double kHalfPi = 1.5707963267948966;
  std::map<std::pair<std::string, int>, std::pair<double, int>> range;  // max phase, count
  for (const Measurement& m : ds.points) {
    auto& r = range[{m.material, static_cast<int>(m.kind)}];
    r.first = std::max(r.first, m.phase_deg);
    ++r.second;
  }
  for (const auto& [key, r] : range)
    if (r.second >= 3 && r.first <= kHalfPi)
      ds.warnings.push_back(
          ds.source + ": every phase_deg of " +
          (key.first.empty() ? std::string("the data") : "material '" + key.first + "'") + " (" +
          modulus_kind_name(static_cast<ModulusKind>(key.second)) + ", " +
          std::to_string(r.second) + " points) is at most " + format_value(r.first) +
          " <= pi/2: the phases look like radians, but phase_deg is in degrees");
}

}  // namespace

Dataset parse_dataset(std::string_view text, const std::string& source) {
  const io::CsvTable t = io::parse_csv(text, source);
  Dataset ds;
  ds.source = source;
  const std::string hdr = source + ":" + std::to_string(t.header_line) + ": ";

  Columns c;
  c.T = t.column("T_C");
  c.f = t.column("freq_Hz");
  c.w = t.column("omega_rad_s");
  c.G = t.column("Gstar_Pa");
  c.E = t.column("Estar_Pa");
  c.phase = t.column("phase_deg");
  c.material = t.column("material");
  c.rep = t.column("rep");
  c.Gp = t.column("Gp_Pa");
  c.Gpp = t.column("Gpp_Pa");
  c.strain = t.column("strain_pct");
  c.stress = t.column("stress_Pa");
  c.torque = t.column("torque_mNm");
  if (!c.T) throw Error(hdr + "missing column T_C (test temperature, C)");
  if (!c.f && !c.w) throw Error(hdr + "missing column freq_Hz or omega_rad_s (one is required)");
  if (!c.G && !c.E) throw Error(hdr + "missing column Gstar_Pa (shear) or Estar_Pa (axial)");
  if (!c.phase) throw Error(hdr + "missing column phase_deg");
  for (const auto& h : t.header)
    if (!kKnown.count(h))
      ds.warnings.push_back(hdr + "column '" + h + "' is not part of the data contract; ignored");

  // (material, rep, kind, T, omega) -> line of first occurrence
  std::map<std::tuple<std::string, int, int, double, double>, std::size_t> seen;

  for (const io::CsvRow& row : t.rows) {
    auto at = [&](std::size_t col) {
      return source + ":" + std::to_string(row.line) + ", column " + std::to_string(col + 1) +
             " (" + t.header[col] + "): ";
    };
    auto number = [&](std::optional<std::size_t> col, bool required) -> std::optional<double> {
      if (!col) return std::nullopt;
      const std::string& f = row.fields[*col];
      if (f.empty()) {
        if (required) throw Error(at(*col) + "empty; a value is required");
        return std::nullopt;
      }
      const auto v = io::parse_finite_double(f);
      if (!v) throw Error(at(*col) + "'" + f + "' is not a finite number");
      return v;
    };

    Measurement m;
    m.line = row.line;
    if (c.material) {
      m.material = row.fields[*c.material];
      if (m.material.empty()) throw Error(at(*c.material) + "empty; a material name is required");
    }
    if (c.rep) {
      const auto r = number(c.rep, true);
      if (*r < 1 || *r != std::floor(*r) || *r > 1e9)
        throw Error(at(*c.rep) + "rep = " + format_value(*r) + " must be a positive integer");
      m.rep = static_cast<int>(*r);
    }
    m.T_C = *number(c.T, true);
    if (m.T_C <= -kZeroCelsius_K)
      throw Error(at(*c.T) + "T_C = " + format_value(m.T_C) + " must be above absolute zero");

    const auto f = number(c.f, false), w = number(c.w, false);
    if (!f && !w)
      throw Error(source + ":" + std::to_string(row.line) +
                  ": needs freq_Hz or omega_rad_s; both are empty");
    if (f && !(*f > 0))
      throw Error(at(*c.f) + "freq_Hz = " + format_value(*f) + " must be positive");
    if (w && !(*w > 0))
      throw Error(at(*c.w) + "omega_rad_s = " + format_value(*w) + " must be positive");
    if (f && w && std::abs(2.0 * kPi * *f / *w - 1.0) > 0.01)
      throw Error(at(*c.w) + "omega_rad_s = " + format_value(*w) + " must equal 2 pi freq_Hz = " +
                  format_value(2.0 * kPi * *f) + " within 1 % (the file gives both)");
    m.omega_rad_s = w ? *w : 2.0 * kPi * *f;

    const auto G = number(c.G, false), E = number(c.E, false);
    if (G && E)
      throw Error(source + ":" + std::to_string(row.line) +
                  ": fills both Gstar_Pa and Estar_Pa; a row is shear or axial, not both");
    if (!G && !E)
      throw Error(source + ":" + std::to_string(row.line) +
                  ": needs Gstar_Pa (shear) or Estar_Pa "
                  "(axial); both are empty");
    m.kind = G ? ModulusKind::shear : ModulusKind::axial;
    m.modulus_Pa = G ? *G : *E;
    if (!(m.modulus_Pa > 0))
      throw Error(at(G ? *c.G : *c.E) + (G ? "Gstar_Pa = " : "Estar_Pa = ") +
                  format_value(m.modulus_Pa) + " must be positive (a modulus magnitude)");

    m.phase_deg = *number(c.phase, true);
    if (!(m.phase_deg > 0.0) || m.phase_deg > 180.0)
      throw Error(at(*c.phase) + "phase_deg = " + format_value(m.phase_deg) +
                  " must be in (0, 90] (or up to 180 for an inertia-affected point)");
    if (m.phase_deg > 90.0) {
      m.inertia_affected = true;
      ds.warnings.push_back(source + ":" + std::to_string(row.line) +
                            ": phase_deg = " + format_value(m.phase_deg) +
                            " exceeds 90: instrument inertia dominates this point; it is kept, "
                            "flagged inertia_affected and left out of fits");
    }

    m.Gp_Pa = number(c.Gp, false);
    m.Gpp_Pa = number(c.Gpp, false);
    m.strain_pct = number(c.strain, false);
    m.stress_Pa = number(c.stress, false);
    m.torque_mNm = number(c.torque, false);
    auto non_negative = [&](std::optional<std::size_t> col, const std::optional<double>& v) {
      if (v && *v < 0)
        throw Error(at(*col) + t.header[*col] + " = " + format_value(*v) + " must be non-negative");
    };
    non_negative(c.strain, m.strain_pct);
    non_negative(c.stress, m.stress_Pa);
    non_negative(c.torque, m.torque_mNm);

    const auto key =
        std::make_tuple(m.material, m.rep, static_cast<int>(m.kind), m.T_C, m.omega_rad_s);
    const auto [it, fresh] = seen.emplace(key, row.line);
    if (!fresh)
      throw Error(source + ":" + std::to_string(row.line) + ": duplicates line " +
                  std::to_string(it->second) + " (material '" + m.material + "', rep " +
                  std::to_string(m.rep) + ", T_C " + format_value(m.T_C) + ", omega " +
                  format_value(m.omega_rad_s) + " rad/s); give replicates distinct rep numbers");
    ds.points.push_back(std::move(m));
  }
  if (ds.points.empty()) throw Error(source + ": the file has a header but no data rows");
  warn_if_radians(ds);
  return ds;
}

Dataset read_dataset(const std::string& path) {
  return parse_dataset(io::read_text_file(path), path);
}

std::vector<std::string> Dataset::materials() const {
  std::vector<std::string> out;
  for (const auto& p : points)
    if (std::find(out.begin(), out.end(), p.material) == out.end()) out.push_back(p.material);
  return out;
}

std::vector<int> Dataset::replicates(const std::string& material) const {
  std::set<int> r;
  for (const auto& p : points)
    if (p.material == material) r.insert(p.rep);
  return {r.begin(), r.end()};
}

std::vector<double> Dataset::temperatures() const {
  std::set<double> t;
  for (const auto& p : points) t.insert(p.T_C);
  return {t.begin(), t.end()};
}

Dataset Dataset::select(const std::string& material, const std::vector<int>& reps) const {
  const auto mats = materials();
  std::string list;
  for (const auto& m : mats) list += (list.empty() ? "'" : ", '") + m + "'";
  std::string mat = material;
  if (mat.empty()) {
    if (mats.size() != 1)
      throw Error(source + ": holds " + std::to_string(mats.size()) + " materials (" + list +
                  "); name one");
    mat = mats.front();
  } else if (std::find(mats.begin(), mats.end(), mat) == mats.end()) {
    throw Error(source + ": no material '" + mat + "' (present: " + list + ")");
  }
  const auto have = replicates(mat);
  for (int r : reps)
    if (std::find(have.begin(), have.end(), r) == have.end()) {
      std::string hl;
      for (int h : have) hl += (hl.empty() ? "" : ", ") + std::to_string(h);
      throw Error(source + ": material '" + mat + "' has no replicate " + std::to_string(r) +
                  " (present: " + hl + ")");
    }
  Dataset out;
  out.source = source;
  out.warnings = warnings;
  for (const auto& p : points)
    if (p.material == mat &&
        (reps.empty() || std::find(reps.begin(), reps.end(), p.rep) != reps.end()))
      out.points.push_back(p);
  return out;
}

}  // namespace vedem::calibrate
