#include "strata/scene/ply_mesh.h"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <optional>

#include "strata/core/error.h"
#include "strata/scene/file_source.h"

namespace strata {

namespace {

enum class PlyType { Int8, Uint8, Int16, Uint16, Int32, Uint32, Float32, Float64 };

std::optional<PlyType> plyType(std::string_view name) {
  struct Named {
    std::string_view name;
    PlyType type;
  };
  static constexpr Named kTypes[] = {
      {"char", PlyType::Int8},      {"int8", PlyType::Int8},       {"uchar", PlyType::Uint8},
      {"uint8", PlyType::Uint8},    {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::Uint16},  {"uint16", PlyType::Uint16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},    {"uint", PlyType::Uint32},     {"uint32", PlyType::Uint32},
      {"float", PlyType::Float32},  {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64}};
  for (const Named& t : kTypes)
    if (t.name == name) return t.type;
  return std::nullopt;
}

size_t sizeOf(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::Uint8:
      return 1;
    case PlyType::Int16:
    case PlyType::Uint16:
      return 2;
    case PlyType::Int32:
    case PlyType::Uint32:
    case PlyType::Float32:
      return 4;
    case PlyType::Float64:
      break;
  }
  return 8;
}

bool isInteger(PlyType t) { return t != PlyType::Float32 && t != PlyType::Float64; }

struct Property {
  std::string name;
  PlyType type;
  std::optional<PlyType> countType;  // a list: the type of its length
};

struct Element {
  std::string name;
  uint64_t count;
  std::vector<Property> properties;
};

enum class Format { Ascii, LittleEndian, BigEndian };

// gzip's inflate, refusing more than DiskFileSource would read of a plain file.
std::string gunzip(std::string_view bytes, const std::string& path) {
  z_stream z{};
  if (inflateInit2(&z, 16 + MAX_WBITS) != Z_OK) throw InputError(path, "", "cannot inflate");
  std::string out;
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  z.avail_in = static_cast<uInt>(bytes.size());
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    if (out.size() >= kMaxInputFileBytes) {
      inflateEnd(&z);
      throw InputError(path, "", "decompresses to more than 1 GiB");
    }
    const size_t chunk = 1 << 20;
    const size_t had = out.size();
    out.resize(had + chunk);
    z.next_out = reinterpret_cast<Bytef*>(out.data() + had);
    z.avail_out = chunk;
    rc = inflate(&z, Z_NO_FLUSH);
    out.resize(had + chunk - z.avail_out);
    if (rc != Z_OK && rc != Z_STREAM_END) {
      inflateEnd(&z);
      throw InputError(path, "",
                       "corrupt gzip data (" + std::string(z.msg ? z.msg : "inflate") + ")");
    }
    if (rc == Z_OK && z.avail_in == 0 && z.avail_out != 0) {
      inflateEnd(&z);
      throw InputError(path, "", "truncated gzip data");
    }
  }
  inflateEnd(&z);
  return out;
}

class PlyReader {
 public:
  PlyReader(std::string_view data, const std::string& path) : data_(data), path_(path) {}

  PlyMesh read() {
    readHeader();
    PlyMesh mesh;
    for (const Element& e : elements_) readElement(e, mesh);
    for (const auto& t : mesh.triangles) checkCorners(t.data(), 3);
    for (const auto& q : mesh.quads) checkCorners(q.data(), 4);
    if (format_ == Format::Ascii) {
      skipSpace();
      if (at_ < data_.size()) fail("data after the last element");
    }
    return mesh;
  }

 private:
  [[noreturn]] void fail(const std::string& message) const {
    if (format_ == Format::Ascii) throw InputError(path_, "line " + std::to_string(line_), message);
    throw InputError(path_, "byte " + std::to_string(at_), message);
  }
  [[noreturn]] void failHeader(const std::string& message) const {
    throw InputError(path_, "header line " + std::to_string(line_), message);
  }

  std::string_view headerLine() {
    if (at_ >= data_.size()) failHeader("the header ends before end_header");
    const size_t end = data_.find('\n', at_);
    if (end == std::string_view::npos) failHeader("the header ends before end_header");
    std::string_view line = data_.substr(at_, end - at_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    at_ = end + 1;
    return line;
  }
  static std::vector<std::string_view> words(std::string_view line) {
    std::vector<std::string_view> out;
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
      const size_t start = i;
      while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
      if (i > start) out.push_back(line.substr(start, i - start));
    }
    return out;
  }

  void readHeader() {
    if (headerLine() != "ply") failHeader("not a PLY file (the first line must be 'ply')");
    bool formatSeen = false;
    for (;;) {
      ++line_;
      const std::vector<std::string_view> w = words(headerLine());
      if (w.empty()) continue;
      if (w[0] == "end_header") break;
      if (w[0] == "comment" || w[0] == "obj_info") continue;
      if (w[0] == "format") {
        if (w.size() != 3 || w[2] != "1.0") failHeader("expected 'format FORMAT 1.0'");
        if (w[1] == "ascii")
          format_ = Format::Ascii;
        else if (w[1] == "binary_little_endian")
          format_ = Format::LittleEndian;
        else if (w[1] == "binary_big_endian")
          format_ = Format::BigEndian;
        else
          failHeader("unknown format '" + std::string(w[1]) + "'");
        formatSeen = true;
      } else if (w[0] == "element") {
        uint64_t count = 0;
        if (w.size() != 3 || std::from_chars(w[2].data(), w[2].data() + w[2].size(), count).ptr !=
                                 w[2].data() + w[2].size())
          failHeader("expected 'element NAME COUNT'");
        elements_.push_back({std::string(w[1]), count, {}});
      } else if (w[0] == "property") {
        if (elements_.empty()) failHeader("a property before any element");
        Property p;
        if (w.size() == 5 && w[1] == "list") {
          p.countType = plyType(w[2]);
          const auto t = plyType(w[3]);
          if (!p.countType || !t || !isInteger(*p.countType))
            failHeader("unknown or non-integer list length type");
          p.type = *t;
          p.name = w[4];
        } else if (w.size() == 3) {
          const auto t = plyType(w[1]);
          if (!t) failHeader("unknown property type '" + std::string(w[1]) + "'");
          p.type = *t;
          p.name = w[2];
        } else {
          failHeader("expected 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME'");
        }
        elements_.back().properties.push_back(p);
      } else {
        failHeader("unknown header keyword '" + std::string(w[0]) + "'");
      }
    }
    if (!formatSeen) failHeader("no format line");
    ++line_;  // ASCII data starts on the line after end_header
  }

  void skipSpace() {
    while (at_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[at_]))) {
      if (data_[at_] == '\n') ++line_;
      ++at_;
    }
  }
  double value(PlyType type) {
    if (format_ == Format::Ascii) {
      skipSpace();
      const size_t start = at_;
      while (at_ < data_.size() && !std::isspace(static_cast<unsigned char>(data_[at_]))) ++at_;
      if (start == at_) fail("the data ends early");
      const std::string_view w = data_.substr(start, at_ - start);
      double v = 0;
      const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
      if (ec != std::errc() || end != w.data() + w.size())
        fail("malformed number '" + std::string(w) + "'");
      if (isInteger(type) && v != std::floor(v))
        fail("an integer property holds " + std::string(w));
      return v;
    }
    const size_t n = sizeOf(type);
    if (data_.size() - at_ < n) fail("the data ends early");
    unsigned char b[8];
    std::memcpy(b, data_.data() + at_, n);
    if ((format_ == Format::BigEndian) == (std::endian::native == std::endian::little))
      std::reverse(b, b + n);
    at_ += n;
    switch (type) {
      case PlyType::Int8:
        return double(std::bit_cast<int8_t>(b[0]));
      case PlyType::Uint8:
        return double(b[0]);
      case PlyType::Int16: {
        int16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case PlyType::Uint16: {
        uint16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case PlyType::Int32: {
        int32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case PlyType::Uint32: {
        uint32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case PlyType::Float32: {
        float v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case PlyType::Float64:
        break;
    }
    double v;
    std::memcpy(&v, b, 8);
    return v;
  }

  // Refuses a count the remaining bytes cannot hold, before anything is allocated for it: a
  // binary instance takes at least the sizes of its properties (a list at least its length), an
  // ASCII value at least two bytes (a digit and a separator).
  void checkCount(const Element& e) const {
    uint64_t minBytes = 0;
    for (const Property& p : e.properties)
      minBytes += format_ == Format::Ascii ? 2 : sizeOf(p.countType ? *p.countType : p.type);
    const uint64_t left = data_.size() - at_ + 1;
    if (minBytes > 0 && e.count > left / minBytes)
      fail("element '" + e.name + "' claims " + std::to_string(e.count) +
           " entries, more than the file's remaining bytes can hold");
    if (minBytes == 0 && e.count > 0)
      fail("element '" + e.name + "' has entries but no properties");
  }

  void readElement(const Element& e, PlyMesh& mesh) {
    checkCount(e);
    const bool vertex = e.name == "vertex", face = e.name == "face";
    // Vertex properties: where each read value goes (0-2 position, 3-5 normal, 6-7 uv, -1 none).
    std::vector<int> slot(e.properties.size(), -1);
    bool hasNormal[3] = {}, hasUv[2] = {}, hasPosition[3] = {};
    int indexList = -1;
    for (size_t i = 0; i < e.properties.size(); ++i) {
      const Property& p = e.properties[i];
      if (vertex && !p.countType) {
        static constexpr std::string_view kNames[][2] = {{"x", ""},  {"y", ""},  {"z", ""},
                                                         {"nx", ""}, {"ny", ""}, {"nz", ""},
                                                         {"u", "s"}, {"v", "t"}};
        for (int k = 0; k < 8; ++k)
          if (p.name == kNames[k][0] || (!kNames[k][1].empty() && p.name == kNames[k][1]) ||
              (k >= 6 && (p.name == (k == 6 ? "texture_u" : "texture_v") ||
                          p.name == (k == 6 ? "texture_s" : "texture_t"))))
            slot[i] = k;
        if (slot[i] >= 0 && slot[i] < 3) hasPosition[slot[i]] = true;
        if (slot[i] >= 3 && slot[i] < 6) hasNormal[slot[i] - 3] = true;
        if (slot[i] >= 6) hasUv[slot[i] - 6] = true;
      }
      if (face && p.countType && (p.name == "vertex_indices" || p.name == "vertex_index"))
        indexList = int(i);
    }
    if (vertex) {
      if (!hasPosition[0] || !hasPosition[1] || !hasPosition[2])
        fail("the vertex element has no x, y and z properties");
      if (e.count > UINT32_MAX) fail("more than 2^32 - 1 vertices");
      vertexCount_ = e.count;
      mesh.positions.resize(e.count);
      const bool normals = hasNormal[0] && hasNormal[1] && hasNormal[2];
      const bool uvs = hasUv[0] && hasUv[1];
      if (normals) mesh.normals.resize(e.count);
      if (uvs) mesh.uvs.resize(e.count);
      for (uint64_t n = 0; n < e.count; ++n) {
        float v[8] = {};
        for (size_t i = 0; i < e.properties.size(); ++i) {
          const Property& p = e.properties[i];
          if (p.countType) {
            skipList(p);
            continue;
          }
          const double x = value(p.type);
          if (slot[i] >= 0) v[slot[i]] = float(x);
        }
        mesh.positions[n] = {v[0], v[1], v[2]};
        if (normals) mesh.normals[n] = {v[3], v[4], v[5]};
        if (uvs) mesh.uvs[n] = {v[6], v[7]};
      }
      return;
    }
    if (face && indexList < 0) fail("the face element has no vertex_indices list");
    for (uint64_t n = 0; n < e.count; ++n)
      for (size_t i = 0; i < e.properties.size(); ++i) {
        const Property& p = e.properties[i];
        if (int(i) != indexList) {
          p.countType ? skipList(p) : void(value(p.type));
          continue;
        }
        const double count = value(*p.countType);
        if (count < 0) fail("a face with a negative number of corners");
        uint32_t corners[4];
        for (double k = 0; k < count; ++k) {
          const double index = value(p.type);
          if (index < 0 || index >= double(UINT32_MAX)) fail("vertex index out of range");
          if (k < 4) corners[size_t(k)] = uint32_t(index);
        }
        if (count == 3)
          mesh.triangles.push_back({corners[0], corners[1], corners[2]});
        else if (count == 4)
          mesh.quads.push_back({corners[0], corners[1], corners[2], corners[3]});
        else
          ++mesh.skippedFaces;
      }
  }
  void skipList(const Property& p) {
    const double count = value(*p.countType);
    if (count < 0) fail("a list of negative length");
    for (double k = 0; k < count; ++k) value(p.type);
  }
  void checkCorners(const uint32_t* corners, int n) const {
    for (int k = 0; k < n; ++k)
      if (corners[k] >= vertexCount_)
        throw InputError(path_, "face data",
                         "vertex index " + std::to_string(corners[k]) + " is out of range (" +
                             std::to_string(vertexCount_) + " vertices)");
  }

  std::string_view data_;
  const std::string& path_;
  size_t at_ = 0;
  int line_ = 1;
  Format format_ = Format::Ascii;
  std::vector<Element> elements_;
  uint64_t vertexCount_ = 0;
};

}  // namespace

PlyMesh readPly(std::string_view bytes, const std::string& path) {
  if (bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
      static_cast<unsigned char>(bytes[1]) == 0x8b) {
    const std::string plain = gunzip(bytes, path);
    return PlyReader(plain, path).read();
  }
  return PlyReader(bytes, path).read();
}

}  // namespace strata
