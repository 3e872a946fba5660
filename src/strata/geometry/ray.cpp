#include "strata/geometry/ray.h"

#include <cmath>

namespace strata {

namespace {
// The next float away from zero (or toward it), so the offset point is never rounded back.
float nextFloatAway(float v, float direction) {
  return std::nextafter(v, direction > 0 ? std::numeric_limits<float>::infinity()
                                         : -std::numeric_limits<float>::infinity());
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
