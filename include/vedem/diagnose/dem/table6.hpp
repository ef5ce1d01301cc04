// vedem::diagnose::dem Table 6 rows: the errors of the macroscopic laws and of their DEM against
// the data, per measured temperature and over all points, side by side (the layout of seed 002's
// Table 6): per row the macro baseline (law vs data), DEM baseline (DEM vs data), macro extended,
// DEM extended and, with an aggregate-phase run, the DEM aggregate phase. Each cell is a seed 002
// error summary (mean relative |X*| %, phase %, phase deg).
#pragma once

#include <optional>
#include <vector>

#include "vedem/calibrate/fit_errors.hpp"
#include "vedem/diagnose/dem/law_run.hpp"

namespace vedem::diagnose::dem {

struct Table6Row {
  double T_C = 0.0;  // unused in the "all" row
  calibrate::ErrorSummary macro_baseline, dem_baseline, macro_extended, dem_extended;
  std::optional<calibrate::ErrorSummary> dem_aggregate;  // with an aggregate-phase run
};

struct Table6 {
  std::vector<Table6Row> rows;  // one per temperature group the runs share, in their order
  Table6Row all;                // over every point
};

// The runs' per_temperature entries row by row (as many rows as the shortest of them has);
// aggregate may be null.
Table6 table6(const DemLawRun& baseline, const DemLawRun& extended,
              const DemLawRun* aggregate = nullptr);

}  // namespace vedem::diagnose::dem
