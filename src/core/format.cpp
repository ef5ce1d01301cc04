#include "vedem/core/format.hpp"

#include <algorithm>
#include <cstdio>

namespace vedem {

std::string format_significant(double value, int digits) {
  char b[48];
  std::snprintf(b, sizeof b, "%.*g", std::clamp(digits, 1, 17), value);
  return b;
}

}  // namespace vedem
