#include "vedem/calibrate/mscr_data.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "vedem/core/error.hpp"
#include "vedem/io/csv.hpp"

namespace vedem::calibrate {

std::vector<MscrMeasurement> parse_mscr_text(const std::string& text, const std::string& source) {
  const io::CsvTable t = io::parse_csv(text, source);
  const char* names[] = {
      "material",        "rep", "T_C", "R_0.1kPa_fraction", "R_3.2kPa_fraction", "Jnr_0.1kPa_1_kPa",
      "Jnr_3.2kPa_1_kPa"};
  std::size_t col[7];
  for (int i = 0; i < 7; ++i) {
    const auto c = t.column(names[i]);
    if (!c)
      throw Error(source + ":" + std::to_string(t.header_line) + ": MSCR data need a column '" +
                  names[i] + "'");
    col[i] = *c;
  }
  std::vector<MscrMeasurement> out;
  for (const io::CsvRow& r : t.rows) {
    const auto num = [&](int i) {
      const auto v = io::parse_finite_double(r.fields[col[i]]);
      if (!v)
        throw Error(source + ":" + std::to_string(r.line) + ": column '" + names[i] + "' = '" +
                    r.fields[col[i]] + "' is not a finite number");
      return *v;
    };
    MscrMeasurement m;
    m.line = r.line;
    m.material = r.fields[col[0]];
    if (m.material.empty())
      throw Error(source + ":" + std::to_string(r.line) + ": column 'material' is empty");
    const double rep = num(1);
    if (rep < 1 || rep != std::floor(rep))
      throw Error(source + ":" + std::to_string(r.line) + ": column 'rep' = '" + r.fields[col[1]] +
                  "' must be a whole number >= 1");
    m.rep = static_cast<int>(rep);
    m.T_C = num(2);
    m.R_01 = num(3);
    m.R_32 = num(4);
    m.Jnr_01 = num(5);
    m.Jnr_32 = num(6);
    for (int i : {3, 4}) {
      const double v = num(i);
      if (!(v >= 0.0 && v < 1.0))
        throw Error(source + ":" + std::to_string(r.line) + ": column '" + names[i] +
                    "' = " + format_value(v) +
                    " must be a fraction in [0, 1) (a percentage? divide it by 100)");
    }
    for (int i : {5, 6})
      if (!(num(i) > 0.0))
        throw Error(source + ":" + std::to_string(r.line) + ": column '" + names[i] +
                    "' = " + format_value(num(i)) + " must be positive (1/kPa)");
    for (const auto& o : out)
      if (o.material == m.material && o.T_C != m.T_C)
        throw Error(source + ":" + std::to_string(r.line) + ": material '" + m.material +
                    "' at T_C = " + format_value(m.T_C) + " but at " + format_value(o.T_C) +
                    " C on line " + std::to_string(o.line) +
                    "; an MSCR file holds one test temperature per material");
    out.push_back(m);
  }
  if (out.empty()) throw Error(source + ": no MSCR rows");
  return out;
}

std::vector<MscrMeasurement> read_mscr_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(path + ": cannot open the MSCR data file");
  std::ostringstream s;
  s << f.rdbuf();
  return parse_mscr_text(s.str(), path);
}

std::vector<std::string> mscr_materials(const std::vector<MscrMeasurement>& rows) {
  std::vector<std::string> m;
  for (const auto& r : rows) {
    bool seen = false;
    for (const auto& x : m) seen = seen || x == r.material;
    if (!seen) m.push_back(r.material);
  }
  return m;
}

MscrSummary summarise_mscr(const std::vector<MscrMeasurement>& rows, const std::string& material) {
  MscrSummary s;
  s.material = material;
  std::vector<const MscrMeasurement*> mine;
  for (const auto& r : rows)
    if (r.material == material) mine.push_back(&r);
  if (mine.empty()) {
    std::string list;
    for (const auto& m : mscr_materials(rows)) list += (list.empty() ? "" : ", ") + m;
    throw Error("MSCR data have no material '" + material + "' (they hold: " + list + ")");
  }
  s.replicates = static_cast<int>(mine.size());
  s.T_C = mine.front()->T_C;
  const auto stats = [&](double MscrMeasurement::*f, double& mean, double& sd) {
    mean = 0.0;
    for (auto* m : mine) mean += m->*f / mine.size();
    double ss = 0.0;
    for (auto* m : mine) ss += (m->*f - mean) * (m->*f - mean);
    sd = mine.size() > 1 ? std::sqrt(ss / (mine.size() - 1)) : 0.0;
  };
  stats(&MscrMeasurement::R_01, s.R_01, s.sd_R_01);
  stats(&MscrMeasurement::R_32, s.R_32, s.sd_R_32);
  stats(&MscrMeasurement::Jnr_01, s.Jnr_01, s.sd_Jnr_01);
  stats(&MscrMeasurement::Jnr_32, s.Jnr_32, s.sd_Jnr_32);
  return s;
}

}  // namespace vedem::calibrate
