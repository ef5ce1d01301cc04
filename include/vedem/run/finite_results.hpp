// vedem run: the guard that no NaN or inf is ever written as a result. A command checks each
// result file's content before writing it; a non-finite number is an error naming the file and
// where in it the number arose (the JSON key path, or the CSV line and column).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace vedem {

// The key path of the first non-finite number in j ("points[3].omega_rad_s"), or "" when every
// number is finite. Works for nlohmann::json and nlohmann::ordered_json.
std::string first_non_finite(const nlohmann::json& j);
std::string first_non_finite(const nlohmann::ordered_json& j);

// Throws vedem::Error "<file>: <key path> = <value> is not finite: no NaN or inf is written as a
// result" for the first non-finite number in j.
void require_finite_json(const nlohmann::json& j, const std::string& file);
void require_finite_json(const nlohmann::ordered_json& j, const std::string& file);

// The same for CSV text (a header line, then rows): a field that reads as nan or inf (any case,
// any sign) is an error naming the file, the line and the column's header name.
void require_finite_csv(const std::string& csv_text, const std::string& file);

}  // namespace vedem
