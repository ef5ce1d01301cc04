// `vedem bench --out DIR` follows the output-directory rule (run/output_dir.hpp): a DIR holding a
// previous bench (its summary.json, or a bench.json alone) is refused unless --overwrite, with
// OutputDir's message; --overwrite replaces only what the old run listed; a bench that fails
// leaves nothing new. Each run is the frequency section on a 300-particle specimen (under a
// second).
#include <catch2/catch.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "diagnose_test_files.hpp"
#include "vedem/commands/bench.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/run/output_dir.hpp"

using namespace vedem;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

using testing::TempDir;
using testing::write;

BenchOptions quick_bench(const std::string& out) {
  BenchOptions o;
  o.quick = true;
  o.out_dir = out;
  o.sections = {"frequency"};
  o.specimen_particles = 300;
  return o;
}

std::string error_of(const BenchOptions& o) {
  try {
    run_bench(o);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("vedem bench: a previous run in --out is refused without --overwrite",
          "[commands][bench][outdir]") {
  TempDir d("bench_outdir");
  const std::string out = d.file("out");
  BenchOptions o = quick_bench(out);
  run_bench(o);
  REQUIRE(fs::exists(out + "/bench.json"));
  REQUIRE(holds_vedem_run(out));
  const std::vector<std::string> listed = summary_listed_files(out + "/summary.json");
  REQUIRE(listed.size() == 1);
  CHECK(fs::path(listed[0]).filename() == "bench.json");
  const std::string first = io::read_text_file(out + "/bench.json");

  const std::string e = error_of(o);
  CHECK_THAT(e, Contains("--out = \"" + out + "\" holds the outputs of a previous vedem run"));
  CHECK_THAT(e, Contains("vedem bench"));
  CHECK_THAT(e, Contains("--overwrite"));
  CHECK(io::read_text_file(out + "/bench.json") == first);  // untouched

  // --overwrite replaces the listed bench.json and keeps a file vedem did not write.
  write(out + "/notes.txt", "mine");
  o.overwrite = true;
  run_bench(o);
  CHECK(io::read_text_file(out + "/bench.json") != first);  // a new run (new timings, wall_s)
  CHECK(io::read_text_file(out + "/notes.txt") == "mine");
  CHECK(nlohmann::json::parse(io::read_text_file(out + "/bench.json"))["status"] == "complete");
}

TEST_CASE("vedem bench: a bench.json without summary.json is a previous run too",
          "[commands][bench][outdir]") {
  TempDir d("bench_outdir_bare");
  const std::string out = d.file("out");
  fs::create_directories(out);
  write(out + "/bench.json", "{\"status\": \"running\"}\n");
  BenchOptions o = quick_bench(out);
  const std::string e = error_of(o);
  CHECK_THAT(e, Contains("--out = \"" + out + "\" holds the outputs of a previous vedem run (" +
                         out + "/bench.json)"));
  CHECK_THAT(e, Contains("--overwrite"));
  CHECK(io::read_text_file(out + "/bench.json") == "{\"status\": \"running\"}\n");
  CHECK(!fs::exists(out + "/summary.json"));
  o.overwrite = true;
  run_bench(o);
  CHECK(nlohmann::json::parse(io::read_text_file(out + "/bench.json"))["status"] == "complete");
  CHECK(holds_vedem_run(out));
}

TEST_CASE("vedem bench: a bench that fails leaves nothing new", "[commands][bench][outdir]") {
  TempDir d("bench_outdir_fail");
  const std::string out = d.file("out");
  // summary.json as a non-empty directory: the bench runs and writes bench.json after its section,
  // then cannot write its summary and fails; what it wrote must go, the foreign files stay.
  fs::create_directories(out + "/summary.json");
  write(out + "/summary.json/keep.txt", "mine");
  const std::string e = error_of(quick_bench(out));
  CHECK_THAT(e, Contains("summary.json"));
  CHECK(!fs::exists(out + "/bench.json"));
  CHECK(io::read_text_file(out + "/summary.json/keep.txt") == "mine");
  std::size_t entries = 0;
  for (const auto& it : fs::directory_iterator(out)) {
    INFO(it.path().string());
    ++entries;
  }
  CHECK(entries == 1);  // summary.json/ alone: no temporary or partial file left
}
