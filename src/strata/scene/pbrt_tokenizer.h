// pbrt-v4's scene file syntax, below the directives (pbrt-v4 "File format", "Basic syntax"): the
// tokens — bare words (directives, `true`/`false`), quoted strings, numbers, `[` and `]` — with
// `#` comments to the end of the line skipped, and the parameter lists that follow a directive,
// `"type name" value` pairs whose value is one token or a bracketed list. Every token carries its
// line and column (1-based), every error is an InputError naming FILE: line L, column C.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace strata {

struct PbrtToken {
  enum class Kind { Word, String, Number, Open, Close };
  Kind kind;
  std::string text;  // a word, or a string's contents (pbrt's escapes \n \t \" \\ resolved)
  double number = 0;
  int line = 0, column = 0;
};

// Splits a whole file into tokens; throws InputError (FILE: line L, column C: …) for an
// unterminated string, a newline inside one, a malformed number or a stray character.
class PbrtTokenizer {
 public:
  PbrtTokenizer(std::string_view text, std::string file) : text_(text), file_(std::move(file)) {}
  std::optional<PbrtToken> next();
  const std::string& file() const { return file_; }

 private:
  [[noreturn]] void fail(int line, int column, const std::string& message) const;
  std::string_view text_;
  std::string file_;
  size_t at_ = 0;
  int line_ = 1, column_ = 1;
};

// "line L, column C": the place of a token in InputError's FILE: PLACE: MESSAGE.
std::string pbrtPlace(const PbrtToken& token);

// One `"type name" value` of a parameter list. The types pbrt-v4 names: integer, float, point2,
// vector2, point3, vector3, normal (normal3), rgb, spectrum, blackbody, bool, string, texture
// (pbrt-v3's point/vector/color are point3/vector3/rgb). Numbers are kept as given; the reader of
// a parameter checks their count and range.
struct PbrtParam {
  std::string type, name;
  std::vector<double> numbers;
  std::vector<std::string> strings;  // string, texture, named spectra
  std::vector<bool> bools;
  std::string file, place;  // where the declaration stands, for messages
  mutable bool used = false;
};

}  // namespace strata
