// Rays and the robust spawning of secondary rays.
#pragma once

#include <limits>

#include "strata/core/vec.h"

namespace strata {

struct Ray {
  Vec3 origin;
  Vec3 direction;  // unit length
  float tMax = std::numeric_limits<float>::infinity();
  float time = 0;  // within the shutter interval [0, 1) (no motion yet: carried for motion blur)
};

// Moves a surface point off the surface, to the side `w` points to, far enough that a ray leaving
// it cannot hit the surface it left: along the geometric normal by the point's own floating-point
// error bound `pError` (pbrt-v4 §6.8.6). The offset scales with the coordinates, so it works at
// any scene scale — no fixed epsilon.
Vec3 offsetRayOrigin(const Vec3& p, const Vec3& pError, const Vec3& ng, const Vec3& w);

}  // namespace strata
