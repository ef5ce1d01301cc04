// packing_progress_monitor (run/packing_progress.hpp).
#include "vedem/run/packing_progress.hpp"

#include <memory>
#include <utility>

#include "vedem/core/format.hpp"

namespace vedem {

namespace {

const char* unit_of(const std::string& phase) {
  if (phase == "placement") return "particles placed";
  if (phase == "relaxation") return "FIRE steps (the cap)";
  if (phase == "tessellation") return "cells";
  return "facets";
}

}  // namespace

PackingMonitor packing_progress_monitor(std::function<void(const std::string&)> progress,
                                        std::function<bool()> stop_requested, std::string head,
                                        double every_s) {
  // A line every every_s, and at a new phase once a line was printed (a long build); a build
  // shorter than every_s prints nothing.
  auto last_line_s = std::make_shared<double>(0.0);
  auto printed = std::make_shared<bool>(false);
  auto last_phase = std::make_shared<std::string>();
  return [progress = std::move(progress), stop = std::move(stop_requested), head = std::move(head),
          every_s, last_line_s, printed, last_phase](const PackingProgress& p) -> bool {
    const bool due = p.wall_s - *last_line_s >= every_s;
    if (progress && (due || (*printed && p.phase != *last_phase))) {
      progress(head + "building the random specimen: " + p.phase + " " + std::to_string(p.done) +
               " of " + std::to_string(p.total) + " " + unit_of(p.phase) + " (" +
               format_significant(p.wall_s, 3) + " s)");
      *last_line_s = p.wall_s;
      *printed = true;
    }
    *last_phase = p.phase;
    return stop && stop();
  };
}

}  // namespace vedem
