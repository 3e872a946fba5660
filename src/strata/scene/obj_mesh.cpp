// tinyobjloader behind one file. We drive its callback API one line at a time: that keeps the OBJ
// line number for every message, and gives us the usemtl *name* even when no MTL defines it
// (scene.json materials are looked up by that name first).
#include "strata/scene/obj_mesh.h"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <sstream>
#include <string_view>
#include <vector>

#include "strata/core/error.h"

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

// Lines as tinyobjloader splits them: at '\n', '\r' and "\r\n".
std::vector<std::string_view> statementLines(std::string_view text) {
  std::vector<std::string_view> lines;
  size_t start = 0;
  for (size_t i = 0; i <= text.size(); ++i)
    if (i == text.size() || text[i] == '\n' || text[i] == '\r') {
      lines.push_back(text.substr(start, i - start));
      start = i + 1;
    }
  return lines;
}

// The words of a line, split at spaces and tabs (tinyobjloader's IS_SPACE); the first is the
// statement keyword, which tinyobjloader only recognises when a space or tab follows it.
std::vector<std::string_view> wordsOf(std::string_view line) {
  std::vector<std::string_view> words;
  for (size_t i = 0; i < line.size();) {
    i = line.find_first_not_of(" \t", i);
    if (i == std::string_view::npos) break;
    const size_t end = std::min(line.find_first_of(" \t", i), line.size());
    words.push_back(line.substr(i, end - i));
    i = end;
  }
  if (!words.empty() && words[0].data() + words[0].size() == line.data() + line.size())
    words[0] = {};  // a keyword with nothing after it is no statement
  return words;
}

std::string shown(std::string_view word) {
  return word.size() <= 32 ? std::string(word) : std::string(word.substr(0, 32)) + "...";
}

// An exponent with more than 9 significant digits is where tinyobjloader's parser overflows; any
// such number is 0, inf or NaN as a float anyway.
bool exponentTooLong(std::string_view word) {
  const size_t e = word.find_first_of("eE");
  if (e == std::string_view::npos) return false;
  size_t i = e + 1;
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

// The MTL text as LoadMtl gets it: used statements only, their numbers checked.
std::string checkedMtl(std::string_view content, const std::string& mtlPath) {
  std::string kept, material;
  int line = 0;
  size_t lineStart = 0;
  for (size_t lineEnd = 0; lineStart <= content.size(); lineStart = lineEnd + 1) {
    lineEnd = std::min(content.find('\n', lineStart), content.size());
    ++line;
    for (std::string_view statement :
         statementLines(content.substr(lineStart, lineEnd - lineStart))) {
      const std::vector<std::string_view> words = wordsOf(statement);
      if (words.empty() || !isMtlStatementUsed(words[0])) continue;
      if (words[0] == "newmtl") {
        material = std::string(statement.substr(statement.find("newmtl") + 7));
        material.erase(material.find_last_not_of(" \t") + 1);
      } else {
        for (size_t k = 1; k < words.size(); ++k)
          if (exponentTooLong(words[k]))
            throw InputError(
                mtlPath,
                (material.empty() ? "" : "newmtl " + material + ", ") + "line " +
                    std::to_string(line),
                "number '" + shown(words[k]) + "' has an exponent of more than 9 digits");
      }
      kept.append(statement).push_back('\n');
    }
  }
  return kept;
}

// Reads "mtllib" files through the FileSource, relative to the OBJ.
class MtlReader : public tinyobj::MaterialReader {
 public:
  MtlReader(const FileSource& files, std::string objPath, const int& line)
      : files_(files), objPath_(std::move(objPath)), line_(line) {}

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
    std::istringstream in(checkedMtl(content, path));
    const size_t before = materials->size();
    tinyobj::LoadMtl(materialMap, materials, &in, warn, nullptr);
    // Each material's own file, for its messages (with two mtllib lines, the last one read used
    // to be named for every material). The first definition of a name wins, as in mtlMaterials.
    for (size_t i = before; i < materials->size(); ++i)
      mtlPathOf.emplace((*materials)[i].name, path);
    return true;
  }
  std::map<std::string, std::string> mtlPathOf;  // material name → the MTL file defining it

 private:
  const FileSource& files_;
  std::string objPath_;
  const int& line_;
};

// Records the corner indices of fan triangle (0, k, k + 1), mesh triangle `triangle`, in `list`
// (normalIndices or uvIndices): empty while no triangle has any, then one entry per triangle.
void addCorners(std::vector<TriangleMesh::Corners>& list,
                const std::optional<std::vector<uint32_t>>& corners, uint32_t first, int k,
                size_t triangle) {
  if (!corners && list.empty()) return;
  constexpr uint32_t kNone = TriangleMesh::kNone;
  list.resize(triangle, {kNone, kNone, kNone});  // the triangles before the first that had them
  TriangleMesh::Corners entry{kNone, kNone, kNone};
  if (corners) entry = {first + (*corners)[0], first + (*corners)[k], first + (*corners)[k + 1]};
  list.push_back(entry);
}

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
  std::vector<bool> finiteVertex;
  uint32_t normalCount = 0, uvCount = 0;
  std::map<std::string, tinyobj::material_t> mtlMaterials;
  std::map<std::string, uint32_t> resolved;  // usemtl name → scene material
  const std::map<std::string, std::string>* mtlPathOf = nullptr;
  std::optional<uint32_t> current;  // material of the faces that follow
  // While a batch of statements is parsed, their line numbers in order: each statement of a
  // batch makes exactly one callback, which takes the next one (so errors name the right line).
  const std::vector<int>* batchLines = nullptr;
  size_t batchCursor = 0;
  void nextStatement() {
    if (batchLines) line = (*batchLines)[batchCursor++];
  }

  [[noreturn]] void fail(const std::string& message) const {
    throw InputError(path, "line " + std::to_string(line), message);
  }

  uint32_t vertexCount() const { return static_cast<uint32_t>(finiteVertex.size()); }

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
  uint32_t resolveIndex(int raw) const { return resolveIndex(raw, vertexCount(), kVertices); }

  // Per-corner normal or uv indices of a face: all of its corners, or none (tinyobjloader reports
  // an absent index as 0). A face giving them for only some corners is refused.
  std::optional<std::vector<uint32_t>> cornerIndices(const tinyobj::index_t* indices, int count,
                                                     int tinyobj::index_t::*member, long long n,
                                                     List what) const {
    int given = 0;
    for (int k = 0; k < count; ++k) given += indices[k].*member != 0;
    if (given == 0) return std::nullopt;
    if (given != count)
      fail(std::string("a face gives ") + what.many + " for only some of its corners");
    std::vector<uint32_t> out(count);
    for (int k = 0; k < count; ++k) out[k] = resolveIndex(indices[k].*member, n, what);
    return out;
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
      id = resolver.addMtlMaterial(m);
    }
    return resolved[name] = *id;
  }

  void addFace(const tinyobj::index_t* indices, int count) {
    if (count < 3) fail("a face needs at least 3 vertices");
    const std::optional<uint32_t> material = overrideMaterial ? overrideMaterial : current;
    if (!material)
      fail("face without a material (no usemtl before it, no \"material\" in the scene)");
    std::vector<uint32_t> v(count);
    for (int k = 0; k < count; ++k) v[k] = resolveIndex(indices[k].vertex_index);
    const auto vn =
        cornerIndices(indices, count, &tinyobj::index_t::normal_index, normalCount, kNormals);
    const auto vt = cornerIndices(indices, count, &tinyobj::index_t::texcoord_index, uvCount, kUvs);
    TriangleMesh& mesh = scene.mesh;
    for (int k = 1; k + 1 < count; ++k) {  // fan triangulation: exact for convex polygons
      const uint32_t a = v[0], b = v[k], c = v[k + 1];
      if (!finiteVertex[a] || !finiteVertex[b] || !finiteVertex[c]) {
        ++scene.skippedDegenerateTriangles;
        continue;
      }
      const Vec3 pa = mesh.positions[firstVertex + a], pb = mesh.positions[firstVertex + b],
                 pc = mesh.positions[firstVertex + c];
      const float area2 = length(cross(pb - pa, pc - pa));
      if (!(area2 > 0) || !std::isfinite(area2)) {
        ++scene.skippedDegenerateTriangles;
        continue;
      }
      mesh.triangles.push_back({firstVertex + a, firstVertex + b, firstVertex + c});
      mesh.materialIds.push_back(*material);
      addCorners(mesh.normalIndices, vn, firstNormal, k, mesh.triangles.size() - 1);
      addCorners(mesh.uvIndices, vt, firstUv, k, mesh.triangles.size() - 1);
    }
  }
};

// Face indices (each part of v, v/vt, v//vn, v/vt/vn) that atoi would not read as they are.
void checkFaceIndices(const std::vector<std::string_view>& words, const ObjState& state) {
  static constexpr const char* kPart[3] = {"vertex", "texture coordinate", "normal"};
  for (size_t w = 1; w < words.size(); ++w) {
    std::string_view rest = words[w];
    for (int part = 0; part < 3; ++part) {
      const size_t slash = rest.find('/');
      const std::string_view index = rest.substr(0, slash);
      size_t k = index.empty() || (index[0] != '+' && index[0] != '-') ? 0 : 1;  // as atoi
      long long value = 0;
      for (; k < index.size() && index[k] >= '0' && index[k] <= '9'; ++k) {
        value = value * 10 + (index[k] - '0');
        if (value > std::numeric_limits<int>::max())
          state.fail(std::string(kPart[part]) + " index " + shown(index) + " is out of range");
      }
      if (slash == std::string_view::npos) break;
      rest = rest.substr(slash + 1);
    }
  }
}

// vn takes exactly 3 numbers, vt 1 to 3; each must be a finite float as a whole word
// (tinyobjloader would read "nan", "abc" or "1x" as 0, and fill missing ones with 0).
void checkNumbers(const std::vector<std::string_view>& words, const ObjState& state) {
  const bool normal = words[0] == "vn";
  const std::string what = normal ? "normal (vn)" : "texture coordinate (vt)";
  const size_t count = words.size() - 1;
  if (normal ? count != 3 : (count < 1 || count > 3))
    state.fail(what + (normal ? " needs 3 numbers" : " needs 1 to 3 numbers") + ", got " +
               std::to_string(count));
  for (size_t k = 1; k < words.size(); ++k) {
    const std::string word(words[k]);
    char* end = nullptr;
    const float value = std::strtof(word.c_str(), &end);
    if (end != word.c_str() + word.size() || !std::isfinite(value))
      state.fail(what + " must be finite numbers, got '" + shown(words[k]) + "'");
  }
}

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
  // Room for the vertices and (at least) the triangles up front: growing vectors of a million
  // entries by doubling copied them a dozen times and touched twice the memory.
  size_t vertices = 0, faces = 0;
  for (size_t at = 0; at < content.size();) {
    vertices += content.compare(at, 2, "v ") == 0;
    faces += content.compare(at, 2, "f ") == 0;
    const size_t newline = content.find('\n', at);
    if (newline == std::string::npos) break;
    at = newline + 1;
  }
  scene.mesh.positions.reserve(scene.mesh.positions.size() + vertices);
  state.finiteVertex.reserve(vertices);
  scene.mesh.triangles.reserve(scene.mesh.triangles.size() + faces);
  scene.mesh.materialIds.reserve(scene.mesh.materialIds.size() + faces);

  tinyobj::callback_t cb;
  cb.vertex_cb = [](void* user, tinyobj::real_t x, tinyobj::real_t y, tinyobj::real_t z,
                    tinyobj::real_t) {
    auto& s = *static_cast<ObjState*>(user);
    s.nextStatement();
    const Vec3 p{x, y, z};
    s.scene.mesh.positions.push_back(p);
    // Beyond kMaxCoordinate Embree cannot trace from the surface: such a vertex is treated like
    // a non-finite one (its faces are skipped and counted).
    s.finiteVertex.push_back(isFinite(p) && maxComponent(abs(p)) <= kMaxCoordinate);
  };
  cb.normal_cb = [](void* user, tinyobj::real_t x, tinyobj::real_t y, tinyobj::real_t z) {
    auto& s = *static_cast<ObjState*>(user);
    s.nextStatement();
    // Finite (checkNumbers saw the line); scaled by its largest component first, so that the
    // length of a normal near FLT_MAX cannot overflow. A zero normal is kept as it is: the faces
    // using it shade flat where it dominates.
    const Vec3 n{x, y, z};
    const float largest = maxComponent(abs(n));
    s.scene.mesh.normals.push_back(largest > 0 ? normalize(n / largest) : n);
    ++s.normalCount;
  };
  cb.texcoord_cb = [](void* user, tinyobj::real_t u, tinyobj::real_t v, tinyobj::real_t) {
    auto& s = *static_cast<ObjState*>(user);
    s.nextStatement();
    s.scene.mesh.uvs.push_back({u, v});
    ++s.uvCount;
  };
  cb.index_cb = [](void* user, tinyobj::index_t* indices, int count) {
    auto& s = *static_cast<ObjState*>(user);
    s.nextStatement();
    s.addFace(indices, count);
  };
  cb.usemtl_cb = [](void* user, const char* name, int) {
    auto& s = *static_cast<ObjState*>(user);
    s.current = s.useMaterial(name);
  };
  cb.mtllib_cb = [](void* user, const tinyobj::material_t* materials, int count) {
    auto& s = *static_cast<ObjState*>(user);
    for (int i = 0; i < count; ++i) s.mtlMaterials.emplace(materials[i].name, materials[i]);
  };

  MtlReader mtlReader(files, path, state.line);
  state.mtlPathOf = &mtlReader.mtlPathOf;
  // Statements go to tinyobjloader in batches (v, vt, vn and f, each of which makes exactly one
  // callback) and one by one (usemtl, mtllib, and a face without indices, which makes none): one
  // call per statement cost more than the parse itself (1M triangles: 2.3 s → see README).
  std::istringstream statementStream;
  std::string batch;
  std::vector<int> batchLines;
  auto parse = [&](const std::string& text, const std::vector<int>* lines) {
    state.batchLines = lines;
    state.batchCursor = 0;
    statementStream.clear();
    statementStream.str(text);
    std::string warn, err;
    const bool ok =
        tinyobj::LoadObjWithCallback(statementStream, cb, &state, &mtlReader, &warn, &err);
    state.batchLines = nullptr;
    if (!ok) state.fail(err.empty() ? "cannot parse this line" : err);
  };
  auto flush = [&] {
    if (batch.empty()) return;
    const int current = state.line;
    parse(batch, &batchLines);
    state.line = current;
    batch.clear();
    batchLines.clear();
  };
  const std::string_view text(content);
  for (size_t start = 0; start < text.size();) {  // lines as std::getline splits them, uncopied
    const size_t end = std::min(text.find('\n', start), text.size());
    const std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++state.line;
    for (std::string_view statement : statementLines(line)) {
      const std::vector<std::string_view> words = wordsOf(statement);
      if (words.empty()) continue;
      const std::string_view keyword = words[0];
      const bool geometry = keyword == "v" || keyword == "vn" || keyword == "vt" || keyword == "f";
      if (!geometry && keyword != "usemtl" && keyword != "mtllib")
        continue;  // not read by strata: never reaches tinyobjloader
      try {  // the checks see the line first; an error in an earlier, batched line comes first
        if (keyword == "v" || keyword == "vn" || keyword == "vt") {
          for (size_t k = 1; k < words.size(); ++k)
            if (exponentTooLong(words[k]))
              state.fail("number '" + shown(words[k]) + "' has an exponent of more than 9 digits");
          if (keyword != "v") checkNumbers(words, state);
        } else if (keyword == "f") {
          checkFaceIndices(words, state);
        }
      } catch (const InputError&) {
        flush();
        throw;
      }
      if (geometry && words.size() > 1) {
        batch.append(statement).push_back('\n');
        batchLines.push_back(state.line);
        if (batch.size() > (1 << 20)) flush();
      } else {
        flush();
        parse(std::string(statement), nullptr);
      }
    }
  }
  flush();
}

}  // namespace strata
