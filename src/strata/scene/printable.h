// Text from the input (JSON keys and strings, file names, usemtl names, bytes echoed by the JSON
// parser) made safe to print inside the one-line error message: control characters (a newline in a
// key would split the line; ESC would drive the terminal) and bytes that are not valid UTF-8 become
// visible escapes (\n, \t, \x1b, \u0085). Everything else, including backslashes, is kept, so
// applying it twice changes nothing.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace strata {

inline std::string printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  auto hex = [&out](unsigned value, const char* format) {
    char buffer[12];
    std::snprintf(buffer, sizeof buffer, format, value);
    out += buffer;
  };
  for (size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) {
      if (c == '\n')
        out += "\\n";
      else if (c == '\r')
        out += "\\r";
      else if (c == '\t')
        out += "\\t";
      else if (c < 0x20 || c == 0x7f)
        hex(c, "\\x%02x");
      else
        out += static_cast<char>(c);
      ++i;
      continue;
    }
    // A UTF-8 sequence: the lead byte gives its length; reject overlong forms, surrogates and
    // code points beyond U+10FFFF (RFC 3629), byte by byte.
    const size_t length = c >= 0xc2 && c <= 0xdf   ? 2
                          : c >= 0xe0 && c <= 0xef ? 3
                          : c >= 0xf0 && c <= 0xf4 ? 4
                                                   : 0;
    unsigned codePoint = length == 2 ? c & 0x1f : length == 3 ? c & 0x0f : c & 0x07;
    bool valid = length > 0 && i + length <= text.size();
    for (size_t k = 1; valid && k < length; ++k) {
      const auto next = static_cast<unsigned char>(text[i + k]);
      valid = (next & 0xc0) == 0x80;
      codePoint = (codePoint << 6) | (next & 0x3f);
    }
    valid = valid && !(length == 3 && codePoint < 0x800) && !(length == 4 && codePoint < 0x10000) &&
            !(codePoint >= 0xd800 && codePoint <= 0xdfff) && codePoint <= 0x10ffff;
    if (!valid) {
      hex(c, "\\x%02x");
      ++i;
    } else if (codePoint <= 0x9f) {  // C1 controls (U+0080..U+009F): terminals may act on them
      hex(codePoint, "\\u%04x");
      i += length;
    } else {
      out.append(text.substr(i, length));
      i += length;
    }
  }
  return out;
}

}  // namespace strata
