#include "vedem/calibrate/ampt_summary.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <tuple>

#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/io/csv.hpp"
#include "vedem/rheology/shift.hpp"

namespace vedem::calibrate {

namespace {

struct Line {
  std::size_t number = 0;
  std::vector<std::string> fields;  // trimmed, trailing empty ones dropped
};

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// One line's fields (double quotes with "" inside); throws for an unterminated quote.
std::vector<std::string> split_fields(std::string_view line, const std::string& at) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false, was_quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cur += c;
      }
    } else if (c == '"' && trim(cur).empty()) {
      quoted = was_quoted = true;
      cur.clear();
    } else if (c == ',') {
      out.push_back(was_quoted ? cur : trim(cur));
      cur.clear();
      was_quoted = false;
    } else {
      cur += c;
    }
  }
  if (quoted) throw Error(at + "unterminated double quote");
  out.push_back(was_quoted ? cur : trim(cur));
  while (!out.empty() && out.back().empty()) out.pop_back();
  return out;
}

std::vector<Line> split_lines(std::string_view text, const std::string& path) {
  std::vector<Line> out;
  std::size_t start = 0, number = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    ++number;
    Line l;
    l.number = number;
    l.fields =
        split_fields(text.substr(start, end - start), path + ":" + std::to_string(number) + ": ");
    if (!l.fields.empty()) out.push_back(std::move(l));
    start = end + 1;
  }
  return out;
}

const char* const kSections[3] = {"test information", "specimen information",
                                  "test results summary"};

// The section a title line opens (0-2), or -1.
int section_of(const Line& l) {
  if (l.fields.size() != 1) return -1;
  const std::string f = lower(l.fields[0]);
  for (int i = 0; i < 3; ++i)
    if (f == kSections[i]) return i;
  return -1;
}

struct Summary {
  std::map<std::string, std::string> info, specimen;  // lower-case key -> value
  std::vector<double> freq_Hz;
  std::vector<double> modulus_MPa, phase_deg, T_C;
  std::size_t modulus_line = 0, phase_line = 0, T_line = 0;
};

// "<number> Hz" -> the number, else nullopt.
std::optional<double> hz_value(const std::string& f) {
  if (f.size() < 3 || lower(f.substr(f.size() - 2)) != "hz") return std::nullopt;
  return io::parse_finite_double(trim(f.substr(0, f.size() - 2)));
}

void read_key_values(const Line& l, const std::string& at, std::map<std::string, std::string>& kv,
                     const char* section) {
  std::size_t filled = 0;
  for (const auto& f : l.fields) filled += f.empty() ? 0 : 1;
  if (filled > 2 || l.fields[0].empty())
    throw Error(at + "a line of section '" + section +
                "' must be 'Key,Value' (a key and at most one value), has " +
                std::to_string(l.fields.size()) + " fields");
  const std::string key = lower(l.fields[0]);
  if (kv.count(key))
    throw Error(at + "key '" + l.fields[0] + "' appears twice in section '" + section + "'");
  kv[key] = l.fields.size() > 1 ? l.fields.back() : "";
}

// A required results row: one finite value per frequency column.
void read_values(const Line& l, const std::string& at, const Summary& s, std::vector<double>& out,
                 std::size_t& line) {
  if (line != 0)
    throw Error(at + "row '" + l.fields[0] + "' appears twice (first at line " +
                std::to_string(line) + ")");
  if (l.fields.size() != s.freq_Hz.size() + 1)
    throw Error(at + "row '" + l.fields[0] + "' has " + std::to_string(l.fields.size() - 1) +
                " values; the frequency header has " + std::to_string(s.freq_Hz.size()) +
                " columns");
  for (std::size_t k = 1; k < l.fields.size(); ++k) {
    const auto v = io::parse_finite_double(l.fields[k]);
    if (!v)
      throw Error(at + "row '" + l.fields[0] + "', column " + std::to_string(k + 1) + " (" +
                  format_value(s.freq_Hz[k - 1]) + " Hz): '" + l.fields[k] +
                  "' is not a finite decimal number");
    out.push_back(*v);
  }
  line = l.number;
}

void read_results_line(const Line& l, const std::string& at, Summary& s) {
  if (s.freq_Hz.empty()) {  // the frequency header
    std::set<double> seen;
    for (std::size_t k = 1; k < l.fields.size(); ++k) {
      const auto f = hz_value(l.fields[k]);
      if (!f || !(*f > 0.0) || !seen.insert(*f).second)
        throw Error(at +
                    "the first line of 'Test results summary' must be the frequency header "
                    "'<label>,25 Hz,10 Hz,...' (distinct positive '<number> Hz' columns); "
                    "column " +
                    std::to_string(k + 1) + " is '" + l.fields[k] + "'");
      s.freq_Hz.push_back(*f);
    }
    if (s.freq_Hz.size() < 3)
      throw Error(at + "the frequency header has " + std::to_string(s.freq_Hz.size()) +
                  " frequency columns; at least 3 are required");
    return;
  }
  const std::string name = lower(l.fields[0]);
  if (name == "dynamic modulus (mpa)")
    read_values(l, at, s, s.modulus_MPa, s.modulus_line);
  else if (name == "phase angle (degrees)")
    read_values(l, at, s, s.phase_deg, s.phase_line);
  else if (name == "average temperature (c)")
    read_values(l, at, s, s.T_C, s.T_line);
}

Summary parse_summary(std::string_view text, const std::string& path) {
  Summary s;
  int section = -1;
  std::size_t last = 0;
  for (const Line& l : split_lines(text, path)) {
    const std::string at = path + ":" + std::to_string(l.number) + ": ";
    last = l.number;
    const int opened = section_of(l);
    if (opened >= 0) {
      if (opened != section + 1)
        throw Error(at + "section '" + l.fields[0] +
                    "' out of order: the sections are 'Test "
                    "Information', 'Specimen information', 'Test results summary', once "
                    "each, in this order");
      section = opened;
      continue;
    }
    if (section < 0)
      throw Error(at + "'" + l.fields[0] +
                  "' before the first section; an AMPT summary starts with 'Test Information'");
    if (section == 0) read_key_values(l, at, s.info, "Test Information");
    if (section == 1) read_key_values(l, at, s.specimen, "Specimen information");
    if (section == 2) read_results_line(l, at, s);
  }
  const std::string end = path + ":" + std::to_string(last) + ": ";
  if (section < 2)
    throw Error(end + "the file ends before section '" +
                std::string(section < 0    ? "Test Information"
                            : section == 0 ? "Specimen information"
                                           : "Test results summary") +
                "'; an AMPT summary has 'Test Information', 'Specimen information' and 'Test "
                "results summary'");
  const auto id = s.specimen.find("specimen id");
  if (id == s.specimen.end() || id->second.empty())
    throw Error(path + ": section 'Specimen information' has no 'Specimen ID,<id>' line");
  for (const auto& [rows, line, name] :
       {std::tuple{&s.modulus_MPa, s.modulus_line, "Dynamic modulus (MPa)"},
        std::tuple{&s.phase_deg, s.phase_line, "Phase angle (Degrees)"},
        std::tuple{&s.T_C, s.T_line, "Average temperature (C)"}})
    if (line == 0)
      throw Error(end + "section 'Test results summary' has no row '" + std::string(name) + "'");
  return s;
}

std::string material_of(const Summary& s) {
  for (const char* k : {"material", "mix id"}) {
    const auto it = s.info.find(k);
    if (it != s.info.end() && !it->second.empty()) return it->second;
  }
  return "";
}

// The common prefix of the stems, cut at its last '_', '-' or ' ' (when it has one), separators
// trimmed.
std::string stem_prefix(const std::vector<std::string>& paths) {
  std::string p = std::filesystem::path(paths.front()).stem().string();
  for (const auto& q : paths) {
    const std::string st = std::filesystem::path(q).stem().string();
    std::size_t k = 0;
    while (k < p.size() && k < st.size() && p[k] == st[k]) ++k;
    p.resize(k);
  }
  const auto cut = p.find_last_of("_- ");
  if (cut != std::string::npos) p.resize(cut);
  while (!p.empty() && std::string("_- ").find(p.back()) != std::string::npos) p.pop_back();
  return p;
}

}  // namespace

bool is_ampt_summary(std::string_view text) {
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    std::vector<std::string> f;
    try {
      f = split_fields(text.substr(start, end - start), "");
    } catch (const Error&) {
      return false;
    }
    if (!f.empty()) return f.size() == 1 && lower(f[0]) == kSections[0];
    start = end + 1;
  }
  return false;
}

Dataset read_ampt_summaries(const std::vector<std::string>& paths_in, const std::string& source,
                            std::string* description) {
  if (paths_in.empty()) throw Error(source + ": no AMPT summary files to read");
  std::vector<std::string> paths = paths_in;
  std::sort(paths.begin(), paths.end());
  const std::string prefix = stem_prefix(paths);
  Dataset ds;
  ds.source = source;
  std::map<std::string, int> rep_of;  // specimen ID -> replicate
  std::string reps_text;
  int from_info = 0, from_stem = 0;
  std::map<std::tuple<std::string, int, double, double>, std::string> seen;
  for (const std::string& path : paths) {
    std::string text = io::read_text_file(path);
    // read_text_file drops a byte-order mark; a UTF-8 BOM read another way is dropped here too.
    if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);
    const Summary s = parse_summary(text, path);
    std::string material = material_of(s);
    (material.empty() ? from_stem : from_info) += 1;
    if (material.empty()) material = prefix;
    const std::string id = s.specimen.at("specimen id");
    const auto [it, fresh] = rep_of.emplace(id, static_cast<int>(rep_of.size()) + 1);
    if (fresh)
      reps_text += (reps_text.empty() ? "" : ", ") + std::string("rep ") +
                   std::to_string(it->second) + " = specimen " + id;
    for (std::size_t k = 0; k < s.freq_Hz.size(); ++k) {
      Measurement m;
      m.material = material;
      m.rep = it->second;
      m.kind = ModulusKind::axial;
      m.omega_rad_s = 2.0 * kPi * s.freq_Hz[k];
      m.modulus_Pa = s.modulus_MPa[k] * 1e6;
      m.phase_deg = s.phase_deg[k];
      m.T_C = s.T_C[k];
      m.line = s.modulus_line;
      auto at = [&](std::size_t line, const char* row) {
        return path + ":" + std::to_string(line) + ", row '" + row + "', column " +
               std::to_string(k + 2) + " (" + format_value(s.freq_Hz[k]) + " Hz): ";
      };
      if (!(m.modulus_Pa > 0.0))
        throw Error(at(s.modulus_line, "Dynamic modulus (MPa)") + format_value(s.modulus_MPa[k]) +
                    " must be positive (a modulus magnitude)");
      if (!(m.phase_deg > 0.0) || m.phase_deg > 180.0)
        throw Error(at(s.phase_line, "Phase angle (Degrees)") + format_value(m.phase_deg) +
                    " must be in (0, 90] (or up to 180 for an inertia-affected point)");
      m.inertia_affected = m.phase_deg > 90.0;
      if (m.inertia_affected)
        ds.warnings.push_back(at(s.phase_line, "Phase angle (Degrees)") +
                              format_value(m.phase_deg) +
                              " exceeds 90: inertia-affected, kept and left out of fits");
      if (m.T_C <= -kZeroCelsius_K)
        throw Error(at(s.T_line, "Average temperature (C)") + format_value(m.T_C) +
                    " must be above absolute zero");
      const auto key = std::make_tuple(m.material, m.rep, m.T_C, m.omega_rad_s);
      const auto [dup, first] = seen.emplace(key, path);
      if (!first)
        throw Error(at(s.modulus_line, "Dynamic modulus (MPa)") + "specimen " + id + " at " +
                    format_value(m.T_C) + " C and " + format_value(s.freq_Hz[k]) +
                    " Hz is already in " + dup->second + "; one file per specimen and test");
      ds.points.push_back(std::move(m));
    }
  }
  if (description) {
    std::string mats;
    if (from_info > 0)
      mats = std::to_string(from_info) + " file(s) name the material in Test Information";
    if (from_stem > 0)
      mats += (mats.empty() ? "" : "; ") + std::to_string(from_stem) +
              " file(s) without a Material or Mix ID key: material '" + prefix +
              "', the common prefix of the file names";
    *description =
        std::to_string(paths.size()) + " AMPT summary file(s), axial; " + mats + "; " + reps_text;
  }
  return ds;
}

}  // namespace vedem::calibrate
