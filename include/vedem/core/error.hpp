// vedem::Error, the one exception type of the library, and the input checks that raise it.
// Every message names what was checked (a parameter, key, file or line), the offending value and
// the rule it broke, e.g. "Em_Pa = -3 must be positive and finite".
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace vedem {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Shortest round-trip text for a double (17 significant digits at most, no trailing zeros).
std::string format_value(double value);

// Throws Error("<name> = <value> must be positive and finite") unless 0 < value < inf.
void require_positive_finite(std::string_view name, double value);
// Throws unless value is finite (any sign).
void require_finite(std::string_view name, double value);
// Throws unless 0 <= value < inf.
void require_non_negative_finite(std::string_view name, double value);

}  // namespace vedem
