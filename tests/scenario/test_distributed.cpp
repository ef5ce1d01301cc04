// Work distribution of `vedem simulate`: the same sweep serial, on 2 threads and on 2 MPI ranks
// (mpirun -n 2 --oversubscribe, allowed to run as root) gives the same results; an ensemble
// ([specimen] seeds) reports mean, standard deviation and range per frequency. The MPI case is
// skipped (with a warning) when vedem was built without MPI or mpirun is missing.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "vedem/io/atomic_file.hpp"
#include "vedem/scenario/work_queue.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string vedem_program() {
  const fs::path p = fs::read_symlink("/proc/self/exe").parent_path() / "vedem";
  return fs::exists(p) ? p.string() : std::string();
}

int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

json summary(const fs::path& out) { return json::parse(vedem::io::read_text_file((out / "summary.json").string())); }

// Every result of b equals a's to 1e-12 relative: each item is deterministic and independent, and
// results travel as JSON text with round-trip doubles, so the process or thread that computed an
// item cannot change it (1e-12 leaves room only for non-associative library reductions).
void same_results(const json& a, const json& b, const std::string& mod) {
  REQUIRE(a["results"].size() == b["results"].size());
  for (std::size_t i = 0; i < a["results"].size(); ++i) {
    const json &x = a["results"][i], &y = b["results"][i];
    CHECK(x["freq_Hz"] == y["freq_Hz"]);
    CHECK(x.value("seed", 0) == y.value("seed", 0));
    CHECK(std::abs(y[mod].get<double>() / x[mod].get<double>() - 1.0) <= 1e-12);
    CHECK(std::abs(y["phase_deg"].get<double>() - x["phase_deg"].get<double>()) <=
          1e-12 * std::abs(x["phase_deg"].get<double>()));
  }
}

std::string mat() { return std::string(VEDEM_SOURCE_DIR) + "/examples/materials/seed002_M-0_30C_gk.toml"; }

}  // namespace

TEST_CASE("vedem simulate: serial, 2 threads and 2 MPI ranks give the same sweep and ensemble", "[cli][mpi]") {
  const std::string vedem = vedem_program();
  if (vedem.empty()) {
    WARN("vedem is not built in this build directory: test skipped");
    return;
  }
  const fs::path dir = fs::temp_directory_path() / ("vedem_test_mpi_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // An ensemble of 3 random specimens x 5 frequencies (frequency domain, exact steady state).
  const std::string sc = (dir / "ens.toml").string();
  vedem::io::write_file_atomic(
      sc, "[specimen]\nkind = \"random\"\nparticles = 120\ndiameter_m = 1.6e-3\nheight_m = 0.8e-3\npacking_fraction = 0.5\n"
          "diameter_min_m = 1.6e-4\ndiameter_max_m = 2.4e-4\nseeds = [11, 12, 13]\n[material]\nfile = \"" +
              mat() + "\"\n[test]\nkind = \"dsr\"\nfreq_Hz = [0.01, 0.1, 1.0, 10.0, 100.0]\ntemp_C = 30.0\n"
                      "[integrator]\nkind = \"frequency\"\n");
  const std::string q = " --quiet >" + (dir / "log.txt").string() + " 2>&1";
  REQUIRE(sh(vedem + " simulate " + sc + " --out " + (dir / "serial").string() + q) == 0);
  REQUIRE(sh(vedem + " simulate " + sc + " --out " + (dir / "threads").string() + " --threads 2" + q) == 0);
  const json s = summary(dir / "serial"), t = summary(dir / "threads");
  same_results(s, t, "Gstar_Pa");
  CHECK(t["work"]["threads"] == 2);

  // The ensemble: one row per frequency over the 3 specimens, checked against the results.
  REQUIRE(s["results"].size() == 15);
  const json& pts = s["ensemble"]["points"];
  REQUIRE(pts.size() == 5);
  for (std::size_t q5 = 0; q5 < 5; ++q5) {
    double g[3], sum = 0.0;
    for (int k = 0; k < 3; ++k) {
      g[k] = s["results"][k * 5 + q5]["Gstar_Pa"];
      CHECK(s["results"][k * 5 + q5]["seed"] == 11 + k);
      sum += g[k];
    }
    const double mean = sum / 3.0;
    double ss = 0.0;
    for (double x : g) ss += (x - mean) * (x - mean);
    const json& G = pts[q5]["Gstar_Pa"];
    CHECK(pts[q5]["specimens"] == 3);
    // Sums of three numbers in another order: round-off only.
    CHECK(G["mean"].get<double>() == Approx(mean).epsilon(1e-14));
    CHECK(G["std"].get<double>() == Approx(std::sqrt(ss / 2.0)).epsilon(1e-10));
    CHECK(G["min"].get<double>() == std::min({g[0], g[1], g[2]}));
    CHECK(G["max"].get<double>() == std::max({g[0], g[1], g[2]}));
    CHECK(G["std"].get<double>() > 0.0);  // different specimens differ
    CHECK(pts[q5].contains("delta_for_macro"));
  }
  CHECK(fs::exists(dir / "serial" / "ensemble.csv"));

  if (!vedem::mpi_built() || sh("command -v mpirun >/dev/null 2>&1") != 0) {
    WARN("vedem is built without MPI (or mpirun is missing): the 2-rank run is skipped");
    fs::remove_all(dir);
    return;
  }
  const std::string mpirun =
      // Open MPI keeps some memory to the end: under the sanitizers leak reports would fail the run.
      "ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0 "
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 "
      "mpirun --oversubscribe --allow-run-as-root -n 2 ";
  REQUIRE(sh(mpirun + vedem + " simulate " + sc + " --out " + (dir / "mpi").string() + q) == 0);
  const json m = summary(dir / "mpi");
  CHECK(m["work"]["ranks"] == 2);
  same_results(s, m, "Gstar_Pa");
  // Both ranks computed items (dynamic hand-out: rank 1 asks first, rank 0's thread takes the next).
  int on_rank1 = 0;
  for (const auto& e : fs::directory_iterator(dir / "mpi" / "items"))
    on_rank1 += json::parse(vedem::io::read_text_file(e.path().string()))["rank"] == 1;
  CHECK(on_rank1 > 0);
  CHECK(on_rank1 < 15);
  // The ensemble figures from results equal to 1e-12: mean, min, max to 1e-12 relative; the
  // standard deviation, a difference of nearly equal numbers, to 1e-12 of the mean.
  const json &ps = s["ensemble"]["points"], &pm = m["ensemble"]["points"];
  REQUIRE(ps.size() == pm.size());
  for (std::size_t k = 0; k < ps.size(); ++k)
    for (const char* key : {"Gstar_Pa", "phase_deg", "delta_for_macro"}) {
      const json &a = ps[k][key], &b = pm[k][key];
      const double mean = a["mean"].get<double>();
      for (const char* st : {"mean", "min", "max"})
        CHECK(std::abs(b[st].get<double>() / a[st].get<double>() - 1.0) <= 1e-12);
      CHECK(std::abs(b["std"].get<double>() - a["std"].get<double>()) <= 1e-12 * std::abs(mean));
    }
  fs::remove_all(dir);
}
