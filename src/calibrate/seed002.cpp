#include "vedem/calibrate/seed002.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "vedem/calibrate/dataset.hpp"
#include "vedem/calibrate/fit_material.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/io/csv.hpp"

namespace vedem::calibrate {

namespace {

double num(const io::CsvTable& t, const io::CsvRow& r, const char* col) {
  const auto c = t.column(col);
  if (!c) throw Error(t.source + ": missing column " + col);
  const auto v = io::parse_finite_double(r.fields[*c]);
  if (!v)
    throw Error(t.source + ":" + std::to_string(r.line) + ": " + col + " = '" + r.fields[*c] +
                "' is not a number");
  return *v;
}
std::string str(const io::CsvTable& t, const io::CsvRow& r, const char* col) {
  const auto c = t.column(col);
  if (!c) throw Error(t.source + ": missing column " + col);
  return r.fields[*c];
}

// The seed's master-curve ranges (its section on master curves).
void range_of(double Tref, double* lo, double* hi) {
  if (Tref == 30.0) {
    *lo = 1e-5;
    *hi = 178.2;
  } else if (Tref == 50.0) {
    *lo = 4e-4;
    *hi = 7962.1;
  } else {
    throw Error("seed 002 has master curves at 30 and 50 C only, not " + format_value(Tref));
  }
}

ErrorSummary errors_of(const GKModel& fit, const GKModel& truth, const std::vector<double>& f_Hz,
                       double f_min) {
  ErrorAccumulator a;
  for (double f : f_Hz) {
    if (f <= f_min) continue;
    const double w = omega_from_hz(f);
    a.add(truth.modulus_abs_Pa(w), fit.modulus_abs_Pa(w), truth.phase_deg(w), fit.phase_deg(w));
  }
  return a.summary();
}

}  // namespace

std::vector<Seed002Case> read_seed002_cases(const std::string& dir) {
  const io::CsvTable gk = io::read_csv_file(dir + "/seed002_gk_params.csv");
  struct Acc {
    std::optional<double> Em, Cm;
    std::vector<KelvinElement> k;
  };
  std::vector<std::pair<std::string, double>> order;
  std::map<std::pair<std::string, double>, Acc> acc;
  for (const auto& r : gk.rows) {
    const auto key = std::make_pair(str(gk, r, "mastic"), num(gk, r, "Tref_C"));
    if (!acc.count(key)) order.push_back(key);
    Acc& a = acc[key];
    const double E = num(gk, r, "E_kPa") * 1e3, C = num(gk, r, "C_kPa_s") * 1e3;
    if (str(gk, r, "element") == "m") {
      a.Em = E;
      a.Cm = C;
    } else {
      a.k.push_back(KelvinElement{E, C});
    }
  }
  std::map<std::pair<std::string, double>, GKModel> burgers;
  const io::CsvTable b = io::read_csv_file(dir + "/seed002_burgers_params.csv");
  for (const auto& r : b.rows) {
    const auto c = b.column("Cm_kPa_s");
    if (!c || r.fields[*c].empty()) continue;  // unreadable in the source
    burgers.emplace(std::make_pair(str(b, r, "mastic"), num(b, r, "Tref_C")),
                    GKModel::burgers(num(b, r, "Em_kPa") * 1e3, num(b, r, "Cm_kPa_s") * 1e3,
                                     num(b, r, "E1_kPa") * 1e3, num(b, r, "C1_kPa_s") * 1e3));
  }
  std::vector<Seed002Case> out;
  for (const auto& key : order) {
    const Acc& a = acc[key];
    if (!a.Em || !a.Cm)
      throw Error(gk.source + ": " + key.first + " at " + format_value(key.second) +
                  " C has no element m");
    Seed002Case c;
    c.mastic = key.first;
    c.Tref_C = key.second;
    c.gk = GKModel(a.Em, a.Cm, a.k);
    auto it = burgers.find(key);
    if (it != burgers.end()) c.burgers = it->second;
    range_of(c.Tref_C, &c.f_lo_Hz, &c.f_hi_Hz);
    out.push_back(c);
  }
  return out;
}

std::vector<Measurement> seed002_curve_points(const Seed002Case& c) {
  const double a = std::log10(c.f_lo_Hz), b = std::log10(c.f_hi_Hz);
  const int n = static_cast<int>(std::ceil(10.0 * (b - a)));
  std::vector<Measurement> points;
  for (int i = 0; i <= n; ++i) {
    Measurement m;
    m.material = c.mastic;
    m.T_C = c.Tref_C;
    m.omega_rad_s = omega_from_hz(std::pow(10.0, a + (b - a) * i / n));
    m.modulus_Pa = c.gk.modulus_abs_Pa(m.omega_rad_s);
    m.phase_deg = c.gk.phase_deg(m.omega_rad_s);
    m.line = static_cast<std::size_t>(i + 1);
    points.push_back(m);
  }
  return points;
}

std::vector<Seed002Row> seed002_comparison(const std::string& dir, const std::string& objective) {
  const auto cases = read_seed002_cases(dir);
  std::map<std::string, double> t6;
  const io::CsvTable ref = io::read_csv_file(dir + "/seed002_reference_values.csv");
  for (const auto& r : ref.rows)
    if (str(ref, r, "table") == "table6")
      t6[str(ref, r, "mastic") + "@" + str(ref, r, "Tref_C") + "@" + str(ref, r, "quantity")] =
          num(ref, r, "value");

  std::vector<Seed002Row> rows;
  for (const auto& c : cases) {
    const auto t0 = std::chrono::steady_clock::now();
    // The seed's curve as measured data (seed002_curve_points).
    std::vector<double> f;
    Dataset d;
    d.source = "seed 002 " + c.mastic + " GK curve at " + format_value(c.Tref_C) + " C";
    d.points = seed002_curve_points(c);
    for (const Measurement& m : d.points) f.push_back(m.omega_rad_s / (2.0 * kPi));
    FitOptions o;
    o.shift = "none";
    o.objective = objective;
    o.model = "auto";
    const FitResult g = fit_material(d, o);
    o.model = "burgers";
    const FitResult bu = fit_material(d, o);

    Seed002Row row;
    row.mastic = c.mastic;
    row.Tref_C = c.Tref_C;
    row.gk_N = static_cast<int>(g.model.kelvin_count());
    row.gk_all = errors_of(g.model, c.gk, f, 0.0);
    row.gk_above_2Hz = errors_of(g.model, c.gk, f, 2.0);
    row.burgers_all = errors_of(bu.model, c.gk, f, 0.0);
    row.burgers_above_2Hz = errors_of(bu.model, c.gk, f, 2.0);
    if (c.burgers) row.seed_burgers_above_2Hz = errors_of(*c.burgers, c.gk, f, 2.0);
    const std::string k = c.mastic + "@" + format_value(c.Tref_C) + "@";
    auto get = [&](const char* q) -> std::optional<double> {
      auto it = t6.find(k + q);
      return it == t6.end() ? std::nullopt : std::optional<double>(it->second);
    };
    row.t6_gk_Gstar = get("err_Gstar_pct_GK");
    row.t6_gk_phase = get("err_phase_pct_GK");
    row.t6_burgers_Gstar = get("err_Gstar_pct_Burgers");
    row.t6_burgers_phase = get("err_phase_pct_Burgers");
    row.seconds = seconds_since(t0);
    rows.push_back(row);
  }
  return rows;
}

std::string format_seed002_table(const std::vector<Seed002Row>& rows) {
  std::ostringstream o;
  char buf[400];
  o << "Seed 002 GK master curves as data: mean relative error (%) of |G*| / phase (seed 002 "
       "definitions)\n"
       "vedem fits over the whole master curve (all) and over f > 2 Hz (>2Hz, the range of Table "
       "6);\n"
       "seed Burgers = its Table 4 Burgers against its own GK curve; Table 6 = DEM vs "
       "laboratory.\n";
  std::snprintf(buf, sizeof buf, "%-6s %4s | %3s %-15s %-15s | %-15s %-15s | %-13s | %-11s %-11s\n",
                "mastic", "T_C", "N", "vedem GK all", "vedem GK >2Hz", "vedem Bur all",
                "vedem Bur >2Hz", "seed Bur >2Hz", "T6 GK", "T6 Burgers");
  o << buf;
  auto pair = [](double a, double b) {
    char s[40];
    std::snprintf(s, sizeof s, "%.3g / %.3g", a, b);
    return std::string(s);
  };
  for (const auto& r : rows) {
    const std::string sb = r.seed_burgers_above_2Hz ? pair(r.seed_burgers_above_2Hz->Gstar_pct,
                                                           r.seed_burgers_above_2Hz->phase_pct)
                                                    : "n/a";
    const std::string t6g =
        r.t6_gk_Gstar && r.t6_gk_phase ? pair(*r.t6_gk_Gstar, *r.t6_gk_phase) : "n/a";
    const std::string t6b = r.t6_burgers_Gstar && r.t6_burgers_phase
                                ? pair(*r.t6_burgers_Gstar, *r.t6_burgers_phase)
                                : "n/a";
    std::snprintf(
        buf, sizeof buf, "%-6s %4.0f | %3d %-15s %-15s | %-15s %-15s | %-13s | %-11s %-11s\n",
        r.mastic.c_str(), r.Tref_C, r.gk_N, pair(r.gk_all.Gstar_pct, r.gk_all.phase_pct).c_str(),
        pair(r.gk_above_2Hz.Gstar_pct, r.gk_above_2Hz.phase_pct).c_str(),
        pair(r.burgers_all.Gstar_pct, r.burgers_all.phase_pct).c_str(),
        pair(r.burgers_above_2Hz.Gstar_pct, r.burgers_above_2Hz.phase_pct).c_str(), sb.c_str(),
        t6g.c_str(), t6b.c_str());
    o << buf;
  }
  return o.str();
}

}  // namespace vedem::calibrate
