// A checked view of a JSON value: every accessor validates type and range and names the JSON path
// (camera.position[2], materials.red.albedo) in its error. nlohmann-json is used behind
// json_reader.cpp only.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "strata/core/vec.h"

namespace strata {

// Refuses JSON nested deeper than kMaxJsonNesting levels (InputError naming the line): recursive
// parsers — ours and tinygltf's — would exhaust the stack on hostile input.
inline constexpr int kMaxJsonNesting = 64;
void checkJsonNesting(std::string_view text, const std::string& file);

class JsonNode {
 public:
  // Parses `text`; a syntax error becomes InputError "FILE: line L, column C: …".
  static JsonNode parse(const std::string& text, const std::string& file);

  const std::string& path() const { return path_; }
  bool isObject() const;
  bool isArray() const;
  bool has(const std::string& key) const;

  JsonNode at(const std::string& key) const;  // required member of an object
  std::optional<JsonNode> find(const std::string& key) const;
  std::vector<JsonNode> elements() const;                         // of an array
  std::vector<std::pair<std::string, JsonNode>> members() const;  // of an object, in file order
  // Fails on any member not in `allowed` (catches typos such as "fov" for "fov_y").
  void allowOnly(std::initializer_list<const char*> allowed) const;
  void allowOnly(const std::vector<const char*>& allowed) const;

  std::string string() const;
  double number(double min, double max) const;  // finite and within [min, max]
  int64_t integer(int64_t min, int64_t max) const;
  Vec3 vec3(double min, double max) const;  // [x, y, z], each finite and within [min, max]

  [[noreturn]] void fail(const std::string& message) const;

 private:
  struct Document;
  JsonNode(std::shared_ptr<const Document> doc, const void* value, std::string path);
  std::shared_ptr<const Document> doc_;
  const void* value_;  // nlohmann::json inside doc_
  std::string path_;
};

}  // namespace strata
