// Private: the poll of a random packing's PackingMonitor (laguerre_packing.hpp). Each call is
// cheap (a clock read); the monitor itself runs at the start of a phase and then at most every
// kPackingPollEvery_s of wall time. A monitor returning true makes the poll throw PackingStopped.
#pragma once

#include <chrono>
#include <string>

#include "vedem/specimen/laguerre_packing.hpp"

namespace vedem::specimen_detail {

class PackingPoll {
 public:
  PackingPoll() = default;
  explicit PackingPoll(const PackingMonitor* monitor)
      : monitor_(monitor && *monitor ? monitor : nullptr) {}

  // Calls the monitor when `phase` is new or kPackingPollEvery_s has passed since the last call.
  void operator()(const char* phase, long long done, long long total) {
    if (!monitor_) return;
    const auto now = std::chrono::steady_clock::now();
    if (phase_ == phase && std::chrono::duration<double>(now - last_).count() < kPackingPollEvery_s)
      return;
    phase_ = phase;
    last_ = now;
    PackingProgress p;
    p.phase = phase;
    p.done = done;
    p.total = total;
    p.wall_s = std::chrono::duration<double>(now - start_).count();
    if ((*monitor_)(p))
      throw PackingStopped("random packing stopped on request during " + p.phase + " (" +
                           std::to_string(done) + " of " + std::to_string(total) + ", after " +
                           std::to_string(p.wall_s) + " s)");
  }

 private:
  const PackingMonitor* monitor_ = nullptr;
  std::string phase_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_ = start_;
};

}  // namespace vedem::specimen_detail
