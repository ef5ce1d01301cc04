// vedem::io CSV tables: the comma-separated text that measured data and point-by-point outputs use.
// A header row names the columns; lines whose first non-blank character is '#' are comments and
// blank lines are skipped; fields are trimmed of surrounding blanks and may be double-quoted
// ("" inside quotes is one quote). Every row keeps its 1-based line number for error messages.
// Values carry whatever units their column names say (vedem uses SI suffixes: _Pa, _Hz, _C ...).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vedem::io {

struct CsvRow {
  std::size_t line = 0;  // 1-based line in the source text
  std::vector<std::string> fields;
};

struct CsvTable {
  std::string source;  // file name (or a label) used in error messages
  std::size_t header_line = 0;
  std::vector<std::string> header;
  std::vector<CsvRow> rows;

  // Index of a column, or std::nullopt when the header lacks it.
  std::optional<std::size_t> column(std::string_view name) const;
};

// Parses CSV text (UTF-8; a leading byte-order mark is dropped, core/text_encoding.hpp). Throws
// vedem::Error ("<source>:<line>: ...") for an empty table, an empty or duplicated column name, an
// unterminated quote, or a row whose field count differs from the header.
CsvTable parse_csv(std::string_view text, const std::string& source);
CsvTable read_csv_file(const std::string& path);

// The whole field as a finite double in decimal notation (leading/trailing blanks already trimmed),
// else std::nullopt: "1e3" and "-2.5" parse, "1e3x", "", "nan", "inf" and hexadecimal "0x10" do
// not.
std::optional<double> parse_finite_double(std::string_view field);

// A field for writing: quoted (with "" for ") when it holds a comma, quote, '#' or newline.
std::string csv_field(std::string_view text);
// A double in shortest round-trip form (vedem::format_value).
std::string csv_number(double value);

}  // namespace vedem::io
