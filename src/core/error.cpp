#include "vedem/core/error.hpp"

#include <cmath>
#include <cstdio>

namespace vedem {

std::string format_value(double value) {
  char buf[40];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, value);
    if (std::strtod(buf, nullptr) == value) break;
  }
  return buf;
}

namespace {
[[noreturn]] void fail(std::string_view name, double value, std::string_view rule) {
  throw Error(std::string(name) + " = " + format_value(value) + " must be " + std::string(rule));
}
}  // namespace

void require_positive_finite(std::string_view name, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) fail(name, value, "positive and finite");
}

void require_finite(std::string_view name, double value) {
  if (!std::isfinite(value)) fail(name, value, "finite");
}

void require_non_negative_finite(std::string_view name, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) fail(name, value, "non-negative and finite");
}

}  // namespace vedem
