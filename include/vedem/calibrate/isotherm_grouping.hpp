// vedem::calibrate isotherm grouping: measured temperatures (a lab's average temperature per
// frequency, e.g. 21.0 to 21.4 C for a 21 C test) grouped into isotherms.
// Rule (a chain of neighbours): the distinct temperatures are sorted, and each one closer than
// `tolerance_C` to the previous one joins that one's isotherm; a gap of tolerance_C or more starts
// a new isotherm. An isotherm whose temperatures span more than 2 tolerance_C (a long chain of
// close temperatures, i.e. no clear test temperature) is refused, naming its temperatures.
// Each isotherm is labelled by the mean temperature of its points (each point counted once);
// an isotherm of one distinct temperature is labelled by exactly that temperature, so data at
// exact test temperatures are unchanged. tolerance_C = 0: every distinct temperature is one
// isotherm. Units: C.
#pragma once

#include <string>
#include <vector>

#include "vedem/calibrate/dataset.hpp"

namespace vedem::calibrate {

struct IsothermGroup {
  double label_C = 0.0;  // the mean temperature of the isotherm's points
  double T_min_C = 0.0, T_max_C = 0.0;
  int n_points = 0;
};

struct IsothermGrouping {
  std::vector<IsothermGroup> groups;   // ascending
  std::vector<double> label_of_point;  // per input temperature, its isotherm's label
  bool merged() const;                 // some isotherm holds more than one distinct temperature
};

// Throws vedem::Error for a negative or non-finite tolerance ("`what` = value must be ...") and for
// an isotherm spanning more than 2 tolerance_C (naming `source` and the temperatures).
IsothermGrouping group_isotherms(const std::vector<double>& T_C, double tolerance_C,
                                 const std::string& source = "",
                                 const std::string& what = "temp_tolerance_C");

// The data with each point's T_C replaced by its isotherm's label, grouped per material and
// modulus kind (unchanged for data at exact temperatures).
Dataset at_isotherm_labels(const Dataset& data, double tolerance_C,
                           const std::string& what = "temp_tolerance_C");

}  // namespace vedem::calibrate
