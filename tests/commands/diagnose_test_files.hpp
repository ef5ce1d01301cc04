// Files for the `vedem diagnose` tests (test_diagnose_run.cpp, test_diagnose_dem_*.cpp): a
// temporary directory removed at the end of the test, text files, generated data as the CSV of
// docs/DESIGN.md section 4, DEM scenarios around a [specimen] table (frequency-domain or other
// integrator, rigidly bonded plates, a 5e-5 strain at 1 Hz; their [material] file is named but
// not read by diagnose, which puts the diagnosed law in the bonds), and the options of a run on
// the directory's data.csv.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "vedem/calibrate/dataset.hpp"
#include "vedem/commands/diagnose.hpp"
#include "vedem/core/error.hpp"

namespace vedem::testing {

// <system temporary directory>/vedem_test_<name>_<pid>, fresh, removed with the object.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& name) {
    path = std::filesystem::temp_directory_path() /
           ("vedem_test_" + name + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path / name).string(); }
};

inline void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// The data as a docs/DESIGN.md section 4 CSV (values written so they read back exactly).
inline std::string to_csv(const calibrate::Dataset& d) {
  std::string csv = "material,rep,T_C,omega_rad_s,Gstar_Pa,Estar_Pa,phase_deg\n";
  for (const auto& m : d.points) {
    const bool shear = m.kind == calibrate::ModulusKind::shear;
    csv += m.material + "," + std::to_string(m.rep) + "," + format_value(m.T_C) + "," +
           format_value(m.omega_rad_s) + "," + (shear ? format_value(m.modulus_Pa) : "") + "," +
           (shear ? "" : format_value(m.modulus_Pa)) + "," + format_value(m.phase_deg) + "\n";
  }
  return csv;
}

// dir/name: the [specimen] table given, a test of the given kind (dsr | uniaxial) at 1 Hz and a
// strain of 5e-5, rigid plates, and the [integrator] table's lines (e.g. kind = "frequency" and
// inertia = true).
inline std::string dem_scenario(const TempDir& d, const std::string& name,
                                const std::string& specimen, const std::string& kind,
                                const std::string& integrator) {
  const std::string path = d.file(name);
  write(path, specimen + "[material]\nfile = \"unused.toml\"\nalpha = 1.0\n[test]\nkind = \"" +
                  kind +
                  "\"\nfreq_Hz = [1.0]\nstrain = 5e-5\n[plates]\ncontact = \"rigid\"\n"
                  "[integrator]\n" +
                  integrator + "\n");
  return path;
}

// run_diagnose options: dir/data.csv against the named baseline law, output in dir/out, no plots.
inline DiagnoseRunOptions diagnose_options(const TempDir& d, const std::string& model) {
  DiagnoseRunOptions o;
  o.data = d.file("data.csv");
  o.diagnose.model = model;
  o.out_dir = d.file("out");
  o.plots = false;
  return o;
}

}  // namespace vedem::testing
