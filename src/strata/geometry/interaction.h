// What the integrator needs to know about a ray's hit: where, which way the surface faces, what it
// is made of.
#pragma once

#include <cstdint>

#include "strata/geometry/accel.h"
#include "strata/scene/scene.h"

namespace strata {

struct SurfaceHit {
  Vec3 p;          // hit point, interpolated from the vertices (not o + t·d: far more accurate)
  Vec3 pError;     // absolute floating-point error bound of p, per axis
  Vec3 ng;         // unit geometric normal: counter-clockwise side / sphere outside (emitting side)
  Vec3 n;          // unit shading normal: ng turned to face the incoming ray (two-sided shading)
  bool frontFace;  // the ray arrived on the ng side, where emitters emit
  uint32_t materialId;
  uint32_t primitive;  // triangles first, then spheres (Scene::isSphere)

  // Origin for a ray leaving this point in direction w.
  Vec3 spawnOrigin(const Vec3& w) const { return offsetRayOrigin(p, pError, ng, w); }
};

SurfaceHit makeSurfaceHit(const Scene& scene, const Ray& ray, const Hit& hit);

}  // namespace strata
