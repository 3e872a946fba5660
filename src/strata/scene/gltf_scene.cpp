// tinygltf behind one file. tinygltf parses the JSON (or GLB container) and reads buffers and
// images through our FileSource; every index and byte range it hands back is checked here before
// use, since tinygltf validates structure, not ranges.
#include "strata/scene/gltf_scene.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <tuple>

#include "strata/core/error.h"
#include "strata/scene/json_reader.h"
#include "strata/scene/scene_texture.h"

namespace strata {

namespace {

// ---- Reading files through the FileSource -------------------------------------------------------

bool fileExists(const std::string&, void*) { return true; }  // ReadWholeFile reports a missing one
std::string expandFilePath(const std::string& path, void*) { return path; }
bool readWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                   void* user) {
  try {
    const std::string content = static_cast<const FileSource*>(user)->read(path);
    out->assign(content.begin(), content.end());
    return true;
  } catch (const InputError& e) {
    *err += e.what();
    return false;
  }
}
bool writeWholeFile(std::string*, const std::string&, const std::vector<unsigned char>&, void*) {
  return false;
}
// Images stay encoded until we know whether they hold colour (sRGB) or data. An image in a buffer
// view is not copied here: tinygltf 2.7 hands over the view's range unchecked against its buffer,
// so textureFor slices it itself, checked.
bool keepEncoded(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                 const unsigned char* bytes, int size, void*) {
  if (image->bufferView < 0) image->image.assign(bytes, bytes + size);
  image->as_is = true;
  return true;
}

// glTF extensions strata reads; a file that requires another cannot be rendered as meant.
constexpr const char* kSupportedExtensions[] = {
    "KHR_lights_punctual",  "KHR_materials_emissive_strength", "KHR_materials_transmission",
    "KHR_materials_ior",    "KHR_materials_specular",          "KHR_materials_volume",
    "KHR_texture_transform"};
// Node trees deeper than this are refused (the traversal recurses once per level).
constexpr int kMaxNodeDepth = 256;

// ---- Transforms ---------------------------------------------------------------------------------

// Column-major 4 × 4, as glTF stores it.
struct Mat4 {
  std::array<double, 16> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  double at(int row, int col) const { return m[size_t(col * 4 + row)]; }
  Mat4 operator*(const Mat4& o) const {
    Mat4 r;
    for (int row = 0; row < 4; ++row)
      for (int col = 0; col < 4; ++col) {
        double s = 0;
        for (int k = 0; k < 4; ++k) s += at(row, k) * o.at(k, col);
        r.m[size_t(col * 4 + row)] = s;
      }
    return r;
  }
  Vec3 point(const Vec3& p) const {
    return {float(at(0, 0) * p.x + at(0, 1) * p.y + at(0, 2) * p.z + at(0, 3)),
            float(at(1, 0) * p.x + at(1, 1) * p.y + at(1, 2) * p.z + at(1, 3)),
            float(at(2, 0) * p.x + at(2, 1) * p.y + at(2, 2) * p.z + at(2, 3))};
  }
  Vec3 vector(const Vec3& v) const {
    return {float(at(0, 0) * v.x + at(0, 1) * v.y + at(0, 2) * v.z),
            float(at(1, 0) * v.x + at(1, 1) * v.y + at(1, 2) * v.z),
            float(at(2, 0) * v.x + at(2, 1) * v.y + at(2, 2) * v.z)};
  }
  double determinant3() const {
    return at(0, 0) * (at(1, 1) * at(2, 2) - at(1, 2) * at(2, 1)) -
           at(0, 1) * (at(1, 0) * at(2, 2) - at(1, 2) * at(2, 0)) +
           at(0, 2) * (at(1, 0) * at(2, 1) - at(1, 1) * at(2, 0));
  }
  // Normals transform by the inverse transpose: the cofactor matrix, up to a positive factor
  // when the determinant is positive (its sign is applied by the caller's orientation rule).
  Vec3 normal(const Vec3& n) const {
    auto c = [&](int r, int col) {
      const int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (col + 1) % 3, c2 = (col + 2) % 3;
      return at(r1, c1) * at(r2, c2) - at(r1, c2) * at(r2, c1);
    };
    const double sign = determinant3() < 0 ? -1 : 1;
    return Vec3(float(sign * (c(0, 0) * n.x + c(0, 1) * n.y + c(0, 2) * n.z)),
                float(sign * (c(1, 0) * n.x + c(1, 1) * n.y + c(1, 2) * n.z)),
                float(sign * (c(2, 0) * n.x + c(2, 1) * n.y + c(2, 2) * n.z)));
  }
};

// ---- The loader ---------------------------------------------------------------------------------

class GltfReader {
 public:
  GltfReader(const tinygltf::Model& model, const std::string& path, Scene& scene)
      : model_(model), path_(path), scene_(scene) {}

  std::optional<GltfCamera> run() {
    for (const std::string& required : model_.extensionsRequired)
      if (std::find_if(std::begin(kSupportedExtensions), std::end(kSupportedExtensions),
                       [&](const char* e) { return required == e; }) ==
          std::end(kSupportedExtensions))
        fail("extensionsRequired", "needs " + required + ", which strata does not read");
    for (const std::string& used : model_.extensionsUsed)
      if (std::find_if(std::begin(kSupportedExtensions), std::end(kSupportedExtensions),
                       [&](const char* e) { return used == e; }) == std::end(kSupportedExtensions))
        warn("extension " + used + " is ignored");
    std::vector<int> roots;
    if (!model_.scenes.empty()) {
      const int s = model_.defaultScene >= 0 ? model_.defaultScene : 0;
      if (size_t(s) >= model_.scenes.size()) fail("scene", "default scene index out of range");
      roots = model_.scenes[size_t(s)].nodes;
    } else {
      // No scenes: every node that is nobody's child is a root.
      std::vector<bool> isChild(model_.nodes.size(), false);
      for (const tinygltf::Node& n : model_.nodes)
        for (int c : n.children)
          if (c >= 0 && size_t(c) < isChild.size()) isChild[size_t(c)] = true;
      for (size_t i = 0; i < isChild.size(); ++i)
        if (!isChild[i]) roots.push_back(int(i));
    }
    for (int root : roots) visit(root, Mat4{}, "scenes.nodes", 0);
    // Skinned meshes stay as stored under their node's transform (their bind pose, as Blender
    // shows a skinned model with its armature at rest), animations at the nodes' static
    // transforms: strata renders one instant of a still scene.
    if (!model_.skins.empty())
      warn(std::to_string(model_.skins.size()) +
           " skin(s) ignored: skinned meshes are rendered in their bind pose");
    if (!model_.animations.empty())
      warn(std::to_string(model_.animations.size()) +
           " animation(s) ignored: nodes keep their static transforms");
    return camera_;
  }

 private:
  [[noreturn]] void fail(const std::string& place, const std::string& message) const {
    throw InputError(path_, place, message);
  }
  static std::string at(const char* what, size_t i) {
    return std::string(what) + "[" + std::to_string(i) + "]";
  }
  size_t checkIndex(int index, size_t count, const std::string& place, const char* what) const {
    if (index < 0 || size_t(index) >= count)
      fail(place, std::string("refers to ") + what + " " + std::to_string(index) + ", but there " +
                      (count == 1 ? "is 1" : "are " + std::to_string(count)));
    return size_t(index);
  }

  Mat4 localTransform(const tinygltf::Node& node, const std::string& place) const {
    auto finite = [&](const std::vector<double>& v, const char* field, size_t size) {
      if (!v.empty() && v.size() != size)
        fail(place + "." + field, "must have " + std::to_string(size) + " numbers");
      for (double x : v)
        if (!std::isfinite(x) || std::fabs(x) > kMaxCoordinate)
          fail(place + "." + field, "must be finite numbers within ±1e17");
    };
    finite(node.matrix, "matrix", 16);
    finite(node.translation, "translation", 3);
    finite(node.rotation, "rotation", 4);
    finite(node.scale, "scale", 3);
    Mat4 m;
    if (!node.matrix.empty()) {
      std::copy(node.matrix.begin(), node.matrix.end(), m.m.begin());
      return m;
    }
    // T · R · S (glTF §3.5.3), R from the unit quaternion (x, y, z, w).
    double x = 0, y = 0, z = 0, w = 1;
    if (!node.rotation.empty()) {
      x = node.rotation[0], y = node.rotation[1], z = node.rotation[2], w = node.rotation[3];
      const double len = std::sqrt(x * x + y * y + z * z + w * w);
      if (!(len > 0)) fail(place + ".rotation", "must be a unit quaternion, not zero");
      x /= len, y /= len, z /= len, w /= len;
    }
    const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                            {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                            {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}};
    const double s[3] = {node.scale.empty() ? 1 : node.scale[0],
                         node.scale.empty() ? 1 : node.scale[1],
                         node.scale.empty() ? 1 : node.scale[2]};
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) m.m[size_t(col * 4 + row)] = r[row][col] * s[col];
    for (int row = 0; row < 3; ++row)
      m.m[size_t(12 + row)] = node.translation.empty() ? 0 : node.translation[size_t(row)];
    return m;
  }

  void visit(int index, const Mat4& parent, const std::string& from, int depth) {
    const size_t n = checkIndex(index, model_.nodes.size(), from, "node");
    const std::string place = at("nodes", n);
    // glTF's nodes form a forest: a node reached twice has two parents or is in a cycle (and
    // would multiply the work exponentially with each level of shared children).
    if (!visited_.insert(n).second)
      fail(place, "is reached twice (a node has one parent at most, and no cycles)");
    if (depth > kMaxNodeDepth)
      fail(place, "is nested deeper than " + std::to_string(kMaxNodeDepth) + " nodes");
    const tinygltf::Node& node = model_.nodes[n];
    const Mat4 world = parent * localTransform(node, place);
    if (node.mesh >= 0 || node.mesh < -1) addMesh(node.mesh, world, place + ".mesh");
    if (node.camera != -1) addCamera(node.camera, world, place + ".camera");
    if (auto it = node.extensions.find("KHR_lights_punctual"); it != node.extensions.end())
      addLight(it->second, world, place + ".extensions.KHR_lights_punctual");
    for (size_t c = 0; c < node.children.size(); ++c)
      visit(node.children[c], world, place + "." + at("children", c), depth + 1);
  }

  // ---- Accessors --------------------------------------------------------------------------------

  // The accessor's elements as doubles, `components` per element (checked against its type).
  // Normalised integer types map to [0, 1] (unsigned) as glTF §3.11 defines.
  enum class Allowed { Floats, FloatsOrNormalised, Indices };
  std::vector<double> readAccessor(int index, const std::string& place, int components,
                                   Allowed allowed) const {
    const size_t a = checkIndex(index, model_.accessors.size(), place, "accessor");
    const std::string where = at("accessors", a);
    const tinygltf::Accessor& acc = model_.accessors[a];
    if (acc.sparse.isSparse) fail(where, "sparse accessors are not supported");
    if (tinygltf::GetNumComponentsInType(uint32_t(acc.type)) != components)
      fail(where, "has type " + std::to_string(acc.type) + " where " + place + " needs " +
                      std::to_string(components) + " components");
    const int componentBytes = tinygltf::GetComponentSizeInBytes(uint32_t(acc.componentType));
    if (componentBytes <= 0) fail(where, "unknown componentType");
    const bool isFloat = acc.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
    const bool isUnsigned = acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                            acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
                            acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    // glTF §3.7.2.1: indices are unsigned integers (not normalised); attributes are floats, or
    // normalised unsigned bytes and shorts where the spec allows them (TEXCOORD_n).
    const bool ok =
        allowed == Allowed::Indices ? isUnsigned && !acc.normalized
        : allowed == Allowed::Floats
            ? isFloat
            : isFloat || (acc.normalized &&
                          acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT && isUnsigned);
    if (!ok)
      fail(where, std::string("has componentType ") + std::to_string(acc.componentType) +
                      (acc.normalized ? " (normalized)" : "") + ", not allowed for " + place);
    std::vector<double> out;
    if (acc.count == 0) return out;
    const size_t view = checkIndex(acc.bufferView, model_.bufferViews.size(), where, "bufferView");
    const tinygltf::BufferView& bv = model_.bufferViews[view];
    const size_t buffer =
        checkIndex(bv.buffer, model_.buffers.size(), at("bufferViews", view), "buffer");
    const size_t bufferSize = model_.buffers[buffer].data.size();
    const size_t elementBytes = size_t(componentBytes) * size_t(components);
    const size_t stride = bv.byteStride ? bv.byteStride : elementBytes;
    // All in unsigned arithmetic with overflow guarded: count and offsets come from the file.
    if (stride < elementBytes)
      fail(at("bufferViews", view), "byteStride is below the element size");
    if (bv.byteOffset > bufferSize || bv.byteLength > bufferSize - bv.byteOffset)
      fail(at("bufferViews", view),
           "lies beyond its buffer (" + std::to_string(bufferSize) + " bytes: truncated .bin?)");
    if (acc.count > (size_t(1) << 31) / std::max<size_t>(1, size_t(components)))
      fail(where, "count " + std::to_string(acc.count) + " is beyond the limit");
    const size_t span = (acc.count - 1) * stride + elementBytes;
    if (acc.byteOffset > bv.byteLength || span > bv.byteLength - acc.byteOffset)
      fail(where, "reads beyond its bufferView");
    const unsigned char* base = model_.buffers[buffer].data.data() + bv.byteOffset + acc.byteOffset;
    out.resize(acc.count * size_t(components));
    for (size_t i = 0; i < acc.count; ++i)
      for (int c = 0; c < components; ++c) {
        const unsigned char* p = base + i * stride + size_t(c * componentBytes);
        double v = 0;
        switch (acc.componentType) {
          case TINYGLTF_COMPONENT_TYPE_FLOAT: {
            float f;
            std::memcpy(&f, p, 4);
            v = f;
            break;
          }
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            v = acc.normalized ? *p / 255.0 : *p;
            break;
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            uint16_t s;
            std::memcpy(&s, p, 2);
            v = acc.normalized ? s / 65535.0 : s;
            break;
          }
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
            uint32_t u;
            std::memcpy(&u, p, 4);
            v = u;
            break;
          }
          default:
            fail(where, "componentType " + std::to_string(acc.componentType) +
                            " is not allowed here (" + place + ")");
        }
        if (!std::isfinite(v)) fail(where, "element " + std::to_string(i) + " is not finite");
        out[i * size_t(components) + size_t(c)] = v;
      }
    return out;
  }

  // ---- Meshes -----------------------------------------------------------------------------------

  void addMesh(int index, const Mat4& world, const std::string& place) {
    const size_t m = checkIndex(index, model_.meshes.size(), place, "mesh");
    const tinygltf::Mesh& mesh = model_.meshes[m];
    for (size_t p = 0; p < mesh.primitives.size(); ++p)
      addPrimitive(mesh.primitives[p], world, at("meshes", m) + "." + at("primitives", p));
  }

  void addPrimitive(const tinygltf::Primitive& prim, const Mat4& world, const std::string& place) {
    if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        prim.mode != TINYGLTF_MODE_TRIANGLE_FAN && prim.mode != -1) {
      warn(place + ": mode " + std::to_string(prim.mode) + " (points or lines) skipped");
      return;
    }
    auto attribute = [&](const char* name) {
      auto it = prim.attributes.find(name);
      return it == prim.attributes.end() ? -1 : it->second;
    };
    if (attribute("POSITION") < 0) fail(place, "has no POSITION attribute");
    const std::vector<double> positions =
        readAccessor(attribute("POSITION"), place + ".attributes.POSITION", 3, Allowed::Floats);
    const size_t vertexCount = positions.size() / 3;
    auto optional = [&](const char* name, int components, Allowed allowed) {
      std::vector<double> v;
      if (attribute(name) < 0) return v;
      v = readAccessor(attribute(name), place + ".attributes." + name, components, allowed);
      if (v.size() / size_t(components) != vertexCount)
        fail(place + ".attributes." + name, "has " + std::to_string(v.size() / components) +
                                                " elements for " + std::to_string(vertexCount) +
                                                " positions");
      return v;
    };
    const std::vector<double> normals = optional("NORMAL", 3, Allowed::Floats);
    const std::vector<double> uvs = optional("TEXCOORD_0", 2, Allowed::FloatsOrNormalised);
    const std::vector<double> uvs1 = optional("TEXCOORD_1", 2, Allowed::FloatsOrNormalised);
    std::vector<double> tangents = optional("TANGENT", 4, Allowed::Floats);
    // COLOR_0 (glTF §3.7.2.1): VEC3 or VEC4, float or normalised unsigned byte/short, linear;
    // it multiplies the base colour. Its alpha is not read (the alpha test sees textures only).
    std::vector<double> colours;
    int colourComponents = 3;
    if (attribute("COLOR_0") >= 0) {
      const size_t a = checkIndex(attribute("COLOR_0"), model_.accessors.size(),
                                  place + ".attributes.COLOR_0", "accessor");
      if (model_.accessors[a].type == TINYGLTF_TYPE_VEC4) colourComponents = 4;
      colours = optional("COLOR_0", colourComponents, Allowed::FloatsOrNormalised);
      for (size_t i = 0; i < colours.size(); ++i)
        if (!(colours[i] >= 0 && colours[i] <= 1))
          fail(place + ".attributes.COLOR_0",
               "element " + std::to_string(i / size_t(colourComponents)) + " lies outside [0, 1]");
      if (colourComponents == 4) warn(place + ": COLOR_0's alpha is ignored");
    }

    std::vector<uint32_t> indices;
    if (prim.indices >= 0) {
      for (double i : readAccessor(prim.indices, place + ".indices", 1, Allowed::Indices)) {
        if (i >= double(vertexCount))
          fail(place + ".indices", "index " + std::to_string(uint64_t(i)) + " is beyond the " +
                                       std::to_string(vertexCount) + " vertices");
        indices.push_back(uint32_t(i));
      }
    } else {
      for (size_t i = 0; i < vertexCount; ++i) indices.push_back(uint32_t(i));
    }

    // The triangles of the topology (glTF §3.7.2.1).
    std::vector<std::array<uint32_t, 3>> triangles;
    if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (size_t i = 2; i < indices.size(); ++i)
        triangles.push_back(i % 2 == 0 ? std::array{indices[i - 2], indices[i - 1], indices[i]}
                                       : std::array{indices[i - 1], indices[i - 2], indices[i]});
    } else if (prim.mode == TINYGLTF_MODE_TRIANGLE_FAN) {
      for (size_t i = 2; i < indices.size(); ++i)
        triangles.push_back({indices[0], indices[i - 1], indices[i]});
    } else {
      if (indices.size() % 3 != 0)
        fail(place, std::to_string(indices.size()) + " indices do not make whole triangles");
      for (size_t i = 0; i + 2 < indices.size(); i += 3)
        triangles.push_back({indices[i], indices[i + 1], indices[i + 2]});
    }

    const uint32_t material = materialFor(prim.material, place + ".material");
    TriangleMesh& out = scene_.mesh;
    const uint32_t first = uint32_t(out.positions.size());
    for (size_t v = 0; v < vertexCount; ++v) {
      const Vec3 p = world.point(
          Vec3(float(positions[3 * v]), float(positions[3 * v + 1]), float(positions[3 * v + 2])));
      out.positions.push_back(p);
    }
    const bool mirrored = world.determinant3() < 0;  // flips the winding (glTF §3.7.4)
    const uint32_t firstNormal = uint32_t(out.normals.size());
    for (size_t v = 0; v < normals.size() / 3; ++v) {
      const Vec3 n = world.normal(
          Vec3(float(normals[3 * v]), float(normals[3 * v + 1]), float(normals[3 * v + 2])));
      const float len = length(n);
      out.normals.push_back(len > 0 && std::isfinite(len) ? n / len : Vec3(0.0f));
    }
    auto appendUvs = [](const std::vector<double>& from, std::vector<Point2>& to) {
      const uint32_t firstIndex = uint32_t(to.size());
      for (size_t v = 0; v < from.size() / 2; ++v)
        to.push_back({float(from[2 * v]), float(from[2 * v + 1])});
      return firstIndex;
    };
    const uint32_t firstUv = appendUvs(uvs, out.uvs);
    const uint32_t firstUv1 = appendUvs(uvs1, out.uvs1);
    // Tangents a transform blew up are no tangent frame: the primitive falls back to ∂p/∂u.
    std::vector<std::array<float, 4>> worldTangents;
    for (size_t v = 0; v < tangents.size() / 4; ++v) {
      const Vec3 t = world.vector(
          Vec3(float(tangents[4 * v]), float(tangents[4 * v + 1]), float(tangents[4 * v + 2])));
      if (!isFinite(t)) {
        worldTangents.clear();
        break;
      }
      // A mirroring transform flips the bitangent too.
      const float w = float(tangents[4 * v + 3]) * (mirrored ? -1.0f : 1.0f);
      worldTangents.push_back({t.x, t.y, t.z, w < 0 ? -1.0f : 1.0f});
    }
    if (worldTangents.empty()) tangents.clear();
    const uint32_t firstTangent = uint32_t(out.tangents.size());
    out.tangents.insert(out.tangents.end(), worldTangents.begin(), worldTangents.end());
    const uint32_t firstColour = uint32_t(out.colors.size());
    for (size_t v = 0; v < colours.size() / size_t(colourComponents); ++v) {
      const double* c = &colours[v * size_t(colourComponents)];
      out.colors.push_back(Color(float(c[0]), float(c[1]), float(c[2])));
    }

    constexpr auto kNone = TriangleMesh::kNone;
    for (std::array<uint32_t, 3> t : triangles) {
      if (mirrored) std::swap(t[1], t[2]);
      auto corners = [&](bool given, uint32_t base) -> TriangleMesh::Corners {
        if (!given) return {kNone, kNone, kNone};
        return {base + t[0], base + t[1], base + t[2]};
      };
      if (!out.addTriangle(
              corners(true, first), material,
              {corners(!normals.empty(), firstNormal), corners(!uvs.empty(), firstUv),
               corners(!tangents.empty(), firstTangent), corners(!colours.empty(), firstColour),
               corners(!uvs1.empty(), firstUv1)}))
        ++scene_.skippedDegenerateTriangles;
    }
  }

  // ---- Materials and textures -------------------------------------------------------------------

  void warn(const std::string& message) {
    if (warned_.insert(message).second) scene_.warnings.push_back(path_ + ": " + message);
  }

  static double extensionNumber(const tinygltf::ExtensionMap& ext, const char* name,
                                const char* key, double fallback) {
    auto it = ext.find(name);
    if (it == ext.end() || !it->second.Has(key)) return fallback;
    const tinygltf::Value& v = it->second.Get(key);
    return v.IsNumber() ? v.GetNumberAsDouble() : fallback;
  }

  double checked(double v, double lo, double hi, const std::string& place) const {
    if (!(v >= lo && v <= hi))
      fail(place, "is " + std::to_string(v) + ", outside [" + std::to_string(lo) + ", " +
                      std::to_string(hi) + "]");
    return v;
  }

  // A texture reference inside an extension (tinygltf leaves those as JSON values).
  tinygltf::TextureInfo textureInfo(const tinygltf::Value& v, const std::string& place) const {
    if (!v.IsObject() || !v.Has("index") || !v.Get("index").IsInt())
      fail(place, "must be a texture reference with an integer index");
    tinygltf::TextureInfo info;
    info.index = v.Get("index").GetNumberAsInt();
    if (v.Has("texCoord")) {
      if (!v.Get("texCoord").IsInt()) fail(place + ".texCoord", "must be an integer");
      info.texCoord = v.Get("texCoord").GetNumberAsInt();
    }
    if (v.Has("extensions") && v.Get("extensions").IsObject())
      for (const std::string& key : v.Get("extensions").Keys())
        info.extensions[key] = v.Get("extensions").Get(key);
    return info;
  }

  // KHR_materials_specular and KHR_materials_ior: the dielectric part's Fresnel,
  // F0 = min(((ior − 1)/(ior + 1))² specularColorFactor × specularColorTexture, 1) specularFactor
  // × specularTexture's alpha, F90 = specularFactor × specularTexture's alpha (the extension's
  // dielectric_brdf; metallic_roughness.h).
  void specular(const tinygltf::ExtensionMap& ext, const std::string& extensions, double ior,
                MetallicRoughnessMaterial& mr, MaterialTextures& maps) {
    const double f0 = ((ior - 1) / (ior + 1)) * ((ior - 1) / (ior + 1));
    const std::string place = extensions + "KHR_materials_specular";
    const auto it = ext.find("KHR_materials_specular");
    std::array<double, 3> colour = {1, 1, 1};
    double factor = 1;
    if (it != ext.end()) {
      const tinygltf::Value& v = it->second;
      if (!v.IsObject()) fail(place, "must be an object");
      if (v.Has("specularFactor")) {
        if (!v.Get("specularFactor").IsNumber())
          fail(place + ".specularFactor", "must be a number");
        factor =
            checked(v.Get("specularFactor").GetNumberAsDouble(), 0, 1, place + ".specularFactor");
      }
      if (v.Has("specularColorFactor")) {
        const tinygltf::Value& c = v.Get("specularColorFactor");
        if (!c.IsArray() || c.ArrayLen() != 3)
          fail(place + ".specularColorFactor", "must be 3 numbers");
        for (int k = 0; k < 3; ++k) {
          if (!c.Get(k).IsNumber()) fail(place + ".specularColorFactor", "must be 3 numbers");
          colour[size_t(k)] = checked(c.Get(k).GetNumberAsDouble(), 0, kMaxSceneValue,
                                      place + ".specularColorFactor");
        }
      }
      if (v.Has("specularTexture"))
        maps.specular =
            textureFor(textureInfo(v.Get("specularTexture"), place + ".specularTexture"), false,
                       place + ".specularTexture", maps.specularUv);
      if (v.Has("specularColorTexture"))
        maps.specularColor =
            textureFor(textureInfo(v.Get("specularColorTexture"), place + ".specularColorTexture"),
                       true, place + ".specularColorTexture", maps.specularColorUv);
    }
    auto channel = [&](size_t c) { return float(f0 * colour[c]); };
    mr.specularColor = Color(channel(0), channel(1), channel(2));
    mr.specular = float(factor);
  }

  // KHR_materials_volume (at `place`): the absorption coefficient of Beer–Lambert's law,
  // σ_a = −ln(attenuationColor) / attenuationDistance per channel, for light travelling inside
  // the mesh. The thickness is the mesh's own (a path tracer measures it along each ray), so
  // thicknessFactor only says whether there is a volume: 0 is the extension's thin-walled case,
  // no medium. attenuationDistance defaults to +∞ (nothing absorbed); zero, negative or non-finite
  // distances are refused. An attenuationColor channel of 0 absorbs all (σ_a = FLT_MAX).
  Color volumeAbsorption(const tinygltf::ExtensionMap& extensions, const std::string& place) {
    const auto it = extensions.find("KHR_materials_volume");
    if (it == extensions.end()) return Color(0.0f);
    const tinygltf::Value& volume = it->second;
    if (!volume.IsObject()) fail(place, "must be an object");
    auto number = [&](const char* key, double fallback) {
      if (!volume.Has(key)) return fallback;
      if (!volume.Get(key).IsNumber()) fail(place + "." + key, "must be a number");
      return volume.Get(key).GetNumberAsDouble();
    };
    const double thickness =
        checked(number("thicknessFactor", 0), 0, kMaxSceneValue, place + ".thicknessFactor");
    const bool hasDistance = volume.Has("attenuationDistance");
    const double distance = number("attenuationDistance", 0);
    if (hasDistance && !(distance > 0 && distance <= kMaxSceneValue))
      fail(place + ".attenuationDistance",
           "is " + std::to_string(distance) +
               ": must be a positive distance (leave it out for no absorption)");
    std::array<float, 3> colour = {1, 1, 1};
    if (volume.Has("attenuationColor")) {
      const tinygltf::Value& c = volume.Get("attenuationColor");
      if (!c.IsArray() || c.ArrayLen() != 3) fail(place + ".attenuationColor", "must be 3 numbers");
      for (int k = 0; k < 3; ++k) {
        if (!c.Get(k).IsNumber()) fail(place + ".attenuationColor", "must be 3 numbers");
        colour[size_t(k)] =
            float(checked(c.Get(k).GetNumberAsDouble(), 0, 1, place + ".attenuationColor"));
      }
    }
    if (volume.Has("thicknessTexture"))
      warn(place + ": thicknessTexture ignored (the mesh's own thickness is used)");
    if (thickness == 0 || !hasDistance) return Color(0.0f);
    auto sigma = [&](float c) {
      return c > 0 ? float(-std::log(double(c)) / distance) : std::numeric_limits<float>::max();
    };
    return {sigma(colour[0]), sigma(colour[1]), sigma(colour[2])};
  }

  // glTF's default material (§3.9.6) for primitives without one: white, metallic 1, roughness 1.
  uint32_t materialFor(int index, const std::string& place) {
    if (index == -1)
      index = int(model_.materials.size());  // the default, cached past the end
    else
      checkIndex(index, model_.materials.size(), place, "material");
    if (auto it = materials_.find(index); it != materials_.end()) return it->second;
    Material m =
        size_t(index) < model_.materials.size()
            ? convertMaterial(model_.materials[size_t(index)], at("materials", size_t(index)))
            : Material{"gltf-default", MetallicRoughnessMaterial{}, Color(0.0f), {}};
    scene_.materials.push_back(std::move(m));
    return materials_[index] = uint32_t(scene_.materials.size() - 1);
  }

  Material convertMaterial(const tinygltf::Material& g, const std::string& place) {
    Material m;
    m.name = g.name.empty() ? place : g.name;
    const tinygltf::PbrMetallicRoughness& pbr = g.pbrMetallicRoughness;
    std::array<double, 4> base = {1, 1, 1, 1};
    if (!pbr.baseColorFactor.empty()) {
      if (pbr.baseColorFactor.size() != 4)
        fail(place + ".pbrMetallicRoughness.baseColorFactor", "must have 4 numbers");
      for (int c = 0; c < 4; ++c)
        base[size_t(c)] = checked(pbr.baseColorFactor[size_t(c)], 0, 1,
                                  place + ".pbrMetallicRoughness.baseColorFactor");
    }
    MetallicRoughnessMaterial mr;
    mr.baseColor = Color(float(base[0]), float(base[1]), float(base[2]));
    mr.metallic =
        float(checked(pbr.metallicFactor, 0, 1, place + ".pbrMetallicRoughness.metallicFactor"));
    mr.roughness =
        float(checked(pbr.roughnessFactor, 0, 1, place + ".pbrMetallicRoughness.roughnessFactor"));
    const std::string extensions = place + ".extensions.";
    const double ior = checked(extensionNumber(g.extensions, "KHR_materials_ior", "ior", 1.5), 1, 4,
                               extensions + "KHR_materials_ior.ior");
    const double transmission = checked(
        extensionNumber(g.extensions, "KHR_materials_transmission", "transmissionFactor", 0), 0, 1,
        extensions + "KHR_materials_transmission.transmissionFactor");
    const Color absorption = volumeAbsorption(g.extensions, extensions + "KHR_materials_volume");
    // A metal does not transmit: metallic 1 everywhere (the factor, no texture to lower it) stays
    // metal; any other metallic is ignored with a warning (a kind cannot vary per texel).
    const bool metal = mr.metallic == 1 && pbr.metallicRoughnessTexture.index < 0;
    if (transmission > 0 && !metal) {
      // KHR_materials_transmission replaces the dielectric's diffuse base by refraction, tinted by
      // the base colour. Roughness 0 (which no texture can raise) is smooth glass, and so is
      // ior 1, where every microfacet passes light straight on.
      if (mr.roughness == 0 || ior == 1)
        m.kind = DielectricMaterial{float(ior), mr.baseColor};
      else
        m.kind = RoughDielectricMaterial{mr.roughness * mr.roughness, float(ior), mr.baseColor};
      if (transmission < 1)
        warn(place + ": transmissionFactor " + std::to_string(transmission) +
             " rendered as fully transmissive glass");
      if (mr.metallic > 0)
        warn(place + ": metallicFactor " + std::to_string(mr.metallic) +
             " of a transmissive material ignored (rendered as glass)");
      if (auto it = g.extensions.find("KHR_materials_transmission");
          it->second.Has("transmissionTexture"))
        warn(place + ": transmissionTexture ignored (the factor is used everywhere)");
      m.absorption = absorption;
    } else {
      specular(g.extensions, extensions, ior, mr, m.textures);
      // A dielectric without its specular layer is exactly Lambertian (how strata's own diffuse
      // materials are written as glTF: scripts/make-gltf-scenes.py).
      if (mr.metallic == 0 && mr.specular == 0)
        m.kind = DiffuseMaterial{mr.baseColor};
      else
        m.kind = mr;
    }
    if (!isBlack(absorption) && !m.as<DielectricMaterial>() && !m.as<RoughDielectricMaterial>())
      warn(place + ": KHR_materials_volume ignored on a material that does not transmit");
    MaterialTextures& maps = m.textures;
    maps.alpha = float(base[3]);
    maps.baseColor = textureFor(pbr.baseColorTexture, true,
                                place + ".pbrMetallicRoughness.baseColorTexture", maps.baseColorUv);
    maps.metallicRoughness = textureFor(pbr.metallicRoughnessTexture, false,
                                        place + ".pbrMetallicRoughness.metallicRoughnessTexture",
                                        maps.metallicRoughnessUv);
    if (g.normalTexture.index >= 0) {
      tinygltf::TextureInfo info;
      info.index = g.normalTexture.index;
      info.texCoord = g.normalTexture.texCoord;
      info.extensions = g.normalTexture.extensions;
      maps.normal = textureFor(info, false, place + ".normalTexture", maps.normalUv);
      maps.normalScale = float(checked(g.normalTexture.scale, -kMaxSceneValue, kMaxSceneValue,
                                       place + ".normalTexture.scale"));
    }
    maps.emission =
        textureFor(g.emissiveTexture, true, place + ".emissiveTexture", maps.emissionUv, false);
    if (!g.emissiveFactor.empty()) {
      if (g.emissiveFactor.size() != 3) fail(place + ".emissiveFactor", "must have 3 numbers");
      const double strength = checked(
          extensionNumber(g.extensions, "KHR_materials_emissive_strength", "emissiveStrength", 1),
          0, kMaxSceneValue, place + ".extensions.KHR_materials_emissive_strength");
      auto factor = [&](int c) {
        return float(checked(g.emissiveFactor[size_t(c)], 0, 1, place + ".emissiveFactor") *
                     strength);
      };
      m.emission = Color(factor(0), factor(1), factor(2));
    }
    if (g.alphaMode == "MASK" || g.alphaMode == "BLEND") {
      maps.alphaCutoff = float(checked(g.alphaMode == "MASK" ? g.alphaCutoff : 0.5, 0,
                                       kMaxSceneValue, place + ".alphaCutoff"));
      if (g.alphaMode == "BLEND") warn(place + ": alphaMode BLEND rendered as MASK at 0.5");
    } else if (g.alphaMode != "OPAQUE") {
      fail(place + ".alphaMode", "must be OPAQUE, MASK or BLEND");
    }
    return m;
  }

  // KHR_texture_transform: offset [2], rotation (radians), scale [2], each finite and within
  // ±1e30; its texCoord overrides the reference's.
  UvTransform uvTransform(const tinygltf::Value& ext, const std::string& place, int& texCoord) {
    if (!ext.IsObject()) fail(place, "must be an object");
    auto pair = [&](const char* key, float fallback) {
      Point2 v{fallback, fallback};
      if (!ext.Has(key)) return v;
      const tinygltf::Value& a = ext.Get(key);
      if (!a.IsArray() || a.ArrayLen() != 2 || !a.Get(0).IsNumber() || !a.Get(1).IsNumber())
        fail(place + "." + key, "must be 2 numbers");
      v = {float(checked(a.Get(0).GetNumberAsDouble(), -kMaxSceneValue, kMaxSceneValue,
                         place + "." + key)),
           float(checked(a.Get(1).GetNumberAsDouble(), -kMaxSceneValue, kMaxSceneValue,
                         place + "." + key))};
      return v;
    };
    float rotation = 0;
    if (ext.Has("rotation")) {
      if (!ext.Get("rotation").IsNumber()) fail(place + ".rotation", "must be a number");
      rotation = float(checked(ext.Get("rotation").GetNumberAsDouble(), -kMaxSceneValue,
                               kMaxSceneValue, place + ".rotation"));
    }
    if (ext.Has("texCoord")) {
      if (!ext.Get("texCoord").IsInt()) fail(place + ".texCoord", "must be an integer");
      texCoord = ext.Get("texCoord").GetNumberAsInt();
    }
    return UvTransform::of(pair("offset", 0), rotation, pair("scale", 1));
  }

  static TextureWrap wrapOf(int mode) {
    switch (mode) {
      case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE:
        return TextureWrap::ClampToEdge;
      case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT:
        return TextureWrap::MirroredRepeat;
      default:
        return TextureWrap::Repeat;
    }
  }

  // The scene texture for a glTF texture reference, decoded once per (image, colour, wrap modes).
  // `bounded`: as decodeSceneTexture's.
  int textureFor(const tinygltf::TextureInfo& info, bool colour, const std::string& place,
                 UvTransform& transform, bool bounded = true) {
    if (info.index < 0) return MaterialTextures::kNone;
    int texCoord = info.texCoord;
    std::string texCoordPlace = place + ".texCoord";
    if (auto it = info.extensions.find("KHR_texture_transform"); it != info.extensions.end()) {
      const std::string extPlace = place + ".extensions.KHR_texture_transform";
      transform = uvTransform(it->second, extPlace, texCoord);
      if (it->second.Has("texCoord")) texCoordPlace = extPlace + ".texCoord";
    }
    // TEXCOORD_0 and TEXCOORD_1 are read; a primitive without the set falls back to set 0
    // (TexCoords), a texture on a later set is no model we can render faithfully.
    if (texCoord < 0) fail(texCoordPlace, "must not be negative");
    if (texCoord > 1)
      warn(place + ": texCoord " + std::to_string(texCoord) +
           " read as TEXCOORD_0 (TEXCOORD_0 and TEXCOORD_1 are loaded)");
    transform.texCoord = texCoord == 1 ? 1 : 0;
    const size_t t = checkIndex(info.index, model_.textures.size(), place + ".index", "texture");
    const tinygltf::Texture& texture = model_.textures[t];
    const size_t image =
        checkIndex(texture.source, model_.images.size(), at("textures", t) + ".source", "image");
    TextureWrap wrapS = TextureWrap::Repeat, wrapT = TextureWrap::Repeat;
    if (texture.sampler >= 0) {
      const size_t s = checkIndex(texture.sampler, model_.samplers.size(),
                                  at("textures", t) + ".sampler", "sampler");
      wrapS = wrapOf(model_.samplers[s].wrapS);
      wrapT = wrapOf(model_.samplers[s].wrapT);
    }
    const auto key = std::make_tuple(image, colour, wrapS, wrapT, bounded);
    if (auto it = textures_.find(key); it != textures_.end()) return it->second;
    const tinygltf::Image& img = model_.images[image];
    const std::string name =
        path_ + ": " + at("images", image) + (img.uri.empty() ? "" : " (" + img.uri + ")");
    std::span<const unsigned char> bytes = img.image;
    if (img.bufferView >= 0) {
      const size_t v = checkIndex(img.bufferView, model_.bufferViews.size(),
                                  at("images", image) + ".bufferView", "bufferView");
      const tinygltf::BufferView& bv = model_.bufferViews[v];
      const size_t b = checkIndex(bv.buffer, model_.buffers.size(), at("bufferViews", v), "buffer");
      const std::vector<unsigned char>& data = model_.buffers[b].data;
      if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset)
        fail(at("bufferViews", v),
             "lies beyond its buffer (" + std::to_string(data.size()) + " bytes: truncated .bin?)");
      bytes = std::span<const unsigned char>(data).subspan(bv.byteOffset, bv.byteLength);
    }
    // tinygltf only warns about an image file it cannot read, and leaves it empty.
    if (bytes.empty()) throw InputError(name, "", "missing or unreadable image file");
    TextureImage decoded = decodeSceneTexture(bytes, name, colour, bounded, texels_);
    scene_.textures.push_back(std::make_shared<const Texture>(std::move(decoded), wrapS, wrapT));
    return textures_[key] = int(scene_.textures.size() - 1);
  }

  // ---- Cameras and lights -----------------------------------------------------------------------

  void addCamera(int index, const Mat4& world, const std::string& place) {
    const size_t c = checkIndex(index, model_.cameras.size(), place, "camera");
    const tinygltf::Camera& cam = model_.cameras[c];
    if (cam.type != "perspective") {
      warn(at("cameras", c) + ": its " + cam.type +
           " projection is ignored (only perspective cameras are read)");
      return;
    }
    if (camera_) return;
    const std::string where = at("cameras", c) + ".perspective";
    const double yfov = checked(cam.perspective.yfov, 1e-5, M_PI - 1e-5, where + ".yfov");
    GltfCamera out;
    out.camera.position = world.point(Vec3(0.0f));
    if (!isFinite(out.camera.position) ||
        maxComponent(abs(out.camera.position)) > float(kMaxCoordinate))
      fail(place, "the camera's position is beyond ±1e17");
    const Vec3 forward = world.vector(Vec3(0, 0, -1)), up = world.vector(Vec3(0, 1, 0));
    if (!(length(forward) > 0) || !(length(cross(forward, up)) > 0))
      fail(place, "the camera's transform is degenerate");
    out.camera.lookAt = out.camera.position + normalize(forward);
    out.camera.up = normalize(up);
    out.camera.fovYDegrees = float(yfov * 180 / M_PI);
    if (cam.perspective.aspectRatio > 0)
      out.aspect = float(checked(cam.perspective.aspectRatio, 1e-3, 1e3, where + ".aspectRatio"));
    camera_ = out;
  }

  void addLight(const tinygltf::Value& ext, const Mat4& world, const std::string& place) {
    if (!ext.Has("light") || !ext.Get("light").IsInt()) fail(place, "needs \"light\": an index");
    const size_t l = checkIndex(ext.Get("light").GetNumberAsInt(), model_.lights.size(),
                                place + ".light", "light");
    const tinygltf::Light& light = model_.lights[l];
    const std::string where = "extensions.KHR_lights_punctual." + at("lights", l);
    PunctualEmitter e;
    if (light.type == "point")
      e.kind = PunctualEmitter::Kind::Point;
    else if (light.type == "spot")
      e.kind = PunctualEmitter::Kind::Spot;
    else if (light.type == "directional")
      e.kind = PunctualEmitter::Kind::Directional;
    else
      fail(where + ".type", "must be point, spot or directional");
    Color color(1.0f);
    if (!light.color.empty()) {
      if (light.color.size() != 3) fail(where + ".color", "must have 3 numbers");
      auto channel = [&](int c) {
        return float(checked(light.color[size_t(c)], 0, 1, where + ".color"));
      };
      color = Color(channel(0), channel(1), channel(2));
    }
    e.intensity = color * float(checked(light.intensity, 0, kMaxSceneValue, where + ".intensity"));
    e.position = world.point(Vec3(0.0f));
    if (!isFinite(e.position) || maxComponent(abs(e.position)) > float(kMaxCoordinate))
      fail(place, "the light's position is beyond ±1e17");
    const Vec3 d = world.vector(Vec3(0, 0, -1));
    if (!(length(d) > 0) || !isFinite(d)) fail(place, "the light's transform is degenerate");
    e.direction = normalize(d);
    if (e.kind == PunctualEmitter::Kind::Spot) {
      e.outerConeRadians =
          float(checked(light.spot.outerConeAngle, 1e-6, M_PI / 2, where + ".spot.outerConeAngle"));
      e.innerConeRadians = float(checked(light.spot.innerConeAngle, 0, e.outerConeRadians,
                                         where + ".spot.innerConeAngle"));
    }
    scene_.lights.push_back(punctualLightDesc(e));
  }

  const tinygltf::Model& model_;
  std::string path_;
  Scene& scene_;
  std::optional<GltfCamera> camera_;
  std::set<size_t> visited_;
  int64_t texels_ = 0;
  std::map<int, uint32_t> materials_;
  std::map<std::tuple<size_t, bool, TextureWrap, TextureWrap, bool>, int> textures_;
  std::set<std::string> warned_;
};

}  // namespace

std::optional<GltfCamera> appendGltf(const FileSource& files, const std::string& path,
                                     const std::string& content, Scene& scene) {
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks({&fileExists, &expandFilePath, &readWholeFile, &writeWholeFile,
                         const_cast<FileSource*>(&files)});
  loader.SetImageLoader(&keepEncoded, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  const size_t slash = path.find_last_of('/');
  const std::string baseDir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  if (content.size() > std::numeric_limits<unsigned int>::max())
    throw InputError(path, "", "file too large");
  const bool binary = content.size() >= 4 && content.compare(0, 4, "glTF") == 0;
  // tinygltf's JSON parser recurses once per nesting level: deep input is refused first. In a GLB
  // the JSON is the first chunk (header 12 bytes: magic, version, length; chunk header 8). A GLB
  // cut short is named as such (tinygltf only says "Invalid glTF binary.").
  std::string_view json = content;
  if (binary && content.size() >= 20) {
    uint32_t length, jsonLength;
    std::memcpy(&length, content.data() + 8, 4);
    std::memcpy(&jsonLength, content.data() + 12, 4);
    if (length > content.size())
      throw InputError(path, "",
                       "truncated: the GLB header gives " + std::to_string(length) +
                           " bytes, the file has " + std::to_string(content.size()));
    if (20 + uint64_t(jsonLength) > length)
      throw InputError(path, "",
                       "the JSON chunk's " + std::to_string(jsonLength) +
                           " bytes run past the GLB's end (" + std::to_string(length) + " bytes)");
    json = std::string_view(content).substr(20, jsonLength);
  }
  checkJsonNesting(json, path);
  // tinygltf 2.7 reads the BIN chunk's 8-byte header without checking it lies within the file:
  // the bytes it is given are padded with zeros, and it is told the true length.
  std::vector<unsigned char> padded(content.begin(), content.end());
  padded.resize(content.size() + 16, 0);
  const bool ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, padded.data(),
                                                       unsigned(content.size()), baseDir)
                         : loader.LoadASCIIFromString(&model, &err, &warn, content.data(),
                                                      unsigned(content.size()), baseDir);
  if (!ok) {
    // For JSON it cannot parse, tinygltf passes on the JSON library's exception text: our own
    // parser, which throws for the same JSON, names the line and column and what is wrong.
    if (err.rfind("[json.exception.", 0) == 0) JsonNode::parse(std::string(json), path);
    // tinygltf's messages end in newlines and may hold several lines: the first says what.
    std::string first = err.substr(0, err.find('\n'));
    throw InputError(path, "", first.empty() ? "not a valid glTF file" : first);
  }
  return GltfReader(model, path, scene).run();
}

}  // namespace strata
