// tinyobjloader behind one file. We drive its callback API, which gives us the usemtl *name* even
// when no MTL defines it (scene.json materials are looked up by that name first), and keep the OBJ
// line number of every statement for its messages.
//
// An OBJ is read in two steps. Its text is cut into chunks of whole lines, which are checked and
// parsed by tinyobjloader in parallel (TBB) into records of what each statement says
// (ParsedChunk). One ObjState then replays the records in file order, statement by statement:
// it resolves indices and materials, reads MTL files, skips degenerate faces. So every error is
// found at the same statement, with the same line number, as in a single pass over the file, and
// the mesh comes out in file order whatever the number of threads.
#include "strata/scene/obj_mesh.h"

#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>
#include <tiny_obj_loader.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <istream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <span>
#include <sstream>
#include <stdexcept>
#include <streambuf>
#include <string_view>
#include <vector>

#include "strata/core/error.h"
#include "strata/scene/scene_texture.h"

namespace strata {

namespace {

// MTL → strata (docs/scene-format.md): one lobe per material, chosen in this order —
// illum 7 → dielectric (ior = Ni); illum 3 or 5 → mirror (reflectance = Ks, or 1 without Ks);
// Ks non-black → glossy (reflectance = Ks, GGX α = sqrt(2 / (Ns + 2)), the Blinn–Phong exponent
// to Beckmann/GGX width match of Walter et al. 2007); otherwise diffuse (albedo = Kd).
// Ke is the emitted radiance of any of them.
Material materialFromMtl(const tinyobj::material_t& m) {
  Material material;
  material.name = m.name;
  const Color ks{m.specular[0], m.specular[1], m.specular[2]};
  if (m.illum == 7) {
    material.kind = DielectricMaterial{m.ior > 1.0f ? m.ior : 1.5f};
  } else if (m.illum == 3 || m.illum == 5) {
    material.kind = MirrorMaterial{isBlack(ks) ? Color(1.0f) : ks};
  } else if (!isBlack(ks)) {
    material.kind = GlossyMaterial{
        ks, m.shininess <= 1e8f ? std::sqrt(2.0f / (std::max(m.shininess, 0.0f) + 2.0f))
                                : 0.0f};  // refused by checkMtlMaterial: Ns beyond 1e8, inf or NaN
  } else {
    material.kind = DiffuseMaterial{{m.diffuse[0], m.diffuse[1], m.diffuse[2]}};
  }
  material.emission = {m.emission[0], m.emission[1], m.emission[2]};
  return material;
}

// The MTL values a material uses, checked like scene.json's (the same ranges), naming the MTL
// file and material.
void checkMtlMaterial(const Material& m, const std::string& mtlPath) {
  const std::string place = "newmtl " + m.name;
  auto inUnitRange = [](const Color& c) {
    return isFinite(c) && minComponent(c) >= 0 && maxComponent(c) <= 1;
  };
  if (const auto* d = m.as<DiffuseMaterial>(); d && !inUnitRange(d->albedo))
    throw InputError(mtlPath, place, "Kd must lie in [0, 1]");
  const auto* mirror = m.as<MirrorMaterial>();
  const auto* glossy = m.as<GlossyMaterial>();
  if ((mirror && !inUnitRange(mirror->reflectance)) ||
      (glossy && !inUnitRange(glossy->reflectance)))
    throw InputError(mtlPath, place, "Ks must lie in [0, 1]");
  if (!isFinite(m.emission) || minComponent(m.emission) < 0)
    throw InputError(mtlPath, place, "Ke must be finite and non-negative");
  if (const auto* d = m.as<DielectricMaterial>(); d && !(d->ior >= 1.0f && d->ior <= 4.0f))
    throw InputError(mtlPath, place, "Ni must lie in [1, 4]");
  // α = sqrt(2 / (Ns + 2)): Ns = inf gave α = 0 and Ns = NaN (tinyobjloader reads "0e999" as
  // 0 · inf) gave α = NaN, both of which break GGX. Ns <= 1e8 keeps α >= 1.4e-4, within the
  // [1e-4, 1] that scene.json's "roughness" allows.
  if (glossy && !(glossy->roughness >= 1e-4f && glossy->roughness <= 1.0f))
    throw InputError(mtlPath, place, "Ns must be a finite number of at most 1e8");
}

// tinyobjloader is fragile beyond what strata reads of it: its number parser overflows a signed
// int (undefined behaviour) on a ten-digit exponent such as "0.e-2147483648" (found by
// fuzz/fuzz_scene), and it reads face indices with atoi, which wraps beyond the range of int
// ("f 1 2 4294967298" became the valid index 2). So each line is looked at before it gets there:
// only the statements strata uses are passed on (groups, texture maps… are ignored anyway), and
// their numbers are checked first.

bool isSpace(char c) { return c == ' ' || c == '\t'; }  // tinyobjloader's IS_SPACE

// Calls f(statement, line) for each statement of OBJ or MTL text in order, until f returns false.
// Lines end at '\n' (as std::getline splits them: the line numbers of messages); tinyobjloader
// also ends a statement at '\r', so a lone '\r' and "\r\n" end statements within one line. Returns
// the number of lines ended ('\n' seen), counting from line 1.
template <class F>
int forEachStatement(std::string_view text, F&& f) {
  int line = 1;
  size_t start = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '\n' && text[i] != '\r') continue;
    if (!f(text.substr(start, i - start), line)) return line - 1;
    line += text[i] == '\n';
    start = i + 1;
  }
  if (start < text.size()) f(text.substr(start), line);
  return line - 1;
}

// The words of a statement, split at spaces and tabs, one at a time (no allocation: an OBJ of a
// million faces has a million statements).
class Words {
 public:
  explicit Words(std::string_view statement) : rest_(statement) {}
  // The next word; empty when none is left.
  std::string_view next() {
    size_t begin = 0;
    while (begin < rest_.size() && isSpace(rest_[begin])) ++begin;
    size_t end = begin;
    while (end < rest_.size() && !isSpace(rest_[end])) ++end;
    const std::string_view word = rest_.substr(begin, end - begin);
    rest_.remove_prefix(end);
    return word;
  }
  // What follows the words read so far (spaces included).
  std::string_view rest() const { return rest_; }

 private:
  std::string_view rest_;
};

// A statement's keyword: its first word, `first`, when a space or tab follows it (`after` is what
// follows): tinyobjloader only recognises a keyword so, and one with nothing after it is no
// statement (empty).
std::string_view keywordOf(std::string_view first, const Words& after) {
  return after.rest().empty() ? std::string_view() : first;
}

std::string shown(std::string_view word) {
  return word.size() <= 32 ? std::string(word) : std::string(word.substr(0, 32)) + "...";
}

// An exponent with more than 9 significant digits is where tinyobjloader's parser overflows; any
// such number is 0, inf or NaN as a float anyway.
bool exponentTooLong(std::string_view word) {
  size_t i = 0;
  while (i < word.size() && word[i] != 'e' && word[i] != 'E') ++i;
  if (i == word.size()) return false;
  ++i;
  if (i < word.size() && (word[i] == '+' || word[i] == '-')) ++i;
  while (i < word.size() && word[i] == '0') ++i;
  size_t digits = 0;
  while (i < word.size() && word[i] >= '0' && word[i] <= '9') ++digits, ++i;
  return digits > 9;
}

// The MTL statements strata maps (materialFromMtl); the others are dropped before LoadMtl.
bool isMtlStatementUsed(std::string_view keyword) {
  return keyword == "newmtl" || keyword == "Kd" || keyword == "Ks" || keyword == "Ke" ||
         keyword == "Ns" || keyword == "Ni" || keyword == "illum";
}

// The texture maps strata reads, by the slot they fill; map_Bump and bump are one slot.
enum class MtlMapSlot { Kd, Ks, D, Bump, Norm };
std::optional<MtlMapSlot> mtlMapSlotOf(std::string_view keyword) {
  if (keyword == "map_Kd") return MtlMapSlot::Kd;
  if (keyword == "map_Ks") return MtlMapSlot::Ks;
  if (keyword == "map_d") return MtlMapSlot::D;
  if (keyword == "map_Bump" || keyword == "bump") return MtlMapSlot::Bump;
  if (keyword == "norm") return MtlMapSlot::Norm;
  return std::nullopt;
}

// One map statement of an MTL: its image, resolved relative to the MTL, and where it was given.
struct MtlMap {
  std::string keyword;  // as written (map_Bump or bump), for messages
  std::string file;     // as written
  std::string path;     // resolved relative to the MTL file
  std::string place;    // "newmtl NAME, line N"
  float bumpScale = 1;  // -bm: scales a normal map's x and y, or a height map's height
};
using MtlMaps = std::map<MtlMapSlot, MtlMap>;

// A map statement's option flags and file name (`words` after the keyword). Only -bm (on bump
// maps) is read; every other option moves, scales, clamps or re-channels the lookup, which a
// render without it would silently get wrong, so it is refused.
MtlMap readMtlMap(std::string_view keyword, std::string_view statement, Words words,
                  const std::string& mtlPath, const std::string& place) {
  MtlMap map{std::string(keyword), "", "", place};
  std::string_view word = words.next();
  while (!word.empty() && word[0] == '-') {
    if (word != "-bm" || mtlMapSlotOf(keyword) != MtlMapSlot::Bump)
      throw InputError(mtlPath, place,
                       std::string(keyword) + " option '" + shown(word) +
                           "' is not supported (only the file name, and -bm on bump maps)");
    const std::string scale(words.next());
    char* end = nullptr;
    map.bumpScale = std::strtof(scale.c_str(), &end);
    if (scale.empty() || *end != '\0' || !std::isfinite(map.bumpScale))
      throw InputError(mtlPath, place, "-bm needs a finite number, got '" + shown(scale) + "'");
    word = words.next();
  }
  if (word.empty()) throw InputError(mtlPath, place, std::string(keyword) + " names no file");
  // The name is the rest of the line, spaces included (file names may hold them).
  map.file = std::string(statement.substr(size_t(word.data() - statement.data())));
  map.file.erase(map.file.find_last_not_of(" \t") + 1);
  map.path = resolveRelative(mtlPath, map.file);
  return map;
}

// The MTL text as LoadMtl gets it: used statements only, their numbers checked. The texture maps
// go to `maps` (per material name; the first definition of a name wins, as in mtlMaterials);
// every other statement strata does not read warns once per keyword, at its first line.
std::string checkedMtl(std::string_view content, const std::string& mtlPath,
                       std::map<std::string, MtlMaps>& maps, std::vector<std::string>& warnings) {
  std::string kept, material;
  std::set<std::string, std::less<>> warned;
  std::set<std::string> defined;
  bool firstDefinition = true;
  forEachStatement(content, [&](std::string_view statement, int line) {
    Words words(statement);
    const std::string_view first = words.next();
    const std::string_view keyword = keywordOf(first, words);
    const std::string place =
        (material.empty() ? "" : "newmtl " + material + ", ") + "line " + std::to_string(line);
    if (const auto slot = mtlMapSlotOf(keyword)) {
      if (!material.empty() && firstDefinition)
        maps[material].insert_or_assign(*slot,
                                        readMtlMap(keyword, statement, words, mtlPath, place));
      return true;
    }
    if (!isMtlStatementUsed(keyword)) {
      if (!first.empty() && first[0] != '#' && warned.insert(std::string(first)).second)
        warnings.push_back(mtlPath + ": line " + std::to_string(line) + ": '" + shown(first) +
                           "' is not read (docs/scene-format.md lists what is); further '" +
                           shown(first) + "' statements of this file are not reported");
      return true;
    }
    if (keyword == "newmtl") {
      material = std::string(statement.substr(statement.find("newmtl") + 7));
      material.erase(material.find_last_not_of(" \t") + 1);
      firstDefinition = defined.insert(material).second && !maps.count(material);
    } else {
      for (std::string_view word = words.next(); !word.empty(); word = words.next())
        if (exponentTooLong(word))
          throw InputError(mtlPath, place,
                           "number '" + shown(word) + "' has an exponent of more than 9 digits");
    }
    kept.append(statement).push_back('\n');
    return true;
  });
  return kept;
}

// Reads "mtllib" files through the FileSource, relative to the OBJ.
class MtlReader : public tinyobj::MaterialReader {
 public:
  MtlReader(const FileSource& files, std::string objPath, const int& line,
            std::vector<std::string>& warnings)
      : files_(files), objPath_(std::move(objPath)), line_(line), warnings_(warnings) {}

  bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                  std::map<std::string, int>* materialMap, std::string* warn,
                  std::string*) override {
    const std::string path = resolveRelative(objPath_, name);
    std::string content;
    try {
      content = files_.read(path);
    } catch (const InputError&) {
      throw InputError(objPath_, "line " + std::to_string(line_),
                       "cannot read the material library '" + name + "' (" + path + ")");
    }
    std::istringstream in(checkedMtl(content, path, mapsOf, warnings_));
    const size_t before = materials->size();
    tinyobj::LoadMtl(materialMap, materials, &in, warn, nullptr);
    // Each material's own file, for its messages (with two mtllib lines, the last one read used
    // to be named for every material). The first definition of a name wins, as in mtlMaterials.
    for (size_t i = before; i < materials->size(); ++i)
      mtlPathOf.emplace((*materials)[i].name, path);
    return true;
  }
  std::map<std::string, std::string> mtlPathOf;  // material name → the MTL file defining it
  std::map<std::string, MtlMaps> mapsOf;         // material name → its texture maps

 private:
  const FileSource& files_;
  std::string objPath_;
  const int& line_;
  std::vector<std::string>& warnings_;
};

// What the replay does for one statement of a chunk: the statements strata reads.
enum class Op : uint8_t { Vertex, Normal, Uv, Face, Tinyobj };

// The op of a statement by its keyword: v, vn, vt and f, which tinyobjloader parses in runs, and
// usemtl and mtllib (Tinyobj), which it gets one by one; none for the others. Compared character
// by character, as it runs once per statement.
std::optional<Op> opOf(std::string_view keyword) {
  switch (keyword.size()) {
    case 1:
      if (keyword[0] == 'v') return Op::Vertex;
      if (keyword[0] == 'f') return Op::Face;
      return std::nullopt;
    case 2:
      if (keyword[0] != 'v') return std::nullopt;
      if (keyword[1] == 'n') return Op::Normal;
      if (keyword[1] == 't') return Op::Uv;
      return std::nullopt;
    case 6:
      if (keyword == "usemtl" || keyword == "mtllib") return Op::Tinyobj;
      return std::nullopt;
    default:
      return std::nullopt;
  }
}

// A problem with the statement being checked, found before its line number is known (chunks of
// the OBJ are checked in parallel); the replay of the chunk names the line.
struct StatementError {
  std::string message;
};

// Face indices (each part of v, v/vt, v//vn, v/vt/vn) that atoi would not read as they are.
// Returns the number of corners (words).
size_t checkFaceIndices(Words words) {
  static constexpr const char* kPart[3] = {"vertex", "texture coordinate", "normal"};
  size_t corners = 0;
  for (std::string_view word = words.next(); !word.empty(); word = words.next(), ++corners) {
    size_t at = 0;
    for (int part = 0; part < 3; ++part) {
      size_t end = at;
      while (end < word.size() && word[end] != '/') ++end;
      const std::string_view index = word.substr(at, end - at);
      size_t k = index.empty() || (index[0] != '+' && index[0] != '-') ? 0 : 1;  // as atoi
      long long value = 0;
      for (; k < index.size() && index[k] >= '0' && index[k] <= '9'; ++k) {
        value = value * 10 + (index[k] - '0');
        if (value > std::numeric_limits<int>::max())
          throw StatementError{std::string(kPart[part]) + " index " + shown(index) +
                               " is out of range"};
      }
      if (end == word.size()) break;
      at = end + 1;
    }
  }
  return corners;
}

// The numbers of v, vn and vt. None may have an exponent tinyobjloader cannot read; vn takes
// exactly 3, vt 1 to 3, and each must be a finite float as a whole word (tinyobjloader would read
// "nan", "abc" or "1x" as 0, and fill missing ones with 0).
void checkNumbers(Op op, const Words& numbers) {
  // Most statements have no exponent at all: one look at their characters spares the word by
  // word one.
  const std::string_view text = numbers.rest();
  if (std::any_of(text.begin(), text.end(), [](char c) { return c == 'e' || c == 'E'; })) {
    Words words = numbers;
    for (std::string_view word = words.next(); !word.empty(); word = words.next())
      if (exponentTooLong(word))
        throw StatementError{"number '" + shown(word) + "' has an exponent of more than 9 digits"};
  }
  if (op == Op::Vertex) return;
  Words words = numbers;
  size_t count = 0;
  while (!words.next().empty()) ++count;
  const bool normal = op == Op::Normal;
  const std::string what = normal ? "normal (vn)" : "texture coordinate (vt)";
  if (normal ? count != 3 : (count < 1 || count > 3))
    throw StatementError{what + (normal ? " needs 3 numbers" : " needs 1 to 3 numbers") + ", got " +
                         std::to_string(count)};
  words = numbers;
  for (std::string_view word = words.next(); !word.empty(); word = words.next()) {
    const std::string text(word);
    char* end = nullptr;
    const float value = std::strtof(text.c_str(), &end);
    if (end != text.c_str() + text.size() || !std::isfinite(value))
      throw StatementError{what + " must be finite numbers, got '" + shown(word) + "'"};
  }
}

// A read-only stream over text where it lies (std::istringstream would copy it).
class TextStreamBuf : public std::streambuf {
 public:
  explicit TextStreamBuf(std::string_view text) {
    char* begin = const_cast<char*>(text.data());  // a get area takes char*; it is only read
    setg(begin, begin, begin + text.size());
  }
};

// A piece of the OBJ (whole lines), checked and parsed by tinyobjloader: what its statements say,
// in file order, for the replay (ObjState) to resolve. Positions are as read; normals already
// scaled to unit length; face corners are the raw OBJ indices (0 where a face gives no normal or
// uv, as tinyobjloader reports it).
struct ParsedChunk {
  int lines = 0;                // lines ended in the chunk ('\n')
  std::vector<Op> ops;          // one per statement the replay acts on
  std::vector<int> opLines;     // the line of each, counted from the chunk's first (1)
  std::vector<Vec3> positions;  // of the Vertex ops, in order; likewise
  std::vector<Vec3> normals;
  std::vector<Point2> uvs;
  std::vector<uint32_t> faceSizes;                  // corners of each face
  std::vector<int> faceVertices;                    // the corners of every face, one after another
  std::vector<int> faceNormals, faceUvs;            // likewise, or empty while no face gave any
  std::vector<std::string_view> tinyobjStatements;  // usemtl and mtllib, for the replay to parse
  std::array<size_t, 4> geometryOps{};              // Vertex, Normal, Uv and Face ops so far
  // The first failed check; the chunk was read up to that statement.
  std::optional<StatementError> error;
  int errorLine = 0;
  // What else parsing it threw (out of memory; callbacks not matching the ops), for the replay
  // to rethrow in its turn.
  std::exception_ptr failure;

  void addOp(Op op, int line) {
    ops.push_back(op);
    opLines.push_back(line);
    if (op != Op::Tinyobj) ++geometryOps[size_t(op)];
  }
  // Whether tinyobjloader made exactly one callback for each geometry op: the replay takes each
  // op's data in turn, so one statement without (or with two) would shift all that follows.
  bool callbacksMatchOps() const {
    return positions.size() == geometryOps[size_t(Op::Vertex)] &&
           normals.size() == geometryOps[size_t(Op::Normal)] &&
           uvs.size() == geometryOps[size_t(Op::Uv)] &&
           faceSizes.size() == geometryOps[size_t(Op::Face)];
  }

  void addFace(const tinyobj::index_t* indices, int count) {
    faceSizes.push_back(static_cast<uint32_t>(count));
    auto append = [&](int tinyobj::index_t::*member, std::vector<int>& list) {
      bool any = false;
      for (int k = 0; k < count; ++k) any |= indices[k].*member != 0;
      if (!any && list.empty()) return;
      list.resize(faceVertices.size(), 0);  // the earlier faces gave none
      for (int k = 0; k < count; ++k) list.push_back(indices[k].*member);
    };
    append(&tinyobj::index_t::normal_index, faceNormals);
    append(&tinyobj::index_t::texcoord_index, faceUvs);
    for (int k = 0; k < count; ++k) faceVertices.push_back(indices[k].vertex_index);
  }
};

tinyobj::callback_t chunkCallbacks() {
  tinyobj::callback_t cb;
  cb.vertex_cb = [](void* user, tinyobj::real_t x, tinyobj::real_t y, tinyobj::real_t z,
                    tinyobj::real_t) {
    static_cast<ParsedChunk*>(user)->positions.push_back({x, y, z});
  };
  cb.normal_cb = [](void* user, tinyobj::real_t x, tinyobj::real_t y, tinyobj::real_t z) {
    // Finite (checkNumbers saw the line); scaled by its largest component first, so that the
    // length of a normal near FLT_MAX cannot overflow. A zero normal is kept as it is: the faces
    // using it shade flat where it dominates.
    const Vec3 n{x, y, z};
    const float largest = maxComponent(abs(n));
    static_cast<ParsedChunk*>(user)->normals.push_back(largest > 0 ? normalize(n / largest) : n);
  };
  cb.texcoord_cb = [](void* user, tinyobj::real_t u, tinyobj::real_t v, tinyobj::real_t) {
    static_cast<ParsedChunk*>(user)->uvs.push_back({u, v});
  };
  cb.index_cb = [](void* user, tinyobj::index_t* indices, int count) {
    static_cast<ParsedChunk*>(user)->addFace(indices, count);
  };
  return cb;
}

// The lines of a chunk that start with "v " and with "f ": the vertices and (at least) the
// triangles of a plain OBJ, for reserving the mesh and the chunk's records.
struct PlainCounts {
  size_t vertices = 0, faces = 0;
};
PlainCounts plainCounts(std::string_view text) {
  PlainCounts counts;
  for (size_t at = 0; at + 1 < text.size();) {
    counts.vertices += text[at] == 'v' && text[at + 1] == ' ';
    counts.faces += text[at] == 'f' && text[at + 1] == ' ';
    const size_t newline = text.find('\n', at);
    if (newline == text.npos) break;
    at = newline + 1;
  }
  return counts;
}

// Checks the statements of `text` and has tinyobjloader parse the geometry ones (v, vt, vn, f,
// each of which makes exactly one callback), consecutive ones in one call on the text as it lies:
// a call per statement cost more than the parse itself. Blank lines and comments may lie within
// such a run (tinyobjloader skips them); any other statement ends it, and is left out.
ParsedChunk parseChunk(std::string_view text, const PlainCounts& counts) {
  const tinyobj::callback_t callbacks = chunkCallbacks();
  ParsedChunk chunk;
  // Room for the records of a plain OBJ (triangles, vertices without normals or uvs): vectors
  // grown by doubling were copied and faulted in again and again.
  chunk.ops.reserve(counts.vertices + counts.faces);
  chunk.opLines.reserve(counts.vertices + counts.faces);
  chunk.positions.reserve(counts.vertices);
  chunk.faceSizes.reserve(counts.faces);
  chunk.faceVertices.reserve(3 * counts.faces);
  const char* runBegin = text.data();
  size_t runOps = 0;  // ops before the run
  // Parses the run up to `end`. Should tinyobjloader fail, the run's ops are dropped and the
  // failure is the chunk's error, at the run's first statement.
  auto parseRun = [&](const char* end) {
    if (chunk.ops.size() > runOps) {
      TextStreamBuf buffer(std::string_view(runBegin, end - runBegin));
      std::istream in(&buffer);
      std::string warn, err;
      if (!tinyobj::LoadObjWithCallback(in, callbacks, &chunk, nullptr, &warn, &err)) {
        chunk.error = StatementError{err.empty() ? "cannot parse this line" : err};
        chunk.errorLine = chunk.opLines[runOps];
        chunk.ops.resize(runOps);
        chunk.opLines.resize(runOps);
        return false;
      }
      if (!chunk.callbacksMatchOps())
        throw std::logic_error(
            "obj_mesh.cpp: tinyobjloader's callbacks do not match the statements");
    }
    runOps = chunk.ops.size();
    return true;
  };
  chunk.lines = forEachStatement(text, [&](std::string_view statement, int line) {
    Words words(statement);
    const std::string_view first = words.next();
    if (first.empty() || first[0] == '#') return true;  // blank or a comment: stays in the run
    const std::optional<Op> op = opOf(keywordOf(first, words));
    bool geometry = op && *op != Op::Tinyobj;
    if (geometry) {
      try {
        if (*op == Op::Face)
          geometry = checkFaceIndices(words) > 0;  // a face of no corners makes no callback
        else
          checkNumbers(*op, words);
      } catch (StatementError& e) {
        if (!parseRun(statement.data())) return false;
        chunk.error = std::move(e);
        chunk.errorLine = line;
        return false;
      }
    }
    if (geometry) {
      chunk.addOp(*op, line);
      return true;
    }
    // Not in a run: not read by strata (never reaches tinyobjloader), or usemtl / mtllib, which
    // the replay passes on by itself, in order (they name materials and read files).
    if (!parseRun(statement.data())) return false;
    runBegin = statement.data() + statement.size();
    if (op == Op::Tinyobj) {
      chunk.addOp(Op::Tinyobj, line);
      chunk.tinyobjStatements.push_back(statement);
      runOps = chunk.ops.size();
    }
    return true;
  });
  if (!chunk.error) parseRun(text.data() + text.size());
  return chunk;
}

// The text cut into chunks of whole lines of about kChunkBytes each (a line is never cut).
constexpr size_t kChunkBytes = size_t(1) << 20;
std::vector<std::string_view> chunksOf(std::string_view text) {
  std::vector<std::string_view> chunks;
  while (!text.empty()) {
    const size_t newline = text.size() <= kChunkBytes ? text.npos : text.find('\n', kChunkBytes);
    const size_t end = newline == text.npos ? text.size() : newline + 1;
    chunks.push_back(text.substr(0, end));
    text.remove_prefix(end);
  }
  return chunks;
}

// The replay: the statements of the parsed chunks, in file order, resolved into the scene's mesh
// (indices, materials, degenerate faces), each error naming the statement's line.
struct ObjState {
  ObjState(const std::string& path_, std::optional<uint32_t> overrideMaterial_,
           const ObjMaterialResolver& resolver_, Scene& scene_)
      : path(path_), overrideMaterial(overrideMaterial_), resolver(resolver_), scene(scene_) {}

  const std::string& path;
  const std::optional<uint32_t> overrideMaterial;
  const ObjMaterialResolver& resolver;
  Scene& scene;
  int line = 0;
  uint32_t firstVertex = 0;               // index of this file's vertex 1 in scene.mesh.positions
  uint32_t firstNormal = 0, firstUv = 0;  // likewise in scene.mesh.normals and scene.mesh.uvs
  uint32_t vertices = 0;                  // defined so far in this file
  uint32_t normalCount = 0, uvCount = 0;
  std::map<std::string, tinyobj::material_t> mtlMaterials;
  std::map<std::string, uint32_t> resolved;  // usemtl name → scene material
  const std::map<std::string, std::string>* mtlPathOf = nullptr;
  const std::map<std::string, MtlMaps>* mtlMapsOf = nullptr;
  const FileSource* files = nullptr;
  std::map<std::pair<std::string, int>, int> textureOf;  // (image path, MapUse) → scene texture
  int64_t texels = 0;                                    // of this OBJ's textures so far
  std::optional<uint32_t> current;                       // material of the faces that follow
  // The resolved corners of the face being added, kept to spare three allocations per face.
  std::vector<uint32_t> faceVertices, faceNormals, faceUvs;

  [[noreturn]] void fail(const std::string& message) const {
    throw InputError(path, "line " + std::to_string(line), message);
  }

  uint32_t vertexCount() const { return vertices; }

  // OBJ indices count from 1; negative ones count back from the last one defined so far.
  // `what` names the list: vertices (v), normals (vn) or texture coordinates (vt).
  struct List {
    const char* one;
    const char* many;
  };
  static constexpr List kVertices{"vertex", "vertices"}, kNormals{"normal", "normals"},
      kUvs{"texture coordinate", "texture coordinates"};
  uint32_t resolveIndex(int raw, long long n, List what) const {
    const long long i = raw > 0 ? raw - 1LL : n + raw;
    if (raw == 0) fail(std::string(what.one) + " index 0 is not allowed (OBJ indices start at 1)");
    if (i < 0 || i >= n)
      fail(std::string(what.one) + " index " + std::to_string(raw) + " is out of range (" +
           std::to_string(n) + " " + what.many + " defined so far)");
    return static_cast<uint32_t>(i);
  }

  // Per-corner normal or uv indices of a face (`raw`, null when no face so far gave any): all of
  // its corners, resolved into `out`, or none (false). A face giving them for only some corners
  // is refused.
  bool cornerIndices(const int* raw, int count, long long n, List what,
                     std::vector<uint32_t>& out) const {
    if (!raw) return false;
    int given = 0;
    for (int k = 0; k < count; ++k) given += raw[k] != 0;
    if (given == 0) return false;
    if (given != count)
      fail(std::string("a face gives ") + what.many + " for only some of its corners");
    out.resize(count);
    for (int k = 0; k < count; ++k) out[k] = resolveIndex(raw[k], n, what);
    return true;
  }

  uint32_t useMaterial(const std::string& name) {
    if (auto it = resolved.find(name); it != resolved.end()) return it->second;
    std::optional<uint32_t> id = resolver.fromScene(name);
    if (!id) {
      auto mtl = mtlMaterials.find(name);
      if (mtl == mtlMaterials.end())
        fail("material '" + name + "' is defined neither in the scene's materials nor in an MTL");
      Material m = materialFromMtl(mtl->second);
      checkMtlMaterial(m, mtlPathOf->at(name));
      if (auto maps = mtlMapsOf->find(name); maps != mtlMapsOf->end())
        applyMtlMaps(maps->second, mtlPathOf->at(name), m);
      id = resolver.addMtlMaterial(m);
    }
    return resolved[name] = *id;
  }

  // How a map's image is read: sRGB colour, data as it is (normals), or coverage (map_d: the
  // alpha channel where the image has one, an RGBA colour map named again, else its grey level).
  enum class MapUse { Colour, Data, Coverage };

  // A map's image, decoded; its scene texture, once per (image, use) for this OBJ.
  TextureImage mtlImage(const MtlMap& map, const std::string& mtlPath, MapUse use) {
    std::string bytes;
    try {
      bytes = files->read(map.path);
    } catch (const InputError&) {
      throw InputError(
          mtlPath, map.place,
          "cannot read the " + map.keyword + " image '" + map.file + "' (" + map.path + ")");
    }
    TextureImage image = decodeSceneTexture(
        std::span(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()), map.path,
        use == MapUse::Colour, true, texels);
    if (use == MapUse::Coverage && std::all_of(image.texels.begin(), image.texels.end(),
                                               [](const Rgba& t) { return t.a == 1; }))
      for (Rgba& t : image.texels) t.a = t.rgb.x;
    return image;
  }
  int mtlTexture(const MtlMap& map, const std::string& mtlPath, MapUse use,
                 std::optional<TextureImage> decoded = std::nullopt) {
    const auto key = std::make_pair(map.path, int(use));
    if (auto it = textureOf.find(key); it != textureOf.end()) return it->second;
    scene.textures.push_back(
        std::make_shared<const Texture>(decoded ? std::move(*decoded) : mtlImage(map, mtlPath, use),
                                        TextureWrap::Repeat, TextureWrap::Repeat));
    return textureOf[key] = int(scene.textures.size() - 1);
  }

  // An MTL material's texture maps, read into its MaterialTextures (docs/scene-format.md): each
  // map scales what its statement's value does, on the one lobe materialFromMtl chose; a map the
  // lobe has no use for warns. OBJ's vt origin is the image's bottom-left, the texture code's
  // (glTF's) its top-left: every lookup flips v.
  void applyMtlMaps(const MtlMaps& maps, const std::string& mtlPath, Material& m) {
    const UvTransform flipV{{1, 0, 0, 0, -1, 1}, false};
    MaterialTextures& t = m.textures;
    auto ignored = [&](const MtlMap& map, const std::string& why) {
      scene.warnings.push_back(mtlPath + ": " + map.place + ": " + map.keyword + " is ignored (" +
                               why + ")");
    };
    auto colourMap = [&](MtlMapSlot slot, bool usedByLobe, const char* lobes) {
      auto it = maps.find(slot);
      if (it == maps.end()) return;
      if (!usedByLobe)
        return ignored(it->second, std::string("only ") + lobes + " read it; this is " +
                                       std::string(m.kindName()));
      t.baseColor = mtlTexture(it->second, mtlPath, MapUse::Colour);
      t.baseColorUv = flipV;
    };
    colourMap(MtlMapSlot::Kd, m.as<DiffuseMaterial>() != nullptr, "diffuse materials");
    colourMap(MtlMapSlot::Ks, m.as<GlossyMaterial>() != nullptr, "glossy materials");
    if (auto it = maps.find(MtlMapSlot::D); it != maps.end()) {
      // Coverage: the image's alpha where it has one (an RGBA colour map named again), else its
      // grey level; cut out below ½, as glTF's MASK by default.
      t.alphaMap = mtlTexture(it->second, mtlPath, MapUse::Coverage);
      t.alphaMapUv = flipV;
      t.alphaCutoff = 0.5f;
    }
    const auto norm = maps.find(MtlMapSlot::Norm), bump = maps.find(MtlMapSlot::Bump);
    if (norm != maps.end()) {
      t.normal = mtlTexture(norm->second, mtlPath, MapUse::Data);
      if (bump != maps.end()) ignored(bump->second, "norm gives the normal map");
    } else if (bump != maps.end()) {
      // A tangent-space normal map is never grey (its flat (0, 0, 1) is (½, ½, 1)); a grey
      // image is a height map, bumped by -bm × its grey level in scene units.
      TextureImage image = mtlImage(bump->second, mtlPath, MapUse::Data);
      const bool grey = std::all_of(image.texels.begin(), image.texels.end(), [](const Rgba& t) {
        return t.rgb.x == t.rgb.y && t.rgb.y == t.rgb.z;
      });
      (grey ? t.bump : t.normal) =
          mtlTexture(bump->second, mtlPath, MapUse::Data, std::move(image));
      (grey ? t.bumpScale : t.normalScale) = bump->second.bumpScale;
    }
    if (t.normal != MaterialTextures::kNone) t.normalUv = flipV;
    if (t.bump != MaterialTextures::kNone) t.bumpUv = flipV;
  }

  void addVertex(const Vec3& p) {
    scene.mesh.positions.push_back(p);
    ++vertices;
  }

  // A face's corners as raw OBJ indices; `normals` and `uvs` are null when no face so far gave
  // any, and 0 at corners without.
  void addFace(const int* vertices, const int* normals, const int* uvs, int count) {
    if (count < 3) fail("a face needs at least 3 vertices");
    const std::optional<uint32_t> material = overrideMaterial ? overrideMaterial : current;
    if (!material)
      fail("face without a material (no usemtl before it, no \"material\" in the scene)");
    faceVertices.resize(count);
    for (int k = 0; k < count; ++k)
      faceVertices[k] = resolveIndex(vertices[k], vertexCount(), kVertices);
    const bool vn = cornerIndices(normals, count, normalCount, kNormals, faceNormals);
    const bool vt = cornerIndices(uvs, count, uvCount, kUvs, faceUvs);
    constexpr uint32_t kNone = TriangleMesh::kNone;
    // Fan triangle (0, k, k + 1)'s corners of a per-corner list, offset by `first`.
    auto fan = [&](bool given, const std::vector<uint32_t>& list, uint32_t first,
                   int k) -> TriangleMesh::Corners {
      if (!given) return {kNone, kNone, kNone};
      return {first + list[0], first + list[size_t(k)], first + list[size_t(k) + 1]};
    };
    for (int k = 1; k + 1 < count; ++k)  // fan triangulation: exact for convex polygons
      if (!scene.mesh.addTriangle(fan(true, faceVertices, firstVertex, k), *material,
                                  {.normals = fan(vn, faceNormals, firstNormal, k),
                                   .uvs = fan(vt, faceUvs, firstUv, k)}))
        ++scene.skippedDegenerateTriangles;
  }

  // The chunk's statements in order, its lines counted from `lineBase` + 1; `parseAlone` gets its
  // usemtl and mtllib statements. At its end, the failed check that stopped it, if any.
  template <class ParseAlone>
  void replay(const ParsedChunk& chunk, int lineBase, const ParseAlone& parseAlone) {
    if (chunk.failure) std::rethrow_exception(chunk.failure);
    size_t vertex = 0, normal = 0, uv = 0, face = 0, corner = 0, statement = 0;
    for (size_t i = 0; i < chunk.ops.size(); ++i) {
      line = lineBase + chunk.opLines[i];
      switch (chunk.ops[i]) {
        case Op::Vertex:
          addVertex(chunk.positions[vertex++]);
          break;
        case Op::Normal:
          scene.mesh.normals.push_back(chunk.normals[normal++]);
          ++normalCount;
          break;
        case Op::Uv:
          scene.mesh.uvs.push_back(chunk.uvs[uv++]);
          ++uvCount;
          break;
        case Op::Face: {
          const uint32_t count = chunk.faceSizes[face++];
          addFace(&chunk.faceVertices[corner],
                  chunk.faceNormals.empty() ? nullptr : &chunk.faceNormals[corner],
                  chunk.faceUvs.empty() ? nullptr : &chunk.faceUvs[corner], int(count));
          corner += count;
          break;
        }
        case Op::Tinyobj:
          parseAlone(chunk.tinyobjStatements[statement++]);
          break;
      }
    }
    if (chunk.error) {
      line = lineBase + chunk.errorLine;
      fail(chunk.error->message);
    }
  }
};

}  // namespace

void appendObjMesh(const FileSource& files, const std::string& path, const std::string& content,
                   std::optional<uint32_t> overrideMaterial, const ObjMaterialResolver& resolver,
                   Scene& scene) {
  if (content.find('\0') != std::string::npos)
    throw InputError(path, "", "binary data in an OBJ file (expected text)");

  ObjState state(path, overrideMaterial, resolver, scene);
  state.firstVertex = static_cast<uint32_t>(scene.mesh.positions.size());
  state.firstNormal = static_cast<uint32_t>(scene.mesh.normals.size());
  state.firstUv = static_cast<uint32_t>(scene.mesh.uvs.size());
  const std::vector<std::string_view> chunks = chunksOf(content);
  // Room for the vertices and (at least) the triangles up front: growing vectors of a million
  // entries by doubling copied them a dozen times and touched twice the memory.
  std::vector<PlainCounts> counts(chunks.size());
  tbb::parallel_for(size_t(0), chunks.size(),
                    [&](size_t i) { counts[i] = plainCounts(chunks[i]); });
  size_t vertices = 0, faces = 0;
  for (const PlainCounts& c : counts) vertices += c.vertices, faces += c.faces;
  scene.mesh.positions.reserve(scene.mesh.positions.size() + vertices);
  scene.mesh.triangles.reserve(scene.mesh.triangles.size() + faces);
  scene.mesh.materialIds.reserve(scene.mesh.materialIds.size() + faces);

  tinyobj::callback_t cb;
  cb.usemtl_cb = [](void* user, const char* name, int) {
    auto& s = *static_cast<ObjState*>(user);
    s.current = s.useMaterial(name);
  };
  cb.mtllib_cb = [](void* user, const tinyobj::material_t* materials, int count) {
    auto& s = *static_cast<ObjState*>(user);
    for (int i = 0; i < count; ++i) s.mtlMaterials.emplace(materials[i].name, materials[i]);
  };
  MtlReader mtlReader(files, path, state.line, scene.warnings);
  state.mtlPathOf = &mtlReader.mtlPathOf;
  state.mtlMapsOf = &mtlReader.mapsOf;
  state.files = &files;
  auto parseAlone = [&](std::string_view statement) {
    TextStreamBuf buffer(statement);
    std::istream in(&buffer);
    std::string warn, err;
    if (!tinyobj::LoadObjWithCallback(in, cb, &state, &mtlReader, &warn, &err))
      state.fail(err.empty() ? "cannot parse this line" : err);
  };
  // Chunks are parsed in parallel and replayed in order as they come, a few in flight at a time:
  // so the replay overlaps the parse, and only those few chunks' records take memory at once.
  // No exception leaves a stage (TBB would not destroy the chunks in flight): the first one, in
  // file order, stops the input and is rethrown once the pipeline has drained.
  size_t next = 0;
  int lineBase = 0;
  std::atomic<bool> failed = false;
  std::exception_ptr failure;
  auto take = [&](tbb::flow_control& control) {
    if (next == chunks.size() || failed) control.stop();
    return next++;
  };
  auto parse = [&](size_t i) {
    ParsedChunk chunk;
    try {
      chunk = parseChunk(chunks[i], counts[i]);
    } catch (...) {
      chunk.failure = std::current_exception();
    }
    return chunk;
  };
  auto replay = [&](const ParsedChunk& chunk) {
    if (failed) return;
    try {
      state.replay(chunk, lineBase, parseAlone);
      lineBase += chunk.lines;
    } catch (...) {
      failure = std::current_exception();
      failed = true;
    }
  };
  tbb::parallel_pipeline(
      2 * size_t(tbb::info::default_concurrency()),
      tbb::make_filter<void, size_t>(tbb::filter_mode::serial_in_order, take) &
          tbb::make_filter<size_t, ParsedChunk>(tbb::filter_mode::parallel, parse) &
          tbb::make_filter<ParsedChunk, void>(tbb::filter_mode::serial_in_order, replay));
  if (failure) std::rethrow_exception(failure);
}

}  // namespace strata
