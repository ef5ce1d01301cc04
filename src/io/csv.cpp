#include "vedem/io/csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>

#include "vedem/core/error.hpp"
#include "vedem/core/text_encoding.hpp"
#include "vedem/io/atomic_file.hpp"

namespace vedem::io {

namespace {

std::string trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return std::string(s.substr(a, b - a));
}

std::string where(const std::string& source, std::size_t line) {
  return source + ":" + std::to_string(line) + ": ";
}

// Splits one line into fields; quotes may not span lines (measured-data files never need that).
std::vector<std::string> split_line(std::string_view line, const std::string& source,
                                    std::size_t lineno) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false, was_quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          cur += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        cur += c;
      }
    } else if (c == '"') {
      if (!trim(cur).empty())
        throw Error(where(source, lineno) + "a quote inside an unquoted field (column " +
                    std::to_string(out.size() + 1) + ")");
      cur.clear();
      quoted = was_quoted = true;
    } else if (c == ',') {
      out.push_back(was_quoted ? cur : trim(cur));
      cur.clear();
      was_quoted = false;
    } else if (was_quoted) {
      if (c != ' ' && c != '\t' && c != '\r')
        throw Error(where(source, lineno) + "text after a closing quote (column " +
                    std::to_string(out.size() + 1) + ")");
    } else {
      cur += c;
    }
  }
  if (quoted) throw Error(where(source, lineno) + "unterminated quote");
  out.push_back(was_quoted ? cur : trim(cur));
  return out;
}

}  // namespace

std::optional<std::size_t> CsvTable::column(std::string_view name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  return std::nullopt;
}

CsvTable parse_csv(std::string_view text_in, const std::string& source) {
  const std::string_view text = strip_utf8_bom(text_in);
  require_utf8(text, source);
  CsvTable t;
  t.source = source;
  std::size_t lineno = 0, pos = 0;
  bool have_header = false;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view raw = text.substr(pos, end - pos);
    ++lineno;
    pos = end + 1;
    const std::string line = trim(raw);
    if (line.empty() || line[0] == '#') {
      if (end == text.size()) break;
      continue;
    }
    auto fields = split_line(raw, source, lineno);
    if (!have_header) {
      std::set<std::string> seen;
      for (std::size_t i = 0; i < fields.size(); ++i) {
        if (fields[i].empty())
          throw Error(where(source, lineno) + "header column " + std::to_string(i + 1) +
                      " has no name");
        if (!seen.insert(fields[i]).second)
          throw Error(where(source, lineno) + "header names column '" + fields[i] + "' twice");
      }
      t.header = std::move(fields);
      t.header_line = lineno;
      have_header = true;
    } else {
      if (fields.size() != t.header.size())
        throw Error(where(source, lineno) + "row has " + std::to_string(fields.size()) +
                    " fields but the header (line " + std::to_string(t.header_line) + ") has " +
                    std::to_string(t.header.size()));
      t.rows.push_back(CsvRow{lineno, std::move(fields)});
    }
    if (end == text.size()) break;
  }
  if (!have_header) throw Error(source + ": no header row (the file is empty or all comments)");
  return t;
}

CsvTable read_csv_file(const std::string& path) { return parse_csv(read_text_file(path), path); }

std::optional<double> parse_finite_double(std::string_view field) {
  if (field.empty()) return std::nullopt;
  // Decimal notation only: strtod would also take hexadecimal ("0x10" = 16), "inf" and "nan".
  if (field.find_first_not_of("0123456789+-.eE") != std::string_view::npos) return std::nullopt;
  const std::string s(field);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return std::nullopt;
  if (errno == ERANGE && std::abs(v) > 1.0) return std::nullopt;  // overflow
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}

std::string csv_field(std::string_view text) {
  if (text.find_first_of(",\"#\n\r") == std::string_view::npos) return std::string(text);
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

std::string csv_number(double value) { return format_value(value); }

}  // namespace vedem::io
