#include "strata/render/light_visibility.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>

#include "strata/core/hash.h"
#include "strata/core/ray.h"
#include "strata/geometry/interaction.h"
#include "strata/sampling/warps.h"

namespace strata {

namespace {

float escapedShare(const Scene& scene, const Accel& accel, size_t tri, uint64_t seed) {
  const TriangleMesh& mesh = scene.mesh;
  const Vec3 p0 = mesh.vertex(tri, 0), p1 = mesh.vertex(tri, 1), p2 = mesh.vertex(tri, 2);
  const Vec3 n = normalize(cross(p1 - p0, p2 - p0));
  if (!std::isfinite(n.x)) return 1;  // degenerate: nothing to measure, nothing to hide
  const bool twoSided = scene.materials[mesh.materialIds[tri]].emissionTwoSided;
  const float reach = std::max({length(p1 - p0), length(p2 - p1), length(p0 - p2)});
  const uint64_t key = hashCombine(seed, tri);
  constexpr int kSide = 4;  // kRays = kSide²
  static_assert(LightVisibility::kRays <= int(Accel::kPacket), "one packet a triangle");
  Ray rays[LightVisibility::kRays];
  for (int k = 0; k < LightVisibility::kRays; ++k) {
    // The directions' strata in another order than the points' (5k mod 16 runs through every
    // row for each row of points), so that no row of points only ever looks one way.
    const int d = (5 * k) % LightVisibility::kRays;
    auto jittered = [&](int stratum, int dim) {
      return Point2{
          (float(stratum % kSide) + toUnitFloat(counterBits(key, 4 * k + dim))) / kSide,
          (float(stratum / kSide) + toUnitFloat(counterBits(key, 4 * k + dim + 1))) / kSide};
    };
    const Point2 u = sampleUniformTriangle(jittered(k, 0));  // (b0, b1)
    const float b[3] = {u.x, u.y, 1 - u.x - u.y};
    const Vec3 p = p0 * b[0] + p1 * b[1] + p2 * b[2];
    const Vec3 side = twoSided && k % 2 == 1 ? -n : n;
    const Vec3 w = Frame(side).toWorld(sampleCosineHemisphere(jittered(d, 2)));
    rays[k] = Ray{offsetRayOrigin(p, triangleErrorBound(p0, p1, p2, b), n, w), w, reach};
  }
  // One packet: the rays leave one small triangle, so they share most of their traversal.
  const int escaped = LightVisibility::kRays - std::popcount(accel.occludedMask(rays));
  return float(escaped + 1) / float(LightVisibility::kRays + 1);
}

}  // namespace

LightVisibility measureLightVisibility(const Scene& scene, const Accel& accel) {
  const auto start = std::chrono::steady_clock::now();
  const TriangleMesh& mesh = scene.mesh;
  LightVisibility v;
  v.ofTriangle.assign(mesh.size(), 1.0f);
  const uint64_t seed = hashBytes("light-visibility");
  tbb::parallel_for(size_t(0), mesh.size(), [&](size_t tri) {
    if (scene.materials[mesh.materialIds[tri]].isEmissive() && mesh.motion(tri) == Vec3(0.0f))
      v.ofTriangle[tri] = escapedShare(scene, accel, tri, seed);
  });
  v.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return v;
}

}  // namespace strata
