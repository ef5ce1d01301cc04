// vedem::calibrate measured data files: what `vedem fit --data` and `vedem diagnose --data` read.
//   a path:  the data CSV (dataset.hpp) or one AMPT summary file (ampt_summary.hpp), told apart by
//            the first line ("Test Information" starts an AMPT summary);
//   a glob:  '*' and '?' in the last path component (e.g. 'DIR/*_Sum.csv', quoted so that vedem
//            expands it): every matching regular file in that directory, sorted; all must be AMPT
//            summaries. No match is an error naming the pattern.
#pragma once

#include <string>
#include <vector>

#include "vedem/calibrate/dataset.hpp"

namespace vedem::calibrate {

bool is_glob(const std::string& spec);

// The matching files, sorted; throws vedem::Error when the directory cannot be listed or nothing
// matches.
std::vector<std::string> expand_glob(const std::string& pattern);

// `description` (when given) is set for AMPT summaries (materials and replicates, and where their
// names came from) and left alone for a data CSV.
Dataset read_measured_data(const std::string& spec, std::string* description = nullptr);

}  // namespace vedem::calibrate
