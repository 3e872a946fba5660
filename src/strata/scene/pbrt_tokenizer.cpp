#include "strata/scene/pbrt_tokenizer.h"

#include <cctype>
#include <charconv>
#include <cmath>

#include "strata/core/error.h"

namespace strata {

std::string pbrtPlace(const PbrtToken& token) {
  return "line " + std::to_string(token.line) + ", column " + std::to_string(token.column);
}

void PbrtTokenizer::fail(int line, int column, const std::string& message) const {
  throw InputError(file_, "line " + std::to_string(line) + ", column " + std::to_string(column),
                   message);
}

std::optional<PbrtToken> PbrtTokenizer::next() {
  auto advance = [&] {
    if (text_[at_] == '\n') {
      ++line_;
      column_ = 1;
    } else {
      ++column_;
    }
    ++at_;
  };
  for (;;) {
    while (at_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[at_]))) advance();
    if (at_ >= text_.size()) return std::nullopt;
    if (text_[at_] != '#') break;
    while (at_ < text_.size() && text_[at_] != '\n') advance();
  }
  PbrtToken token{PbrtToken::Kind::Word, "", 0, line_, column_};
  const char c = text_[at_];
  if (c == '[' || c == ']') {
    token.kind = c == '[' ? PbrtToken::Kind::Open : PbrtToken::Kind::Close;
    token.text = std::string(1, c);
    advance();
    return token;
  }
  if (c == '"') {
    token.kind = PbrtToken::Kind::String;
    advance();
    for (;;) {
      if (at_ >= text_.size()) fail(token.line, token.column, "unterminated string");
      const char s = text_[at_];
      if (s == '"') break;
      if (s == '\n') fail(token.line, token.column, "newline inside a string");
      if (s == '\\') {
        advance();
        if (at_ >= text_.size()) fail(token.line, token.column, "unterminated string");
        const char e = text_[at_];
        const char* escapes = "nt\"\\bfr'";
        const char* meant = "\n\t\"\\\b\f\r'";
        const char* found = std::char_traits<char>::find(escapes, 8, e);
        if (!found) fail(line_, column_ - 1, std::string("unknown escape sequence in a string"));
        token.text += meant[found - escapes];
      } else {
        token.text += s;
      }
      advance();
    }
    advance();
    return token;
  }
  const size_t start = at_;
  if (c == '-' || c == '+' || c == '.' || std::isdigit(static_cast<unsigned char>(c))) {
    while (at_ < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[at_])) ||
                                  text_[at_] == '.' || text_[at_] == '-' || text_[at_] == '+'))
      advance();
    std::string_view digits = text_.substr(start, at_ - start);
    if (!digits.empty() && digits[0] == '+') digits.remove_prefix(1);
    double value = 0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (ec != std::errc() || end != digits.data() + digits.size() || !std::isfinite(value))
      fail(token.line, token.column,
           "malformed number '" + std::string(text_.substr(start, at_ - start)) + "'");
    token.kind = PbrtToken::Kind::Number;
    token.number = value;
    token.text = std::string(text_.substr(start, at_ - start));
    return token;
  }
  if (!std::isalpha(static_cast<unsigned char>(c)))
    fail(token.line, token.column,
         "unexpected character (expected a directive, a quoted string, a number, [ or ])");
  while (at_ < text_.size() &&
         (std::isalnum(static_cast<unsigned char>(text_[at_])) || text_[at_] == '_'))
    advance();
  token.text = std::string(text_.substr(start, at_ - start));
  return token;
}

}  // namespace strata
