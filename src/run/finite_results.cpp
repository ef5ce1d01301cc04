// The finite-results guard (run/finite_results.hpp).
#include "vedem/run/finite_results.hpp"

#include <cctype>
#include <cmath>
#include <string_view>
#include <vector>

#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"

namespace vedem {

namespace {

template <class Json>
bool find_non_finite(const Json& j, std::string& path, double& value) {
  if (j.is_number_float()) {
    value = j.template get<double>();
    return !std::isfinite(value);
  }
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      std::string sub = path.empty() ? it.key() : path + "." + it.key();
      if (find_non_finite(it.value(), sub, value)) {
        path = sub;
        return true;
      }
    }
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) {
      std::string sub = path + "[" + std::to_string(i) + "]";
      if (find_non_finite(j[i], sub, value)) {
        path = sub;
        return true;
      }
    }
  }
  return false;
}

template <class Json>
void require_finite(const Json& j, const std::string& file) {
  std::string path;
  double value = 0;
  if (find_non_finite(j, path, value))
    throw Error(file + ": " + (path.empty() ? std::string("the value") : path) + " = " +
                format_value(value) + " is not finite: no NaN or inf is written as a result");
}

// "nan", "-inf", "+Infinity", "NaN(123)", ... as strtod and printf spell them.
bool non_finite_field(std::string_view f) {
  while (!f.empty() && (f.front() == ' ' || f.front() == '"')) f.remove_prefix(1);
  while (!f.empty() && (f.back() == ' ' || f.back() == '"' || f.back() == '\r')) f.remove_suffix(1);
  if (!f.empty() && (f.front() == '-' || f.front() == '+')) f.remove_prefix(1);
  if (f.size() < 3) return false;
  std::string head;
  for (std::size_t i = 0; i < 3; ++i)
    head += static_cast<char>(std::tolower(static_cast<unsigned char>(f[i])));
  if (head == "nan") return f.size() == 3 || f[3] == '(';
  if (head != "inf") return false;
  std::string rest;
  for (char c : f) rest += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return rest == "inf" || rest == "infinity";
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  bool quoted = false;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i < line.size() && line[i] == '"') quoted = !quoted;
    if (i == line.size() || (line[i] == ',' && !quoted)) {
      out.push_back(line.substr(start, i - start));
      start = i + 1;
    }
  }
  return out;
}

}  // namespace

std::string first_non_finite(const nlohmann::json& j) {
  std::string path;
  double value = 0;
  return find_non_finite(j, path, value) ? (path.empty() ? std::string("(the value)") : path)
                                         : std::string();
}

std::string first_non_finite(const nlohmann::ordered_json& j) {
  std::string path;
  double value = 0;
  return find_non_finite(j, path, value) ? (path.empty() ? std::string("(the value)") : path)
                                         : std::string();
}

void require_finite_json(const nlohmann::json& j, const std::string& file) {
  require_finite(j, file);
}

void require_finite_json(const nlohmann::ordered_json& j, const std::string& file) {
  require_finite(j, file);
}

void require_finite_csv(const std::string& csv_text, const std::string& file) {
  const std::string_view text(csv_text);
  std::vector<std::string_view> header;
  std::size_t line_no = 0, start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(start, end - start);
    ++line_no;
    const auto fields = split_fields(line);
    if (line_no == 1) header = fields;
    for (std::size_t c = 0; c < fields.size(); ++c) {
      if (line_no == 1 || !non_finite_field(fields[c])) continue;
      const std::string column =
          c < header.size() ? std::string(header[c]) : "column " + std::to_string(c + 1);
      throw Error(file + ":" + std::to_string(line_no) + ": " + column + " = " +
                  std::string(fields[c]) + " is not finite: no NaN or inf is written as a result");
    }
    start = end + 1;
  }
}

}  // namespace vedem
