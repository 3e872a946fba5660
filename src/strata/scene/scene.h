// The scene as loaded: camera, default render settings, materials and geometry in world space.
// Plain data with no library types in it; render/render_scene.h builds what rendering needs
// from it (the ray-query structure, the lights). The lights a file names are their kinds'
// descriptions (lights/light_kinds.h); emissive shapes become area lights there.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "strata/core/parameter_reader.h"
#include "strata/core/vec.h"
#include "strata/lights/light_kinds.h"
#include "strata/materials/material.h"
#include "strata/settings/settings.h"
#include "strata/textures/texture.h"

namespace strata {

// Motion. Everything that moves is defined over scene time [0, 1]: a shape translates linearly by
// its `motion` from time 0 to time 1, the camera moves linearly from its pose to `end`. The
// shutter [open, close] ⊆ [0, 1] is the part of that interval the image integrates over; each
// camera ray carries its time, and so do the rays of its path (the film sees one instant per
// path, as with a global shutter).
struct CameraPose {
  Vec3 position, lookAt, up;
};

struct CameraDesc {
  Vec3 position{0, 0, 0};
  Vec3 lookAt{0, 0, 1};
  Vec3 up{0, 1, 0};
  float fovYDegrees = 40.0f;  // vertical field of view
  float apertureRadius = 0;   // thin lens; 0: a pinhole
  float focusDistance = 0;    // distance of the plane in focus; 0: |look_at − position|
  std::optional<CameraPose> end =
      std::nullopt;                         // the pose at time 1; none: the camera stands still
  float shutterOpen = 0, shutterClose = 1;  // 0 ≤ open ≤ close ≤ 1
  // The image mirrored left to right: right = up × forward instead of forward × up. A pbrt-v4
  // camera space is left-handed, and a file that does not flip it (pbrt-v4's `Scale -1 1 1`
  // idiom) renders mirrored in pbrt (scene/pbrt_scene.h); scene files cannot set it.
  bool mirrored = false;
  // A window of a larger film (pbrt-v4's Film "cropwindow"): the image's pixel (x, y) is pixel
  // (x0 + x, y0 + y) of a film of fullWidth × fullHeight, whose aspect the field of view spans;
  // none: the image is the whole film. Scene files cannot set it (scene/pbrt_scene.h).
  struct Crop {
    int fullWidth = 1, fullHeight = 1, x0 = 0, y0 = 0;
  };
  std::optional<Crop> crop = std::nullopt;
};

// Storage for vectors whose blocks are each followed by kPadding readable (zeroed) bytes: Embree
// reads a mesh's positions where they lie (geometry/accel.cpp) and loads 16 bytes at the last
// vertex, 4 beyond it.
template <class T>
struct PaddedAllocator {
  using value_type = T;
  static constexpr size_t kPadding = 16;

  PaddedAllocator() = default;
  template <class U>
  PaddedAllocator(const PaddedAllocator<U>&) {}
  T* allocate(size_t n) {
    char* block = static_cast<char*>(::operator new(n * sizeof(T) + kPadding));
    std::fill(block + n * sizeof(T), block + n * sizeof(T) + kPadding, char(0));
    return reinterpret_cast<T*>(block);
  }
  void deallocate(T* p, size_t) { ::operator delete(p); }
  friend bool operator==(const PaddedAllocator&, const PaddedAllocator&) { return true; }
};

// All triangles of all meshes in one indexed list; one material per triangle. Per-corner normals
// and texture coordinates are optional and indexed separately (as in OBJ): a triangle's entry in
// normalIndices / uvIndices is kNone when its face gave none.
struct TriangleMesh {
  static constexpr uint32_t kNone = UINT32_MAX;
  using Corners = std::array<uint32_t, 3>;

  std::vector<Vec3, PaddedAllocator<Vec3>> positions;  // padded: Embree shares them
  std::vector<Corners> triangles;
  std::vector<uint32_t> materialIds;
  std::vector<Vec3> normals;  // unit length (zero where the file gave a zero normal)
  std::vector<Point2> uvs;
  std::vector<Corners> normalIndices;  // empty, or one per triangle
  std::vector<Corners> uvIndices;      // empty, or one per triangle
  // A second uv set (glTF TEXCOORD_1), stored only for meshes that have one.
  std::vector<Point2> uvs1;
  std::vector<Corners> uv1Indices;  // empty, or one per triangle
  // Per-corner tangents (glTF TANGENT: xyz along ∂p/∂u, w = ±1 the bitangent's handedness),
  // for normal maps; without them the tangent is the triangle's ∂p/∂u.
  std::vector<std::array<float, 4>> tangents;
  std::vector<Corners> tangentIndices;  // empty, or one per triangle
  // Per-corner vertex colours (glTF COLOR_0: linear RGB in [0, 1]), which multiply the base
  // colour; without them 1.
  std::vector<Color> colors;
  std::vector<Corners> colorIndices;  // empty, or one per triangle
  // Per position: its displacement from time 0 to time 1 (its shape's translation, so all corners
  // of a triangle share it); empty when nothing moves.
  std::vector<Vec3> motions;

  size_t size() const { return triangles.size(); }
  bool moves() const { return !motions.empty(); }
  // A triangle's per-corner attribute indices; kNone where its face gave none.
  struct CornerAttributes {
    Corners normals{kNone, kNone, kNone}, uvs{kNone, kNone, kNone}, tangents{kNone, kNone, kNone},
        colors{kNone, kNone, kNone}, uvs1{kNone, kNone, kNone};
  };
  // The one rule for which faces a mesh keeps, OBJ's and glTF's alike: a triangle whose corners
  // are all finite and within ±kMaxCoordinate (beyond it Embree cannot trace from the surface)
  // and whose area is positive and finite is appended with its material and corner lists (a list
  // stays empty until some triangle has entries, then earlier triangles get kNone); any other is
  // skipped (false), for the caller to count.
  bool addTriangle(const Corners& corners, uint32_t material, const CornerAttributes& attributes) {
    const Vec3 a = positions[corners[0]], b = positions[corners[1]], c = positions[corners[2]];
    auto usable = [](const Vec3& p) {
      return isFinite(p) && maxComponent(abs(p)) <= kMaxCoordinate;
    };
    if (!usable(a) || !usable(b) || !usable(c)) return false;
    const float area2 = length(cross(b - a, c - a));
    if (!(area2 > 0) || !std::isfinite(area2)) return false;
    triangles.push_back(corners);
    materialIds.push_back(material);
    auto record = [&](std::vector<Corners>& list, const Corners& entry) {
      if (entry[0] == kNone && list.empty()) return;
      list.resize(triangles.size() - 1, {kNone, kNone, kNone});
      list.push_back(entry);
    };
    record(normalIndices, attributes.normals);
    record(uvIndices, attributes.uvs);
    record(tangentIndices, attributes.tangents);
    record(colorIndices, attributes.colors);
    record(uv1Indices, attributes.uvs1);
    return true;
  }
  // Corner positions at time 0, and at `time`.
  Vec3 vertex(size_t tri, int corner) const { return positions[triangles[tri][corner]]; }
  Vec3 motion(size_t tri) const { return moves() ? motions[triangles[tri][0]] : Vec3(0.0f); }
  Vec3 vertexAt(size_t tri, int corner, float time) const {
    return vertex(tri, corner) + motion(tri) * time;
  }
  bool hasNormals(size_t tri) const {
    return !normalIndices.empty() && normalIndices[tri][0] != kNone;
  }
  bool hasUvs(size_t tri) const { return !uvIndices.empty() && uvIndices[tri][0] != kNone; }
  bool hasTangents(size_t tri) const {
    return tri < tangentIndices.size() && tangentIndices[tri][0] != kNone;
  }
  bool hasColors(size_t tri) const {
    return tri < colorIndices.size() && colorIndices[tri][0] != kNone;
  }
  bool hasUvs1(size_t tri) const { return tri < uv1Indices.size() && uv1Indices[tri][0] != kNone; }
  CornerUvs cornerUvs(size_t tri) const {
    if (!hasUvs(tri)) return kDefaultCornerUvs;
    const Corners& c = uvIndices[tri];
    return {uvs[c[0]], uvs[c[1]], uvs[c[2]]};
  }
  // Set `set`'s corner uvs (set 1 is set 0 where the triangle has no second set).
  CornerUvs cornerUvs(size_t tri, int set) const {
    if (set == 0 || !hasUvs1(tri)) return cornerUvs(tri);
    const Corners& c = uv1Indices[tri];
    return {uvs1[c[0]], uvs1[c[1]], uvs1[c[2]]};
  }
  CornerTexCoords cornerTexCoords(size_t tri) const {
    return hasUvs1(tri) ? CornerTexCoords(cornerUvs(tri), cornerUvs(tri, 1))
                        : CornerTexCoords(cornerUvs(tri));
  }
};

// An analytic sphere; its outside is its front face (where an emissive sphere emits).
struct Sphere {
  Vec3 center;  // at time 0
  float radius;
  uint32_t materialId;
  Vec3 motion{0.0f};  // displacement of the centre from time 0 to time 1

  Vec3 centerAt(float time) const { return center + motion * time; }
};

struct Scene {
  std::string name;          // file path or built-in name, for messages and metadata
  uint64_t contentHash = 0;  // of every file the loader read: checkpoints refuse another scene
  CameraDesc camera;
  // The scene's film and render defaults (width, height, spp, max_depth, seed); the command line
  // overrides them. Its sampler is the preset's (presets.h) unless the file names one:
  Settings settings;
  std::optional<std::string> sampler;  // render.sampler, which then beats the preset's
  std::vector<Material> materials;
  TriangleMesh mesh;
  std::vector<Sphere> spheres;
  // The lights that are not emissive shapes — the sky, punctual lights (lights/light_kinds.h) —
  // in the order the file gives them.
  std::vector<LightDesc> lights;
  // The sky: the first environment among the lights, if any.
  const EnvironmentDesc* environment() const {
    for (const LightDesc& light : lights)
      if (const auto* sky = std::get_if<EnvironmentDesc>(&light)) return sky;
    return nullptr;
  }
  // Image textures, which materials refer to by index (MaterialTextures); shared, since render
  // scenes of one study copy the scene.
  std::vector<std::shared_ptr<const Texture>> textures;
  size_t skippedDegenerateTriangles = 0;  // zero-area or non-finite faces left out at load time
  std::vector<std::string> warnings;      // what the loader read differently from the file's
                                          // intent ("FILE: PLACE: what"); the CLI prints them
};

}  // namespace strata
