// Tests of core/text_encoding.hpp: the UTF-8 rules every text reader applies.
#include <catch2/catch.hpp>
#include <string>

#include "vedem/core/error.hpp"
#include "vedem/core/text_encoding.hpp"

using namespace vedem;

namespace {
std::string error_of(const std::string& text) {
  try {
    require_utf8(text, "f.txt");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("require_utf8 accepts well-formed UTF-8 and names the first bad byte",
          "[core][encoding]") {
  CHECK(error_of("plain ASCII\nsecond line\n").empty());
  CHECK(error_of("\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80").empty());  // e acute, euro, an emoji
  CHECK(error_of("").empty());

  // A Latin-1 byte, a lone continuation byte, a truncated sequence, an overlong form, a UTF-16
  // surrogate and a code point above U+10FFFF: each refused at its line and byte column.
  CHECK_THROWS_AS(require_utf8("a\n\xE9", "f.txt"), Error);
  CHECK(error_of("ab\ncd\xE9").find("f.txt:2:3: byte 0xE9") != std::string::npos);
  CHECK(error_of("\x80").find("f.txt:1:1: byte 0x80") != std::string::npos);
  CHECK(error_of("x\xE2\x82").find("f.txt:1:2: byte 0xE2") != std::string::npos);
  CHECK(error_of("\xC0\xAF").find("byte 0xC0") != std::string::npos);
  CHECK(error_of("\xE0\x80\xAF").find("byte 0xE0") != std::string::npos);
  CHECK(error_of("\xED\xA0\x80").find("byte 0xED") != std::string::npos);
  CHECK(error_of("\xF4\x90\x80\x80").find("byte 0xF4") != std::string::npos);

  // first_line shifts the line numbers (readers that check one line at a time).
  try {
    require_utf8("\xE9", "s.txt", 7);
    FAIL("not refused");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("s.txt:7:1:") != std::string::npos);
  }
}

TEST_CASE("decode_utf8_text drops one leading byte-order mark and nothing else",
          "[core][encoding]") {
  CHECK(decode_utf8_text("\xEF\xBB\xBF"
                         "a,b",
                         "f") == "a,b");
  CHECK(decode_utf8_text("a,b", "f") == "a,b");
  CHECK(decode_utf8_text("x\xEF\xBB\xBF", "f") == "x\xEF\xBB\xBF");  // U+FEFF inside is kept
  CHECK(strip_utf8_bom("\xEF\xBB") == "\xEF\xBB");                   // a partial mark is not one
  CHECK_THROWS_AS(decode_utf8_text("\xEF\xBB\xBF\xE9", "f"), Error);
}
