// The scene as loaded: camera, default render settings, materials and geometry in world space.
// Plain data with no library types in it; render/render_scene.h builds what rendering needs
// from it (the ray-query structure, the lights).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "strata/core/vec.h"
#include "strata/materials/material.h"
#include "strata/render/settings.h"

namespace strata {

// Positions (camera, look_at, sphere centres, mesh vertices) and radii are limited to this
// magnitude: Embree refuses rays whose origin lies beyond about 1.8e18 (it asserts, and the
// process aborts), and every hit point becomes a ray origin. With |centre| and radius both within
// the limit, every surface point stays well inside Embree's range.
inline constexpr double kMaxCoordinate = 1e17;

struct CameraDesc {
  Vec3 position{0, 0, 0};
  Vec3 lookAt{0, 0, 1};
  Vec3 up{0, 1, 0};
  float fovYDegrees = 40.0f;  // vertical field of view
  float apertureRadius = 0;   // thin lens; 0: a pinhole
  float focusDistance = 0;    // distance of the plane in focus; 0: |look_at − position|
};

// All triangles of all meshes in one indexed list; one material per triangle. Per-corner normals
// and texture coordinates are optional and indexed separately (as in OBJ): a triangle's entry in
// normalIndices / uvIndices is kNone when its face gave none.
struct TriangleMesh {
  static constexpr uint32_t kNone = UINT32_MAX;
  using Corners = std::array<uint32_t, 3>;

  std::vector<Vec3> positions;
  std::vector<Corners> triangles;
  std::vector<uint32_t> materialIds;
  std::vector<Vec3> normals;  // unit length (zero where the file gave a zero normal)
  std::vector<Point2> uvs;
  std::vector<Corners> normalIndices;  // empty, or one per triangle
  std::vector<Corners> uvIndices;      // empty, or one per triangle

  size_t size() const { return triangles.size(); }
  Vec3 vertex(size_t tri, int corner) const { return positions[triangles[tri][corner]]; }
  bool hasNormals(size_t tri) const {
    return !normalIndices.empty() && normalIndices[tri][0] != kNone;
  }
  bool hasUvs(size_t tri) const { return !uvIndices.empty() && uvIndices[tri][0] != kNone; }
};

// An analytic sphere; its outside is its front face (where an emissive sphere emits).
struct Sphere {
  Vec3 center;
  float radius;
  uint32_t materialId;
};

// A constant sky: radiance arriving from every direction no geometry blocks.
struct EnvironmentDesc {
  Color radiance;
};

struct Scene {
  std::string name;          // file path or built-in name, for messages and metadata
  uint64_t contentHash = 0;  // of every file the loader read: checkpoints refuse another scene
  CameraDesc camera;
  Settings settings;  // the scene's film and render defaults; the command line overrides them
  std::vector<Material> materials;
  TriangleMesh mesh;
  std::vector<Sphere> spheres;
  std::optional<EnvironmentDesc> environment;
  size_t skippedDegenerateTriangles = 0;  // zero-area or non-finite faces left out at load time
};

}  // namespace strata
