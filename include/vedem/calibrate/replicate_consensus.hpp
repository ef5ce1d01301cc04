// vedem::calibrate::consensus_outliers: the replicate that the other replicates outvote.
// Where three or more replicates were measured at one temperature, a replicate is the odd one
// out there when it agrees with none of the others while at least two of the others agree with
// each other. Agreement of a pair (a, b) uses the offsets of replicate_analysis (replicates.hpp),
// each against the reference replicate:
//   |log10 factor_a - log10 factor_b| <= log10(1 + tolerance_pct / 100)
//   and |phase_offset_a - phase_offset_b| <= phase_tolerance_deg
// (the reference has factor 1 and offset 0). A replicate is an outlier of the material when it is
// the odd one out at every temperature with three or more replicates (at least one): then the
// same specimen is at fault everywhere, and a calibration that must stand for the material (an
// MSCR prediction) leaves it out at all temperatures rather than scaling the others onto it.
// With two replicates nothing can be outvoted: the list is empty.
#pragma once

#include <string>
#include <vector>

#include "vedem/calibrate/replicates.hpp"

namespace vedem::calibrate {

struct ReplicateOutlier {
  int rep = 0;
  std::vector<double> T_C;  // the temperatures where it was outvoted
  // Its modulus over the mean of the others, min and max over those temperatures.
  double factor_min = 1.0, factor_max = 1.0;
  std::string text;  // one line: which replicate, where, by how much
};

std::vector<ReplicateOutlier> consensus_outliers(const ReplicateReport& report);

}  // namespace vedem::calibrate
