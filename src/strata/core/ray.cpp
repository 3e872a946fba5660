#include "strata/core/ray.h"

#include <bit>
#include <cmath>
#include <cstdint>

namespace strata {

namespace {
// The adjacent float in the direction of `direction`'s sign, so the offset point is never rounded
// back onto the surface. Bit arithmetic on the IEEE representation (pbrt-v4's NextFloatUp/Down):
// std::nextafter is a library call, and this runs for every spawned ray.
float nextFloatAway(float v, float direction) {
  if (std::isinf(v)) return v;
  if (v == 0.0f) v = direction > 0 ? 0.0f : -0.0f;  // step from the zero on the right side
  uint32_t bits = std::bit_cast<uint32_t>(v);
  bits += (!std::signbit(v) == (direction > 0)) ? 1 : -1;
  return std::bit_cast<float>(bits);
}
}  // namespace

Vec3 offsetRayOrigin(const Vec3& p, const Vec3& pError, const Vec3& ng, const Vec3& w) {
  const float d = dot(abs(ng), pError);
  Vec3 offset = ng * d;
  if (dot(w, ng) < 0) offset = -offset;
  Vec3 po = p + offset;
  po.x = offset.x != 0 ? nextFloatAway(po.x, offset.x) : po.x;
  po.y = offset.y != 0 ? nextFloatAway(po.y, offset.y) : po.y;
  po.z = offset.z != 0 ? nextFloatAway(po.z, offset.z) : po.z;
  return po;
}

}  // namespace strata
