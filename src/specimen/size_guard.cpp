#include "vedem/specimen/size_guard.hpp"

#include <unistd.h>

#include <cmath>
#include <limits>

#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"

namespace vedem {

double estimated_cubic_particles(const CubicArrayOptions& o) {
  const double spacing = 2.0 * o.radius_m;
  const double nz = std::floor(o.height_m / spacing * (1.0 + 1e-10));
  const double rl = std::max(0.0, (0.5 * o.diameter_m - o.radius_m) / spacing);
  return nz * kPi * (rl + 0.5) * (rl + 0.5);
}

double estimated_specimen_bytes(double particles) {
  return particles *
         (static_cast<double>(sizeof(Particle)) + 4.0 * static_cast<double>(sizeof(Bond)));
}

std::uint64_t physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return 0;
  return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page);
}

void require_specimen_fits(double particles, double max_particles, const std::string& what) {
  // Particle indices are int throughout the specimen and the system.
  const double index_limit = static_cast<double>(std::numeric_limits<int>::max());
  const double bytes = estimated_specimen_bytes(particles);
  const double memory = static_cast<double>(physical_memory_bytes());
  std::string rule;
  if (!(particles <= index_limit))
    rule = "more than the particle index holds (" + format_significant(index_limit, 4) + ")";
  else if (particles > max_particles)
    rule = "more than the limit of " + format_significant(max_particles, 4) + " particles";
  else if (memory > 0.0 && bytes > memory)
    rule = "more memory than this machine has (" + format_significant(memory / 1e9, 3) + " GB)";
  if (rule.empty()) return;
  throw Error(what + " gives about " + format_significant(particles, 3) + " particles (" +
              format_significant(bytes / 1e9, 3) + " GB for the specimen alone): " + rule +
              "; refused before building anything");
}

}  // namespace vedem
