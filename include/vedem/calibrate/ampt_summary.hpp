// vedem::calibrate AMPT summary files: the per-test summary export of an asphalt mixture
// performance tester (dynamic modulus, AASHTO T 378 / T 342), read as axial rows of a Dataset.
// Accepted layout (UTF-8, comma-separated; fields trimmed, optionally double-quoted; trailing empty
// fields and blank lines ignored):
//   Test Information,                       a section title: a line whose first field is the
//   Key,Value                               section name (any case) and whose other fields are
//   ...                                     empty; then "Key,Value" lines (at most 2 non-empty
//   Specimen information,                   fields, a key at most once per section)
//   Specimen ID,S1                          required (any case): the replicate
//   ...
//   Test results summary,
//   <label>,25 Hz,10 Hz,...,0.1 Hz          the frequency header: >= 3 columns "<number> Hz",
//                                           distinct, positive
//   Dynamic modulus (MPa),v1,...            required rows, one value per frequency column
//   Phase angle (Degrees),p1,...            (degrees, in (0, 90]; up to 180 kept as
//                                           inertia-affected, as in the data CSV)
//   Average temperature (C),T1,...          the measured temperature at each frequency
//   <other rows>                            ignored (e.g. strains, standard errors)
// The three sections appear once each, in this order, and nothing precedes the first.
// Rows: |E*| = MPa x 1e6 Pa, omega = 2 pi f, T_C per frequency; one replicate per specimen ID
// (numbered 1, 2, ... in order of first appearance over the files, sorted by path); the material
// is the Test Information value of "Material" or else "Mix ID" (any case), and when a file gives
// neither, the common prefix of all the files' stems, cut at its last '_', '-' or ' ' (e.g.
// "MixA_S1_4C_Sum" and "MixA_S2_21C_Sum" give "MixA"). Anything else is refused with file:line
// and the rule.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "vedem/calibrate/dataset.hpp"

namespace vedem::calibrate {

// True when the text's first non-blank line is the "Test Information" section title.
bool is_ampt_summary(std::string_view text);

// Reads the files (sorted by path) into one Dataset (source = `source`). `description`, when given,
// says where each material name and replicate came from.
Dataset read_ampt_summaries(const std::vector<std::string>& paths, const std::string& source,
                            std::string* description = nullptr);

}  // namespace vedem::calibrate
