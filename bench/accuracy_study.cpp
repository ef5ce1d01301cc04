// Benchmark: error against the frequency-domain answer vs wall time, CVODE (rtol sweep) and
// explicit Verlet (step sweep), on one DSR point of the small cubic specimen (2.4 x 1.2 mm, seed
// 002 M-0 at 30 C, real masses). Writes OUT/accuracy_study_<f>Hz.csv, .json and, when gnuplot is
// installed, .png (default OUT: bench/results).
//   bench_accuracy_study [OUT] [freq_Hz]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "../verification/experiment/cases.hpp"
#include "vedem/experiment/plate_tests.hpp"
#include "vedem/integrate/cvode_integrator.hpp"
#include "vedem/integrate/explicit_integrator.hpp"
#include "vedem/run/integrator_factory.hpp"

using namespace vedem;

namespace {
struct Row {
  std::string integrator;
  double setting;                       // rtol (cvode) or safety factor (explicit)
  double dphase_deg, dmodulus, wall_s;  // vs the frequency-domain answer
  long steps;
  double ref_dphase_deg, ref_dmodulus;  // vs the converged time-domain reference
};
}  // namespace

int main(int argc, char** argv) {
  const std::string out = argc > 1 ? argv[1] : "bench/results";
  const double f = argc > 2 ? std::atof(argv[2]) : 100.0;
  char tag_buf[32];
  std::snprintf(tag_buf, sizeof tag_buf, "%gHz", f);
  const std::string tag = tag_buf;
  const DemSystem sys(verification::small_cubic(2.4e-3, 1.2e-3),
                      verification::uniform(verification::m0_30C()), SystemOptions{});
  DynamicTestOptions opt;
  opt.strain = 5e-5;
  const FrequencyPoint exact = frequency_point_exact(sys, f, true);
  std::cerr << "accuracy study: " << sys.state_size() << " states, " << f << " Hz, exact |G*| "
            << exact.modulus_Pa << " Pa, phase " << exact.phase_deg << " deg (" << exact.wall_s
            << " s)\n";
  // A converged time-domain reference (CVODE, rtol 1e-10): the difference between it and the
  // frequency-domain answer is the reading floor (start-up transient left in the cycles read),
  // common to every integrator; errors "vs reference" isolate the integration error.
  CvodeOptions ref_base;
  ref_base.rtol = 1e-10;
  const CvodeOptions ref_o = scales_for_plate_test(sys, opt.strain, ref_base);
  const FrequencyPoint ref = frequency_point_time(sys, f, opt, cvode_factory(ref_o));
  std::fprintf(
      stderr,
      "  reading floor (reference vs exact): phase %+.3e deg, |G*| %+.3e (%ld steps, %.2f s)\n",
      ref.phase_deg - exact.phase_deg, ref.modulus_Pa / exact.modulus_Pa - 1.0, ref.summary.steps,
      ref.wall_s);
  std::vector<Row> rows;
  auto record = [&](const std::string& name, double setting, const FrequencyPoint& p) {
    rows.push_back({name, setting, p.phase_deg - exact.phase_deg,
                    p.modulus_Pa / exact.modulus_Pa - 1.0, p.wall_s, p.summary.steps,
                    p.phase_deg - ref.phase_deg, p.modulus_Pa / ref.modulus_Pa - 1.0});
    const Row& r = rows.back();
    std::fprintf(stderr,
                 "  %-8s %-8g vs exact: dphase %+.3e deg d|G*| %+.3e; vs reference: %+.3e deg "
                 "%+.3e; %8ld steps %8.3f s\n",
                 name.c_str(), setting, r.dphase_deg, r.dmodulus, r.ref_dphase_deg, r.ref_dmodulus,
                 r.steps, r.wall_s);
  };
  for (double rtol : {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8}) {
    CvodeOptions base;
    base.rtol = rtol;
    const CvodeOptions o = scales_for_plate_test(sys, opt.strain, base);
    record("cvode", rtol, frequency_point_time(sys, f, opt, cvode_factory(o)));
  }
  for (double safety : {0.9, 0.45, 0.225}) {
    ExplicitOptions eo;
    eo.safety = safety;
    record("explicit", safety, frequency_point_time(sys, f, opt, explicit_factory(eo)));
  }
  const std::string csv = out + "/accuracy_study_" + tag + ".csv";
  {
    std::ofstream o(csv);
    o << "integrator,setting,abs_phase_error_deg,abs_modulus_error_rel,steps,wall_s,abs_phase_"
         "error_vs_ref_deg,"
         "abs_modulus_error_vs_ref_rel\n";
    for (const Row& r : rows)
      o << r.integrator << "," << r.setting << "," << std::abs(r.dphase_deg) << ","
        << std::abs(r.dmodulus) << "," << r.steps << "," << r.wall_s << ","
        << std::abs(r.ref_dphase_deg) << "," << std::abs(r.ref_dmodulus) << "\n";
  }
  {
    std::ofstream o(out + "/accuracy_study_" + tag + ".json");
    o << "{\n  \"freq_Hz\": " << f << ",\n  \"states\": " << sys.state_size()
      << ",\n  \"exact_Gstar_Pa\": " << exact.modulus_Pa
      << ",\n  \"exact_phase_deg\": " << exact.phase_deg
      << ",\n  \"reading_floor_phase_deg\": " << ref.phase_deg - exact.phase_deg
      << ",\n  \"reading_floor_modulus_rel\": " << ref.modulus_Pa / exact.modulus_Pa - 1.0
      << ",\n  \"runs\": [\n";
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      o << "    {\"integrator\": \"" << r.integrator << "\", \"setting\": " << r.setting
        << ", \"phase_error_deg\": " << r.dphase_deg << ", \"modulus_error_rel\": " << r.dmodulus
        << ", \"phase_error_vs_reference_deg\": " << r.ref_dphase_deg
        << ", \"modulus_error_vs_reference_rel\": " << r.ref_dmodulus << ", \"steps\": " << r.steps
        << ", \"wall_s\": " << r.wall_s << "}" << (i + 1 < rows.size() ? "," : "") << "\n";
    }
    o << "  ]\n}\n";
  }
  const std::string gp = out + "/accuracy_study_" + tag + ".gp";
  {
    std::ofstream o(gp);
    o << "set terminal pngcairo size 900,600\nset output '" << out << "/accuracy_study_" << tag
      << ".png'\n"
      << "set datafile separator ','\nset logscale xy\nset grid\nset key top right\n"
      << "set xlabel 'wall time per frequency point [s]'\nset ylabel '|phase error| vs converged "
         "reference [deg]'\n"
      << "set title 'DSR point at " << f << " Hz, " << sys.state_size()
      << " states: error vs cost'\n"
      << "plot '" << csv
      << "' using (strcol(1) eq 'cvode' ? $6 : 1/0):7 with linespoints pt 7 title 'CVODE (rtol "
         "1e-3..1e-8)', \\\n"
      << "     '" << csv
      << "' using (strcol(1) eq 'explicit' ? $6 : 1/0):7 with linespoints pt 5 title 'explicit "
         "Verlet (safety 0.9..0.225)'\n";
  }
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    if (std::system(("gnuplot " + gp).c_str()) != 0)
      std::cerr << "gnuplot failed on " << gp << "\n";
  } else {
    std::cerr << "gnuplot not installed: no plot\n";
  }
  std::cerr << "wrote " << csv << "\n";
  return 0;
}
