// Benchmark program: the same run as `vedem bench` (commands/bench.hpp), for the reference
// results: seed 002's 3642-particle specimen, CVODE vs explicit vs frequency domain, linear
// solvers, 1e4 s creep, 31-point sweep, scaling. Writes OUT/bench.json (default OUT: bench/results,
// file bench/results/bench.json).
//   bench_seed002_bench [OUT] [--quick] [--sections a,b,...] [--scaling-particles n1,n2,...]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string>

#include "vedem/commands/bench.hpp"
#include "vedem/core/error.hpp"

int main(int argc, char** argv) {
  vedem::BenchOptions o;
  o.out_dir = "bench/results";
  auto split = [](const char* s) {
    std::vector<std::string> v;
    std::stringstream ss(s);
    for (std::string t; std::getline(ss, t, ',');) v.push_back(t);
    return v;
  };
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick"))
      o.quick = true;
    else if (!std::strcmp(argv[i], "--sections") && i + 1 < argc)
      o.sections = split(argv[++i]);
    else if (!std::strcmp(argv[i], "--scaling-particles") && i + 1 < argc)
      for (const auto& t : split(argv[++i])) o.scaling_particles.push_back(std::atoi(t.c_str()));
    else if (argv[i][0] != '-')
      o.out_dir = argv[i];
    else {
      std::fprintf(stderr,
                   "usage: bench_seed002_bench [OUT] [--quick] [--sections a,b] "
                   "[--scaling-particles n1,n2]\n");
      return 2;
    }
  }
  o.progress = [](const std::string& line) { std::cout << line << std::endl; };
  try {
    const vedem::BenchRun run = vedem::run_bench(o);
    std::cout << "done in " << run.wall_s << " s; " << o.out_dir << "/bench.json" << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "bench_seed002_bench: error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
