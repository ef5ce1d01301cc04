// `mpirun -n 2 vedem bench` spreads the CVODE points over the ranks and rank 0 writes the same
// bench.json as the serial run: every non-timing figure of the cvode section (modulus, phase,
// errors, CVODE's counters) equal. Settings: the quick cvode section (1 and 100 Hz) on the
// 500-particle quick specimen (smaller random packings of this cell size do not relax; about a
// minute under load). Tagged [mpi]: it fails when vedem is built without MPI or mpirun is missing,
// and a build without MPI leaves it out of CTest. The cvode_sweep section (31 points, 300
// particles) runs under mpirun -n 2 when vedem is built with MPI (mpirun missing then fails),
// serially otherwise: every point there, steady, within the accuracy criterion, the ranks recorded.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "program.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/run/work_queue.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// The integer counters of two runs of the same point (steps, RHS evaluations, factorizations,
// Newton iterations and failures, the last order) and the solver names: equal. wall_s differs by
// nature, and last_step_s, a floating-point step size, is left out.
bool same_counts(const json& a, const json& b) {
  for (const char* key :
       {"integrator", "linear_solver", "steps", "rhs_evals", "jac_evals", "factorizations",
        "newton_iters", "newton_conv_fails", "error_test_fails", "last_order"})
    if (a.at(key) != b.at(key)) return false;
  return true;
}

using vedem::testing::sh;
using vedem::testing::vedem_program;

json bench_json(const fs::path& out) {
  return json::parse(vedem::io::read_text_file((out / "bench.json").string()));
}

// Each point is deterministic and travels as JSON text with round-trip doubles, so the rank that
// computed it cannot change it: equal to 1e-12 relative (room only for library reductions whose
// order could depend on threads).
bool close(double a, double b) {
  return std::abs(a - b) <= 1e-12 * std::max(std::abs(a), std::abs(b));
}

}  // namespace

TEST_CASE("vedem bench under mpirun -n 2 writes the serial run's CVODE results", "[mpi]") {
  const std::string vedem = vedem_program();
  vedem::testing::require_mpi();
  const fs::path dir =
      fs::temp_directory_path() / ("vedem_bench_mpi_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string args = " --quiet bench --quick --sections cvode --out ";
  // One BLAS thread on both sides: a rank bound to one core gets one OpenBLAS thread, a serial
  // run two, and the threaded products round differently (measured: |G*| 1e-12 apart, the same
  // counters). The comparison is of the work queue, not of the BLAS.
  const std::string blas_env = "OPENBLAS_NUM_THREADS=1 ";
  REQUIRE(sh(blas_env + vedem + args + (dir / "serial").string() + " > /dev/null") == 0);
  const std::string mpi_env = blas_env +
                              "ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0 "
                              "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
                              "OMPI_MCA_rmaps_base_oversubscribe=1 ";
  REQUIRE(sh(mpi_env + "mpirun --oversubscribe --allow-run-as-root -n 2 " + vedem + args +
             (dir / "mpi").string() + " > /dev/null") == 0);
  const json a = bench_json(dir / "serial"), b = bench_json(dir / "mpi");
  CHECK(a["status"] == "complete");
  CHECK(b["status"] == "complete");
  CHECK(a["ranks"] == 1);
  CHECK(b["ranks"] == 2);
  CHECK(a["specimen"]["particles"] == b["specimen"]["particles"]);
  const json &pa = a["sections"]["cvode"]["condensed"], &pb = b["sections"]["cvode"]["condensed"];
  REQUIRE(pa.size() == 2);
  REQUIRE(pb.size() == pa.size());
  std::set<int> ranks;
  for (std::size_t k = 0; k < pa.size(); ++k) {
    INFO("point " << k);
    CHECK(pa[k]["freq_Hz"] == pb[k]["freq_Hz"]);
    CHECK(same_counts(pa[k]["counters"], pb[k]["counters"]));
    CHECK(pa[k]["steady"] == pb[k]["steady"]);
    for (const char* key : {"Gstar_Pa", "phase_deg"})
      CHECK(close(pa[k][key].get<double>(), pb[k][key].get<double>()));
    // The errors are differences of nearly equal numbers: compared on the scale of what they
    // differ from (the phase in degrees, the relative modulus 1).
    CHECK(
        std::abs(pa[k]["phase_error_deg"].get<double>() - pb[k]["phase_error_deg"].get<double>()) <=
        1e-12 * std::abs(pa[k]["phase_deg"].get<double>()));
    CHECK(std::abs(pa[k]["modulus_error_rel"].get<double>() -
                   pb[k]["modulus_error_rel"].get<double>()) <= 1e-12);
    ranks.insert(pb[k]["rank"].get<int>());
  }
  // Two points, two workers (rank 0's compute thread and rank 1): the points went to both.
  CHECK(ranks.size() == 2);
  // rank 0 alone ran the rest of the section: the KLU comparison is there and the same.
  const json &ka = a["sections"]["cvode"]["klu_full_500_particles_1Hz"],
             &kb = b["sections"]["cvode"]["klu_full_500_particles_1Hz"];
  CHECK(same_counts(ka["klu"]["counters"], kb["klu"]["counters"]));
  CHECK(close(ka["klu"]["Gstar_Pa"].get<double>(), kb["klu"]["Gstar_Pa"].get<double>()));
  fs::remove_all(dir);
}

TEST_CASE("vedem bench cvode_sweep measures 31 CVODE points over the ranks") {
  const std::string vedem = vedem_program();
  const fs::path dir =
      fs::temp_directory_path() / ("vedem_bench_sweep_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  // 300 particles: 31 points in about 11 s (Release) on one process.
  const std::string args = " --quiet bench --sections cvode_sweep --particles 300 --out " +
                           dir.string() + " > /dev/null";
  // On 2 ranks when vedem is built with MPI (then mpirun must be there), serially otherwise.
  const bool mpi = vedem::mpi_built();
  if (mpi) vedem::testing::require_mpi();
  const std::string mpi_env =
      "ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0 "
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
      "OMPI_MCA_rmaps_base_oversubscribe=1 ";
  REQUIRE(sh(mpi ? mpi_env + "mpirun --oversubscribe --allow-run-as-root -n 2 " + vedem + args
                 : vedem + args) == 0);
  const json b = bench_json(dir);
  CHECK(b["status"] == "complete");
  const json& s = b["sections"]["cvode_sweep"];
  const json& p = s["points"];
  REQUIRE(p.size() == 31);
  CHECK(p.front()["freq_Hz"].get<double>() == Approx(0.01).epsilon(1e-12));
  CHECK(p.back()["freq_Hz"].get<double>() == Approx(100.0).epsilon(1e-12));
  long steps = 0;
  double worst = 0.0;
  std::set<int> ranks;
  for (const json& q : p) {
    INFO(q["freq_Hz"].get<double>() << " Hz");
    CHECK(q["steady"] == true);
    steps += q["counters"]["steps"].get<long>();
    worst = std::max(worst, std::abs(q["phase_error_deg"].get<double>()));
    ranks.insert(q["rank"].get<int>());
  }
  CHECK(s["total_steps"].get<long>() == steps);
  CHECK(s["max_abs_phase_error_deg"].get<double>() == worst);
  // rtol 1e-6 gives about 2e-3 deg on this specimen; the benchmark's accuracy criterion is 0.05
  // deg.
  CHECK(worst <= 0.05);
  CHECK(s["target_met"].get<bool>() == (s["sweep_wall_s"].get<double>() < 300.0));
  CHECK(s["ranks"].get<int>() == (mpi ? 2 : 1));
  CHECK(static_cast<int>(ranks.size()) == (mpi ? 2 : 1));
  fs::remove_all(dir);
}
