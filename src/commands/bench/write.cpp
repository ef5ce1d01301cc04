// DIR/bench.json of `vedem bench` (context.hpp).
#include <filesystem>

#include "commands/bench/context.hpp"
#include "vedem/io/atomic_file.hpp"

namespace vedem::bench {

void write_bench_json(const std::string& out_dir, const json& report) {
  io::write_file_atomic((std::filesystem::path(out_dir) / "bench.json").string(),
                        report.dump(2) + "\n");
}

}  // namespace vedem::bench
