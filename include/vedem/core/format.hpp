// vedem number formatting for reports and progress lines: a double with a given number of
// significant digits ("%.<digits>g"), e.g. format_significant(0.012345, 3) = "0.0123".
// (format_value in error.hpp gives the shortest text that reads back exactly, for messages.)
#pragma once

#include <string>

namespace vedem {

// digits in 1..17.
std::string format_significant(double value, int digits);

}  // namespace vedem
