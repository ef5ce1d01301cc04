// vedem simulate with [integrator] linear_solver = "amg": the frequency domain (multigrid
// preconditioner) and CVODE (multigrid CG on the condensed system) give the direct solvers'
// answers, and summary.json says which solver ran.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "scratch_files.hpp"
#include "vedem/commands/simulate.hpp"
#include "vedem/scenario/scenario.hpp"

using namespace vedem;

namespace {

// A small cubic array (1.6 x 0.8 mm, r = 0.1 mm spheres) with a Burgers law, DSR at 0.1 and 10 Hz.
// The cubic array has zero-energy modes (counter-rotating neighbours), which the frequency
// domain's preconditioner must cope with.
nlohmann::json run_dsr(const std::filesystem::path& d, const std::string& name,
                       const std::string& integrator) {
  testing::write(d / "burgers.toml",
                 "[model]\nkind = \"burgers\"\nEm_Pa = 7.47e7\nCm_Pa_s = 2.53e6\n"
                 "kelvin = [ { E_Pa = 1.87e6, C_Pa_s = 1.87e6 } ]\n"
                 "[shift]\nkind = \"none\"\nTref_C = 30.0\n");
  const auto path = d / (name + ".toml");
  testing::write(path,
                 "[specimen]\nkind = \"cubic\"\ndiameter_m = 1.6e-3\nheight_m = 0.8e-3\n"
                 "radius_m = 1e-4\n[material]\nfile = \"burgers.toml\"\ndelta = 2.0\nalpha = 1.0\n"
                 "[test]\nkind = \"dsr\"\nfreq_Hz = [0.1, 10.0]\nstrain = 5e-5\ntemp_C = 30.0\n"
                 "[integrator]\n" +
                     integrator + "\n");
  SimulateOptions o;
  o.out_dir = (d / name).string();
  return run_simulation(read_scenario(path.string()), o).summary;
}

}  // namespace

TEST_CASE("simulate with linear_solver = \"amg\" gives the direct solvers' answers",
          "[commands][simulate]") {
  const auto d = testing::fresh_dir("simulate_amg");
  const auto fd = run_dsr(d, "fd", "kind = \"frequency\"");
  const auto fa = run_dsr(d, "fa", "kind = \"frequency\"\nlinear_solver = \"amg\"");
  const auto cd = run_dsr(d, "cd", "kind = \"cvode\"\nlinear_solver = \"direct\"");
  const auto ca = run_dsr(d, "ca", "kind = \"cvode\"\nlinear_solver = \"amg\"");
  CHECK(fa["inputs"]["integrator"]["linear_solver"] == "amg");
  CHECK(ca["inputs"]["integrator"]["linear_solver"] == "amg");
  for (std::size_t k = 0; k < 2; ++k) {
    const auto &a = fa["results"][k], &b = fd["results"][k];
    // Both GMRES runs stop at the scaled residual 1e-12.
    CHECK(std::abs(a["phase_deg"].get<double>() - b["phase_deg"].get<double>()) <= 1e-8);
    CHECK(std::abs(a["Gstar_Pa"].get<double>() / b["Gstar_Pa"].get<double>() - 1) <= 1e-10);
    // CVODE at rtol 1e-6, against the exact answer: on this array the amg run takes another
    // sequence of steps than the direct one (CG leaves the zero-energy modes, which only M/gamma
    // holds, less converged than a factor does), so the two differ by about the integration error
    // itself (measured: direct -1.5e-4 / -5.6e-5 deg, amg -4.9e-5 / +1.9e-4 deg at 0.1 / 10 Hz;
    // |G*| within 5e-6). Both must stay within 1e-3 deg and 1e-5 (1/50 and 1/100 of the 0.05 deg
    // and 1e-3 accuracy target; four and two times the largest error measured here).
    for (const auto* run : {&cd, &ca}) {
      const auto& p = (*run)["results"][k];
      CHECK(std::abs(p["phase_deg"].get<double>() - b["phase_deg"].get<double>()) <= 1e-3);
      CHECK(std::abs(p["Gstar_Pa"].get<double>() / b["Gstar_Pa"].get<double>() - 1) <= 1e-5);
    }
    const auto& p = ca["results"][k];
    CHECK(p["counters"]["linear_solver"] == "amg");
    CHECK(p["counters"]["linear_iterations"].get<long>() > 0);
  }
}
