// The scene as loaded: camera, film and render settings, materials and geometry in world space.
// Plain data with no library types in it; geometry/accel.h builds the ray-query structure from it.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "strata/core/vec.h"
#include "strata/materials/material.h"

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
};

struct RenderSettings {
  int width = 256;
  int height = 256;
  int spp = 16;
  int maxDepth = 16;  // maximum number of bounces: 0 = emission only, 1 = direct light only
  uint64_t seed = 0;
};

// All triangles of all meshes in one indexed list; one material per triangle.
struct TriangleMesh {
  std::vector<Vec3> positions;
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<uint32_t> materialIds;

  size_t size() const { return triangles.size(); }
  Vec3 vertex(size_t tri, int corner) const { return positions[triangles[tri][corner]]; }
};

// An analytic sphere; its outside is its front face (where an emissive sphere emits).
struct Sphere {
  Vec3 center;
  float radius;
  uint32_t materialId;
};

struct Scene {
  std::string name;  // file path or built-in name, for messages and metadata
  CameraDesc camera;
  RenderSettings settings;
  std::vector<Material> materials;
  TriangleMesh mesh;
  std::vector<Sphere> spheres;
  size_t skippedDegenerateTriangles = 0;  // zero-area or non-finite faces left out at load time

  // Primitives are numbered triangles first, then spheres.
  size_t primitiveCount() const { return mesh.size() + spheres.size(); }
  bool isSphere(uint32_t primitive) const { return primitive >= mesh.size(); }
  const Sphere& sphere(uint32_t primitive) const { return spheres[primitive - mesh.size()]; }
  uint32_t materialOf(uint32_t primitive) const {
    return isSphere(primitive) ? sphere(primitive).materialId : mesh.materialIds[primitive];
  }
};

}  // namespace strata
