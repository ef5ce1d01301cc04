// vedem wall-clock timing: elapsed seconds of the monotonic clock, for summaries and progress.
#pragma once

#include <chrono>

namespace vedem {

// Seconds elapsed on std::chrono::steady_clock since t0.
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace vedem
