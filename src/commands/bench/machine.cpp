// The machine a bench runs on, its load and its memory (context.hpp; peak_rss_bytes and
// reset_peak_rss of commands/bench.hpp).
#include <sys/utsname.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include "commands/bench/context.hpp"

namespace vedem {

namespace {

// The value after the first ':' of the first line of `path` that starts with `key` ("" if none).
std::string first_line_with(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(key, 0) == 0) {
      const auto p = line.find(':');
      std::string v = p == std::string::npos ? line : line.substr(p + 1);
      v.erase(0, v.find_first_not_of(" \t"));
      return v;
    }
  return "";
}

}  // namespace

double peak_rss_bytes() {
  const std::string v = first_line_with("/proc/self/status", "VmHWM");
  return v.empty() ? -1.0 : std::atof(v.c_str()) * 1024.0;  // "123 kB"
}

void reset_peak_rss() {
  std::ofstream o("/proc/self/clear_refs");
  if (o) o << "5";
}

namespace bench {

double load1() {
  double l[3] = {-1.0, -1.0, -1.0};
  return getloadavg(l, 3) > 0 ? l[0] : -1.0;
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// Shared libraries mapped into this process whose file name names a BLAS or LAPACK.
std::vector<std::string> linked_blas() {
  std::set<std::string> libs;
  std::ifstream in("/proc/self/maps");
  for (std::string line; std::getline(in, line);) {
    const auto p = line.find('/');
    if (p == std::string::npos) continue;
    const std::string path = line.substr(p);
    const std::string name = std::filesystem::path(path).filename().string();
    if (name.find("blas") != std::string::npos || name.find("lapack") != std::string::npos)
      libs.insert(path);
  }
  return {libs.begin(), libs.end()};
}

json machine_json() {
  json m;
  m["cpu"] = first_line_with("/proc/cpuinfo", "model name");
  m["hardware_threads"] = std::thread::hardware_concurrency();
  m["memory_total"] = first_line_with("/proc/meminfo", "MemTotal");
  utsname u{};
  if (uname(&u) == 0) m["os"] = std::string(u.sysname) + " " + u.release + " " + u.machine;
  m["blas_libraries"] = linked_blas();
  const char* nt = std::getenv("OPENBLAS_NUM_THREADS");
  m["OPENBLAS_NUM_THREADS"] = nt ? nt : "unset";
  const char* omp =
      std::getenv("OMP_THREAD_LIMIT");  // the vedem program sets 1 (apps/vedem/main.cpp)
  m["OMP_THREAD_LIMIT"] = omp ? omp : "unset";
  m["compiler"] = std::string("GCC ") + __VERSION__;
  return m;
}

std::string load_tag() { return " (load " + fmt("%.2f", load1()) + ")"; }

}  // namespace bench

}  // namespace vedem
