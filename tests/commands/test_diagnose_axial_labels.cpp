// `vedem diagnose` names the modulus of the data: axial-only data are |E*| in the stdout lines
// (noise, baseline, extended), in report.md and in the axis labels of diagnose_plots.gp; shear
// data stay |G*|. The program is run as a user would, on synthetic Burgers sweeps at 3
// temperatures (WLF-like shift, a small deterministic scatter) written as a Gstar_Pa or an
// Estar_Pa column.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <string>

#include "diagnose_test_files.hpp"
#include "program.hpp"
#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/rheology/gk_model.hpp"
#include "vedem/run/plot.hpp"

using namespace vedem;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

using testing::TempDir;

// Burgers sweeps at 20, 30, 40 C, 13 frequencies 0.1-100 Hz each, 0.5 % / 0.1 deg of scatter, in
// the given modulus column (Gstar_Pa or Estar_Pa).
std::string burgers_csv(const std::string& column) {
  const GKModel m = GKModel::burgers(7.47e7, 2.53e6, 1.87e6, 1.87e6);
  std::string csv = "material,T_C,freq_Hz," + column + ",phase_deg\n";
  int k = 0;
  for (double T : {20.0, 30.0, 40.0}) {
    const double log10_aT = -8.0 * (T - 30.0) / (100.0 + T - 30.0);
    for (int i = 0; i <= 12; ++i, ++k) {
      const double f = std::pow(10.0, -1.0 + 3.0 * i / 12.0);
      const double wr = omega_from_hz(f) * std::pow(10.0, log10_aT);
      csv += "mix," + format_value(T) + "," + format_value(f) + "," +
             format_value(m.modulus_abs_Pa(wr) * (1.0 + 0.005 * std::sin(7.3 * k))) + "," +
             format_value(m.phase_deg(wr) + 0.1 * std::cos(5.1 * k)) + "\n";
    }
  }
  return csv;
}

struct Outputs {
  std::string stdout_text, report, plot_script;  // plot_script empty without gnuplot
};

// vedem diagnose on dir/data.csv (Burgers baseline, Tref 30 C) into dir/out.
Outputs run_program(const TempDir& d, const std::string& column) {
  testing::write(d.file("data.csv"), burgers_csv(column));
  const bool plots = gnuplot_png_terminal().has_value();
  const std::string cmd = testing::vedem_program() + " diagnose --data " + d.file("data.csv") +
                          " --material mix --model burgers --tref 30 --out " + d.file("out") +
                          (plots ? "" : " --no-plots") + " >" + d.file("stdout.txt") + " 2>" +
                          d.file("stderr.txt");
  const int rc = testing::sh(cmd);
  INFO(io::read_text_file(d.file("stderr.txt")));
  REQUIRE(rc == 0);
  Outputs o;
  o.stdout_text = io::read_text_file(d.file("stdout.txt"));
  o.report = io::read_text_file(d.file("out") + "/report.md");
  if (plots) o.plot_script = io::read_text_file(d.file("out") + "/diagnose_plots.gp");
  return o;
}

// The stdout line that starts (after its indent) with prefix.
std::string line_starting(const std::string& text, const std::string& prefix) {
  std::size_t at = text.find("\n  " + prefix);
  if (at == std::string::npos) return "";
  at += 3;
  return text.substr(at, text.find('\n', at) - at);
}

}  // namespace

TEST_CASE("vedem diagnose: axial-only data are |E*| in stdout, report.md and plot labels",
          "[commands][diagnose][axial]") {
  TempDir d("diag_axial_labels");
  const Outputs o = run_program(d, "Estar_Pa");
  INFO(o.stdout_text);
  for (const char* p : {"noise (", "baseline ", "extended "}) {
    const std::string l = line_starting(o.stdout_text, p);
    INFO(p);
    CHECK_THAT(l, Contains("|E*|"));
    CHECK_THAT(l, !Contains("G*"));
  }
  INFO(o.report);
  CHECK_THAT(o.report, Contains("% in |E*|"));
  CHECK_THAT(o.report, Contains("mean error of abs(E*) (%)"));
  CHECK_THAT(o.report, Contains("mean |E*| error %"));
  CHECK_THAT(o.report, !Contains("|G*|"));
  CHECK_THAT(o.report, !Contains("abs(G*)"));
  if (!o.plot_script.empty()) {
    CHECK_THAT(o.plot_script, Contains("set ylabel '|E*| / b_T (Pa)'"));
    CHECK_THAT(o.plot_script, Contains("set xlabel '|E*| / b_T (Pa)'"));
    CHECK_THAT(o.plot_script, Contains("set ylabel '|E*| (%)'"));
    CHECK_THAT(o.plot_script, Contains("eq 'axial'"));  // the axial rows are the ones drawn
    CHECK_THAT(o.plot_script, !Contains("|G*|"));
  }
}

TEST_CASE("vedem diagnose: shear data stay |G*|", "[commands][diagnose][axial]") {
  TempDir d("diag_shear_labels");
  const Outputs o = run_program(d, "Gstar_Pa");
  INFO(o.stdout_text);
  for (const char* p : {"noise (", "baseline ", "extended "}) {
    const std::string l = line_starting(o.stdout_text, p);
    INFO(p);
    CHECK_THAT(l, Contains("|G*|"));
    CHECK_THAT(l, !Contains("E*"));
  }
  CHECK_THAT(o.report, Contains("% in |G*|"));
  CHECK_THAT(o.report, Contains("mean error of abs(G*) (%)"));
  CHECK_THAT(o.report, !Contains("|E*|"));
  if (!o.plot_script.empty()) {
    CHECK_THAT(o.plot_script, Contains("set ylabel '|G*| / b_T (Pa)'"));
    CHECK_THAT(o.plot_script, Contains("eq 'shear'"));
    CHECK_THAT(o.plot_script, !Contains("|E*|"));
  }
}
