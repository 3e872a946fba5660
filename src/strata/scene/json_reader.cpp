#include "strata/scene/json_reader.h"

#include <fmt/core.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "strata/core/error.h"

namespace strata {

using nlohmann::ordered_json;

struct JsonNode::Document {
  std::string file;
  ordered_json root;
};

namespace {
const ordered_json& J(const void* p) { return *static_cast<const ordered_json*>(p); }

std::string typeName(const ordered_json& j) {
  return j.is_number()    ? "a number"
         : j.is_string()  ? "a string"
         : j.is_array()   ? "an array"
         : j.is_object()  ? "an object"
         : j.is_boolean() ? "a boolean"
                          : "null";
}

}  // namespace

// Deep nesting is never meaningful in a scene file; refusing it early keeps hostile input from
// exhausting the stack in the recursive parser.
void checkJsonNesting(const std::string_view text, const std::string& file) {
  int depth = 0, line = 1;
  bool inString = false, escaped = false;
  for (char c : text) {
    if (c == '\n') ++line;
    if (inString) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        inString = false;
    } else if (c == '"') {
      inString = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonNesting)
        throw InputError(file, "line " + std::to_string(line),
                         "JSON nested deeper than " + std::to_string(kMaxJsonNesting) + " levels");
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

JsonNode::JsonNode(std::shared_ptr<const Document> doc, const void* value, std::string path)
    : doc_(std::move(doc)), value_(value), path_(std::move(path)) {}

namespace {
// nlohmann's DOM builder, except that every error is recorded instead of thrown. Through the SAX
// interface a number overflow (1e400, out_of_range.406) arrives with its byte position like any
// syntax error; ordered_json::parse would throw it as out_of_range, with no position, past the
// parse_error handler (it used to reach the CLI as an internal error).
struct RecordingDomParser : nlohmann::detail::json_sax_dom_parser<ordered_json> {
  explicit RecordingDomParser(ordered_json& root)
      : nlohmann::detail::json_sax_dom_parser<ordered_json>(root, /*allow_exceptions=*/false) {}
  template <class Exception>
  bool parse_error(std::size_t position, const std::string&, const Exception& e) {
    if (!failed) {
      failed = true;
      byte = position;
      what = e.what();
    }
    return false;
  }
  bool failed = false;
  std::size_t byte = 0;
  std::string what;
};

// "[json.exception.parse_error.101] parse error at line 1, column 5: syntax error while parsing
// value - invalid literal; last read: 'tru'" → "syntax error while parsing value - …": the
// position is reported separately, as line and column from the start of the file.
std::string jsonErrorMessage(const std::string& what) {
  std::string message = what;
  if (message.rfind("[json.exception.", 0) == 0) {
    const auto bracket = message.find("] ");
    if (bracket != std::string::npos) message = message.substr(bracket + 2);
  }
  if (message.rfind("parse error", 0) == 0) {
    const auto colon = message.find(": ");
    if (colon != std::string::npos) message = message.substr(colon + 2);
  }
  return message;
}
}  // namespace

JsonNode JsonNode::parse(const std::string& text, const std::string& file) {
  checkJsonNesting(text, file);
  auto doc = std::make_shared<Document>();
  doc->file = file;
  RecordingDomParser parser(doc->root);
  ordered_json::sax_parse(text, &parser);
  if (parser.failed) {
    // nlohmann reports a byte offset; people want line and column.
    size_t line = 1, column = 1;
    const size_t end = std::min<size_t>(parser.byte > 0 ? parser.byte - 1 : 0, text.size());
    for (size_t i = 0; i < end; ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    throw InputError(file, "line " + std::to_string(line) + ", column " + std::to_string(column),
                     "invalid JSON: " + jsonErrorMessage(parser.what));
  }
  const ordered_json* root = &doc->root;
  return JsonNode(std::move(doc), root, "");
}

void JsonNode::fail(const std::string& message) const {
  throw InputError(doc_->file, path_.empty() ? "top level" : path_, message);
}

bool JsonNode::isObject() const { return J(value_).is_object(); }
bool JsonNode::isArray() const { return J(value_).is_array(); }
bool JsonNode::has(const std::string& key) const { return isObject() && J(value_).contains(key); }

std::optional<JsonNode> JsonNode::find(const std::string& key) const {
  if (!isObject()) fail("must be an object, not " + typeName(J(value_)));
  const auto it = J(value_).find(key);
  if (it == J(value_).end()) return std::nullopt;
  return JsonNode(doc_, &*it, path_.empty() ? key : path_ + "." + key);
}

JsonNode JsonNode::at(const std::string& key) const {
  if (auto node = find(key)) return *node;
  fail("missing required field \"" + key + "\"");
}

std::vector<JsonNode> JsonNode::elements() const {
  if (!isArray()) fail("must be an array, not " + typeName(J(value_)));
  std::vector<JsonNode> out;
  size_t i = 0;
  for (const auto& element : J(value_))
    out.push_back(JsonNode(doc_, &element, path_ + "[" + std::to_string(i++) + "]"));
  return out;
}

std::vector<std::pair<std::string, JsonNode>> JsonNode::members() const {
  if (!isObject()) fail("must be an object, not " + typeName(J(value_)));
  std::vector<std::pair<std::string, JsonNode>> out;
  for (auto it = J(value_).begin(); it != J(value_).end(); ++it)
    out.emplace_back(
        it.key(), JsonNode(doc_, &it.value(), path_.empty() ? it.key() : path_ + "." + it.key()));
  return out;
}

void JsonNode::allowOnly(std::initializer_list<const char*> allowed) const {
  allowOnly(std::vector<const char*>(allowed));
}

void JsonNode::allowOnly(const std::vector<const char*>& allowed) const {
  for (const auto& [key, node] : members()) {
    bool known = false;
    for (const char* a : allowed) known = known || key == a;
    if (!known) {
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      node.fail("unknown field (expected one of: " + list + ")");
    }
  }
}

std::string JsonNode::string() const {
  if (!J(value_).is_string()) fail("must be a string, not " + typeName(J(value_)));
  return J(value_).get<std::string>();
}

double JsonNode::number(double min, double max) const {
  if (!J(value_).is_number()) fail("must be a number, not " + typeName(J(value_)));
  const double v = J(value_).get<double>();
  if (!std::isfinite(v) || v < min || v > max)
    fail(fmt::format("must lie in [{}, {}], got {}", min, max, J(value_).dump()));
  return v;
}

int64_t JsonNode::integer(int64_t min, int64_t max) const {
  const ordered_json& j = J(value_);
  if (!j.is_number_integer())
    fail("must be a whole number, not " + (j.is_number() ? j.dump() : typeName(j)));
  if (j.is_number_unsigned() && j.get<uint64_t>() > static_cast<uint64_t>(max))
    fail("must lie in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " + j.dump());
  const int64_t v = j.get<int64_t>();
  if (v < min || v > max)
    fail("must lie in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " + j.dump());
  return v;
}

Vec3 JsonNode::vec3(double min, double max) const {
  const std::vector<JsonNode> e = elements();
  if (e.size() != 3) fail("must be an array of 3 numbers, got " + std::to_string(e.size()));
  return Vec3(static_cast<float>(e[0].number(min, max)), static_cast<float>(e[1].number(min, max)),
              static_cast<float>(e[2].number(min, max)));
}

}  // namespace strata
