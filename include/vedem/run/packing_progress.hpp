// vedem run: the PackingMonitor (specimen/laguerre_packing.hpp) the commands that build random
// specimens (specimen, simulate) give the packing: a progress line through `progress` every
// `every_s` of wall time (and at each new phase), and a stop when `stop_requested` says so (the
// flag SIGINT / SIGTERM set). Either function may be empty.
#pragma once

#include <functional>
#include <string>

#include "vedem/specimen/laguerre_packing.hpp"

namespace vedem {

// Lines read "<head>building the random specimen: <phase> <done> of <total> <unit> (<t> s)".
PackingMonitor packing_progress_monitor(std::function<void(const std::string&)> progress,
                                        std::function<bool()> stop_requested, std::string head,
                                        double every_s = 5.0);

}  // namespace vedem
