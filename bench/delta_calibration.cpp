// Benchmark/report: the calibrated delta (delta_calibration.hpp) of seed 002's M-0 law at 30 C
// on the cubic-array cylinder and on seed 002's 3642-particle Laguerre specimen, for alpha = 0.2
// .. 1, with rigid plates (frequency independent by the identity; checked at 1 and 10 Hz).
// Writes OUT/delta_calibration.json (default OUT: bench/results).
//   bench_delta_calibration [OUT] [--quick]   (--quick: the cubic specimen only)
#include "vedem/experiment/delta_calibration.hpp"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "../verification/experiment/cases.hpp"
#include "vedem/specimen/laguerre_packing.hpp"

using namespace vedem;

int main(int argc, char** argv) {
  std::string out = "bench/results";
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0)
      quick = true;
    else
      out = argv[i];
  }
  const GKModel law = verification::m0_30C();
  struct Case {
    std::string name;
    Specimen specimen;
  };
  std::vector<Case> cases;
  cases.push_back({"cubic array 4 x 2 mm, r = 0.2 mm", verification::small_cubic()});
  if (!quick)
    cases.push_back({"seed 002 Laguerre, 3642 particles, 8 x 2 mm",
                     make_laguerre_packing(RandomPackingOptions{})});
  std::ofstream json(out + "/delta_calibration.json");
  json << "{\n  \"law\": \"seed 002 M-0 at 30 C (9-element GK)\",\n  \"plates\": \"rigid\",\n  "
          "\"cases\": [\n";
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    std::fprintf(stderr, "%s (%zu particles)\n", c.name.c_str(), c.specimen.particles.size());
    json << "    {\"specimen\": \"" << c.name
         << "\", \"particles\": " << c.specimen.particles.size() << ", \"runs\": [\n";
    const std::vector<double> alphas{0.2, 0.4, 0.6, 0.8, 1.0};
    for (std::size_t i = 0; i < alphas.size(); ++i) {
      const DeltaCalibration d =
          calibrate_delta(c.specimen, law, alphas[i], SystemOptions{}, {1.0, 10.0});
      std::fprintf(stderr,
                   "  alpha %.1f: delta %.4f (spread %.1e, phase difference %.1e deg, %.1f s)\n",
                   alphas[i], d.delta, d.spread, d.max_phase_difference_deg, d.wall_s);
      json << "      {\"alpha\": " << alphas[i] << ", \"delta\": " << d.delta
           << ", \"spread\": " << d.spread
           << ", \"max_phase_difference_deg\": " << d.max_phase_difference_deg
           << ", \"wall_s\": " << d.wall_s << "}" << (i + 1 < alphas.size() ? "," : "") << "\n";
    }
    json << "    ]}" << (k + 1 < cases.size() ? "," : "") << "\n";
  }
  json << "  ]\n}\n";
  std::fprintf(stderr, "wrote %s/delta_calibration.json\n", out.c_str());
  return 0;
}
