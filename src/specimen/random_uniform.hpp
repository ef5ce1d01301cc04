// Private: a portable uniform random number on [0, 1) from std::mt19937_64.
// The engine's output sequence is fixed by the C++ standard; the mapping below is ours (the top 53
// bits scaled by 2^-53), so specimens do not depend on the standard library's distributions.
#pragma once

#include <cstdint>
#include <limits>
#include <random>

namespace vedem::specimen_detail {

// u = (engine() >> 11) * 2^-53, uniform on [0, 1) with 53 random bits.
inline double uniform01(std::mt19937_64& engine) {
  return static_cast<double>(engine() >> 11) * (1.0 / 9007199254740992.0);
}

// Uniform integer on [0, n) for n >= 1 by rejection (no modulo bias).
inline std::uint64_t uniform_index(std::mt19937_64& engine, std::uint64_t n) {
  const std::uint64_t limit =
      std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
  std::uint64_t value = engine();
  while (value >= limit) value = engine();
  return value % n;
}

}  // namespace vedem::specimen_detail
