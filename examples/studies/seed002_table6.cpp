// Study: seed 002 Table 6 with vedem. DSR frequency sweeps of the 3642-particle Laguerre specimen
// (seed 002's size and particle sizes, rigid plates), one sweep per mastic (M-0 .. M-20), reference
// temperature (30, 50 C) and contact law:
//   GK       seed 002's 9-element GK fit (Tables 2-3) in every bond,
//   Burgers  seed 002's Burgers fit (Table 4),
//   Burgers (vedem)  one constant Burgers set fitted by vedem to the whole master curve (seed 001's
//            choice; calibrate::fit_material, log objective).
// Each law gets its own delta (experiment/delta_calibration.hpp: one quasi-static solve at 10 Hz);
// the sweep is the exact steady state with inertia (frequency-domain solver) at `per_decade`
// frequencies per decade over the master curve's range. The "measured" data are seed 002's GK
// master curve itself (the laboratory points are not published), so the GK column measures only
// what the DEM adds (inertia; delta is exact by the identity of docs/DESIGN.md section 1) and the
// Burgers columns measure the model form. Errors: seed 002's definitions (mean relative error of
// |G*| and of phase, %), over f > 2 Hz (Table 6's range) and over the whole master curve.
//   example_seed002_table6 [--data DIR] [--out DIR] [--per-decade N] [--quick] [--tref C]
//                          [--laws GK,Burgers,vedem] [--physical-max-hz F]
// --quick: M-0 at 30 C only. --tref: only the cases at that reference temperature. --laws: only
// those contact laws (vedem = Burgers (vedem)).
// --physical-max-hz F: the DEM runs at physical frequencies. The master curve's points above F
// (seed 002 measured 0.01-20 Hz, so F = 20) were measured at colder temperatures: such a point,
// at reduced frequency f_r, is run at F with the law at the temperature where aT = f_r / F
// (GKModel::time_scaled: every dashpot times aT; delta is unchanged, being static). Without
// inertia this equals the run at f_r exactly (time-temperature superposition); with inertia it
// puts the particle masses at the frequency the rheometer applied. Without the option every point
// runs at its reduced frequency, as a DEM at the reference temperature would. Writes
// OUT/seed002_table6.json (every frequency) and OUT/seed002_table6.md (the Table 6 layout with the
// paper's values beside), both rewritten atomically after every finished case; a progress line per
// sweep on stderr.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "vedem/calibrate/fit_material.hpp"
#include "vedem/calibrate/seed002.hpp"
#include "vedem/core/error.hpp"
#include "vedem/experiment/delta_calibration.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/io/csv.hpp"
#include "vedem/specimen/laguerre_packing.hpp"

using namespace vedem;
using calibrate::ErrorAccumulator;
using calibrate::ErrorSummary;

namespace {

struct Sweep {
  std::string law;  // "GK" | "Burgers" | "Burgers (vedem)"
  double delta = 0.0;
  ErrorSummary above_2Hz, all;
  nlohmann::ordered_json points = nlohmann::ordered_json::array();
  double wall_s = 0.0;
};

std::vector<double> grid(double lo, double hi, int per_decade) {
  std::vector<double> f;
  const double step = 1.0 / per_decade;
  for (double l = std::ceil(std::log10(lo) * per_decade - 1e-9) / per_decade;
       l < std::log10(hi) - 1e-9; l += step)
    f.push_back(std::pow(10.0, l));
  if (f.empty() || f.front() > lo * (1 + 1e-12)) f.insert(f.begin(), lo);
  f.push_back(hi);
  return f;
}

// Paper Table 6 (f > 2 Hz, DEM vs laboratory), % : key mastic/T/quantity.
std::map<std::string, double> read_table6(const std::string& data_dir) {
  std::map<std::string, double> t;
  const io::CsvTable csv = io::read_csv_file(data_dir + "/seed002_reference_values.csv");
  const auto table = csv.column("table"), mastic = csv.column("mastic"), T = csv.column("Tref_C"),
             q = csv.column("quantity"), v = csv.column("value");
  if (!table || !mastic || !T || !q || !v)
    throw Error(csv.source + ": needs the columns table, mastic, Tref_C, quantity, value");
  for (const auto& r : csv.rows)
    if (r.fields[*table] == "table6")
      t[r.fields[*mastic] + "/" + r.fields[*T] + "/" + r.fields[*q]] = std::stod(r.fields[*v]);
  return t;
}

std::string pct(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  std::string data_dir = "data", out = "out/seed002_table6";
  int per_decade = 2;
  bool quick = false;
  double only_T = -1e300, physical_max_hz = 0.0;
  std::vector<std::string> only_laws;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "example_seed002_table6: " << name << " needs a value\n";
        std::exit(1);
      }
      return argv[++i];
    };
    if (a == "--data")
      data_dir = value("--data");
    else if (a == "--out")
      out = value("--out");
    else if (a == "--per-decade")
      per_decade = std::atoi(value("--per-decade").c_str());
    else if (a == "--quick")
      quick = true;
    else if (a == "--tref")
      only_T = std::atof(value("--tref").c_str());
    else if (a == "--physical-max-hz")
      physical_max_hz = std::atof(value("--physical-max-hz").c_str());
    else if (a == "--laws") {
      std::stringstream ls(value("--laws"));
      for (std::string w; std::getline(ls, w, ',');) {
        if (w != "GK" && w != "Burgers" && w != "vedem") {
          std::cerr << "example_seed002_table6: --laws entry '" << w
                    << "' must be GK, Burgers or vedem\n";
          return 1;
        }
        only_laws.push_back(w == "vedem" ? "Burgers (vedem)" : w);
      }
    } else {
      std::cerr << "example_seed002_table6: unknown argument '" << a
                << "' (usage: [--data DIR] [--out DIR] [--per-decade N] [--quick] [--tref C] "
                   "[--laws LIST] "
                   "[--physical-max-hz F])\n";
      return 1;
    }
  }
  if (!(physical_max_hz >= 0.0) || !std::isfinite(physical_max_hz)) {
    std::cerr << "example_seed002_table6: --physical-max-hz = " << physical_max_hz
              << " must be >= 0 (0: off)\n";
    return 1;
  }
  if (per_decade < 1 || per_decade > 20) {
    std::cerr << "example_seed002_table6: --per-decade = " << per_decade << " must be 1..20\n";
    return 1;
  }
  try {
    const auto t_start = std::chrono::steady_clock::now();
    const auto cases = calibrate::read_seed002_cases(data_dir);
    const auto table6 = read_table6(data_dir);
    std::filesystem::create_directories(out);
    std::cerr << "seed002_table6: building the 3642-particle Laguerre specimen ...\n";
    const Specimen specimen = make_laguerre_packing(RandomPackingOptions{});
    const SystemOptions so;  // DSR torsion, prescribed rigid plates
    nlohmann::ordered_json j;
    j["study"] = "seed 002 Table 6: DEM DSR sweeps, GK vs Burgers contacts";
    j["specimen"] = {{"particles", specimen.particles.size()},
                     {"bonds", specimen.bonds.size()},
                     {"plates", "rigid"}};
    j["data"] = "seed 002 GK master curves (Tables 2-3) as the measured data";
    j["per_decade"] = per_decade;
    j["frequencies"] =
        physical_max_hz > 0.0
            ? "physical: points above " + io::csv_number(physical_max_hz) +
                  " Hz run at that frequency with the law time-scaled by aT = f_r / f"
            : std::string(
                  "reduced: every point runs at its reduced frequency with the law at Tref");
    j["cases"] = nlohmann::ordered_json::array();
    std::ostringstream md;
    md << "| mastic | T (C) | law | delta | |G*| % f>2 Hz | paper | phase % f>2 Hz | paper | |G*| "
          "% all | phase % all "
          "| phase deg all | n all |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& c : cases) {
      if (quick && !(c.mastic == "M-0" && c.Tref_C == 30.0)) continue;
      if (only_T > -1e299 && c.Tref_C != only_T) continue;
      const std::string T = io::csv_number(c.Tref_C);
      std::vector<std::pair<std::string, GKModel>> laws{{"GK", c.gk}};
      if (c.burgers) laws.push_back({"Burgers", *c.burgers});
      {
        calibrate::Dataset d;
        d.source = "seed 002 " + c.mastic + " at " + T + " C";
        d.points = calibrate::seed002_curve_points(c);
        calibrate::FitOptions fo;
        fo.model = "burgers";
        fo.shift = "none";
        laws.push_back({"Burgers (vedem)", calibrate::fit_material(d, fo).model});
      }
      nlohmann::ordered_json jc;
      jc["mastic"] = c.mastic;
      jc["Tref_C"] = c.Tref_C;
      jc["f_lo_Hz"] = c.f_lo_Hz;
      jc["f_hi_Hz"] = c.f_hi_Hz;
      const std::vector<double> freqs = grid(c.f_lo_Hz, c.f_hi_Hz, per_decade);
      for (const auto& [name, law] : laws) {
        if (!only_laws.empty() &&
            std::find(only_laws.begin(), only_laws.end(), name) == only_laws.end())
          continue;
        Sweep s;
        s.law = name;
        const auto t0 = std::chrono::steady_clock::now();
        const DeltaCalibration dc = calibrate_delta(specimen, law, 1.0, so, {10.0});
        s.delta = dc.delta;
        const DemSystem sys(specimen, BondMaterials(BondMaterial{law, std::nullopt, dc.delta, 1.0}),
                            so);
        ErrorAccumulator above, all;
        for (double f : freqs) {
          const bool shifted = physical_max_hz > 0.0 && f > physical_max_hz;
          const double aT = shifted ? f / physical_max_hz : 1.0, f_run = f / aT;
          std::optional<DemSystem> colder;
          if (shifted)
            colder.emplace(
                specimen,
                BondMaterials(BondMaterial{law.time_scaled(aT), std::nullopt, dc.delta, 1.0}), so);
          const FrequencyPoint p =
              frequency_point_exact(shifted ? *colder : sys, f_run, /*inertia=*/true);
          const double w = omega_from_hz(f);
          const double G_data = c.gk.modulus_abs_Pa(w), ph_data = c.gk.phase_deg(w);
          all.add(G_data, p.modulus_Pa, ph_data, p.phase_deg);
          if (f > 2.0) above.add(G_data, p.modulus_Pa, ph_data, p.phase_deg);
          s.points.push_back({{"freq_Hz", f},
                              {"run_freq_Hz", f_run},
                              {"aT", aT},
                              {"Gstar_Pa", p.modulus_Pa},
                              {"phase_deg", p.phase_deg},
                              {"data_Gstar_Pa", G_data},
                              {"data_phase_deg", ph_data},
                              {"macro_Gstar_Pa", law.modulus_abs_Pa(w)},
                              {"macro_phase_deg", law.phase_deg(w)},
                              {"wall_s", p.wall_s}});
        }
        s.above_2Hz = above.summary();
        s.all = all.summary();
        s.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::cerr << "seed002_table6: " << c.mastic << " " << T << " C " << name << ": delta "
                  << s.delta << ", f > 2 Hz " << s.above_2Hz.text() << "; all " << s.all.text()
                  << " (" << freqs.size() << " frequencies, " << s.wall_s << " s)\n";
        const std::string key = c.mastic + "/" + T + "/";
        const std::string q = name == "GK" ? "GK" : "Burgers";
        auto paper = [&](const std::string& what) {
          const auto it = table6.find(key + what + "_" + q);
          return name == "Burgers (vedem)" || it == table6.end() ? std::string("")
                                                                 : pct(it->second);
        };
        md << "| " << c.mastic << " | " << T << " | " << name << " | "
           << io::csv_number(std::round(s.delta * 1000) / 1000) << " | "
           << pct(s.above_2Hz.Gstar_pct) << " | " << paper("err_Gstar_pct") << " | "
           << pct(s.above_2Hz.phase_pct) << " | " << paper("err_phase_pct") << " | "
           << pct(s.all.Gstar_pct) << " | " << pct(s.all.phase_pct) << " | " << pct(s.all.phase_deg)
           << " | " << s.all.n << " |\n";
        auto summary_json = [](const ErrorSummary& e) {
          return nlohmann::ordered_json{{"n", e.n},
                                        {"Gstar_pct", e.Gstar_pct},
                                        {"phase_pct", e.phase_pct},
                                        {"phase_deg", e.phase_deg},
                                        {"max_Gstar_pct", e.max_Gstar_pct},
                                        {"max_phase_deg", e.max_phase_deg}};
        };
        jc["sweeps"].push_back({{"law", name},
                                {"delta", s.delta},
                                {"above_2Hz", summary_json(s.above_2Hz)},
                                {"all", summary_json(s.all)},
                                {"wall_s", s.wall_s},
                                {"points", s.points}});
      }
      j["cases"].push_back(jc);
      j["wall_s"] =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
      io::write_file_atomic(out + "/seed002_table6.json", j.dump(1) + "\n");
      io::write_file_atomic(out + "/seed002_table6.md", md.str());
    }
    std::cout << md.str();
    std::cerr << "seed002_table6: wrote " << out << "/seed002_table6.{json,md}\n";
  } catch (const std::exception& e) {
    std::cerr << "example_seed002_table6: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
