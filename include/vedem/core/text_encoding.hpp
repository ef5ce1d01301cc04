// vedem text input: every text file vedem reads (CSV data, TOML scenarios and materials, specimen
// files, JSON) is UTF-8, optionally starting with the byte-order mark EF BB BF, which is dropped.
// Any other encoding (a Latin-1 "e acute" is the single byte E9, not valid UTF-8) is refused with
// the file, line and column of the first bad byte, so that nothing misread reaches a result.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace vedem {

// `text` without a leading UTF-8 byte-order mark.
std::string_view strip_utf8_bom(std::string_view text);

// Throws vedem::Error "<source>:<line>:<column>: byte 0xE9 is not UTF-8 ..." at the first byte
// sequence that is not well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, at most
// U+10FFFF). Lines and columns are 1-based (the column counts bytes); `first_line` is the line
// number of the first line of `text`, for a reader that checks one line at a time.
void require_utf8(std::string_view text, const std::string& source, std::size_t first_line = 1);

// strip_utf8_bom, then require_utf8: the text as vedem reads it.
std::string decode_utf8_text(std::string_view bytes, const std::string& source);

}  // namespace vedem
