// The seed 002 parameter table as measured data (commands/fit.hpp: is_seed002_table,
// seed002_dataset).
#include <filesystem>
#include <set>

#include "vedem/calibrate/seed002.hpp"
#include "vedem/commands/fit.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/csv.hpp"

namespace vedem {

namespace {

std::string joined_values(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ", ") + format_value(x);
  return s;
}

}  // namespace

bool is_seed002_table(const std::string& path) {
  const io::CsvTable t = io::read_csv_file(path);
  for (const char* c : {"mastic", "Tref_C", "element", "E_kPa", "C_kPa_s"})
    if (!t.column(c)) return false;
  return true;
}

calibrate::Dataset seed002_dataset(const std::string& table_path, const std::string& mastic,
                                   std::optional<double> Tref_C, std::string* description) {
  const std::string dir = std::filesystem::path(table_path).parent_path().string();
  const auto cases = calibrate::read_seed002_cases(dir.empty() ? "." : dir);
  if (mastic.empty()) {
    std::set<std::string> names;
    for (const auto& c : cases) names.insert(c.mastic);
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw Error(table_path + ": a seed 002 parameter table: --material must name a mastic (" +
                list + ")");
  }
  std::vector<const calibrate::Seed002Case*> found;
  std::vector<double> temps;
  for (const auto& c : cases)
    if (c.mastic == mastic) {
      temps.push_back(c.Tref_C);
      if (!Tref_C || *Tref_C == c.Tref_C) found.push_back(&c);
    }
  if (temps.empty()) {
    std::string list;
    for (const auto& c : cases)
      if (list.find(c.mastic) == std::string::npos) list += (list.empty() ? "" : ", ") + c.mastic;
    throw Error(table_path + ": --material = \"" + mastic + "\" is not a mastic of the table (" +
                list + ")");
  }
  if (found.empty())
    throw Error(table_path + ": --tref = " + format_value(*Tref_C) + " must be a temperature of " +
                mastic + "'s master curves (" + joined_values(temps) + " C)");
  if (found.size() > 1)
    throw Error(table_path + ": " + mastic + " has master curves at " + joined_values(temps) +
                " C: --tref must choose one");
  const calibrate::Seed002Case& c = *found.front();
  calibrate::Dataset d;
  d.source = table_path + " (seed 002 " + c.mastic + " GK master curve at " +
             format_value(c.Tref_C) + " C)";
  d.points = calibrate::seed002_curve_points(c);
  if (description)
    *description = "seed 002 " + c.mastic + " GK master curve (" +
                   std::to_string(c.gk.kelvin_count()) + " Kelvin elements) at " +
                   format_value(c.Tref_C) + " C, " + std::to_string(d.points.size()) +
                   " points from " + format_value(c.f_lo_Hz) + " to " + format_value(c.f_hi_Hz) +
                   " Hz";
  return d;
}

}  // namespace vedem
