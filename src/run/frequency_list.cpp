// parse_frequency_spec (run/frequency_list.hpp).
#include "vedem/run/frequency_list.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"

namespace vedem {

namespace {

std::string trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t')) --b;
  return std::string(s.substr(a, b - a));
}

// The whole string as a double, else false.
bool to_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno != ERANGE;
}

std::vector<std::string> split(std::string_view s, char sep) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i) {
    if (i == s.size() || s[i] == sep) {
      parts.push_back(trim(s.substr(start, i - start)));
      start = i + 1;
    }
  }
  return parts;
}

// The angular frequency 2 pi f of every result must be finite (no inf is ever written).
bool omega_finite(double f_Hz) { return std::isfinite(2.0 * kPi * f_Hz); }

}  // namespace

std::vector<double> parse_frequency_spec(std::string_view text, const std::string& option) {
  const std::string head = option + " = \"" + std::string(text) + "\": ";
  if (trim(text).empty()) throw Error(head + "must be a list of frequencies (0.1,1,10) or LO:HI:N");

  if (text.find(':') != std::string_view::npos) {
    const auto parts = split(text, ':');
    if (parts.size() != 3)
      throw Error(head + "LO:HI:N needs exactly three fields separated by ':', has " +
                  std::to_string(parts.size()));
    double lo = 0, hi = 0, nd = 0;
    if (!to_double(parts[0], lo) || !(lo > 0.0) || !std::isfinite(lo))
      throw Error(head + "LO = \"" + parts[0] + "\" must be a positive finite frequency in Hz");
    if (!to_double(parts[1], hi) || !(hi > 0.0) || !std::isfinite(hi))
      throw Error(head + "HI = \"" + parts[1] + "\" must be a positive finite frequency in Hz");
    if (!omega_finite(hi))
      throw Error(head + "HI = " + format_value(hi) +
                  " Hz gives an angular frequency 2 pi f that is not finite (at most about 2.9e307 "
                  "Hz)");
    if (!(lo < hi))
      throw Error(head + "LO = " + format_value(lo) +
                  " must be less than HI = " + format_value(hi));
    if (!to_double(parts[2], nd) || nd != std::floor(nd) || nd > 1e7)
      throw Error(head + "N = \"" + parts[2] + "\" must be a whole number of points");
    if (nd < 2)
      throw Error(head + "N = " + parts[2] + " must be at least 2 (LO and HI are both included)");
    return log_spaced(lo, hi, static_cast<int>(nd));
  }

  const auto parts = split(text, ',');
  std::vector<double> f;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    double v = 0;
    if (!to_double(parts[i], v) || !(v > 0.0) || !std::isfinite(v))
      throw Error(head + "item " + std::to_string(i + 1) + " \"" + parts[i] +
                  "\" must be a positive finite frequency in Hz");
    if (!omega_finite(v))
      throw Error(head + "item " + std::to_string(i + 1) + " = " + format_value(v) +
                  " Hz gives an angular frequency 2 pi f that is not finite (at most about 2.9e307 "
                  "Hz)");
    f.push_back(v);
  }
  return f;
}

}  // namespace vedem
