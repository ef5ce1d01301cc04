// vedem checkpoint files: a TestCheckpoint (experiment/plate_tests.hpp: the full state y of a
// time-domain plate test at simulated time t_s [s], where the test stands, what it has read and
// the integrator counters) on disk, for `vedem simulate --resume`.
// Layout: the line "vedem-checkpoint 1", one line of JSON (item id, test, t_s, next, scheduled,
// history, samples, counters; doubles in shortest round-trip form), then the state as
// little-endian IEEE 754 doubles: 8 bytes of count, then the values. Written atomically.
#pragma once

#include <string>

#include "vedem/experiment/plate_tests.hpp"

namespace vedem {

struct CheckpointFile {
  std::string item;  // the work item it belongs to (simulate.hpp item ids)
  TestCheckpoint state;
};

void write_checkpoint_file(const std::string& path, const CheckpointFile& checkpoint);
// Throws vedem::Error naming the path and what is wrong (not a checkpoint, truncated, bad field).
CheckpointFile read_checkpoint_file(const std::string& path);

}  // namespace vedem
