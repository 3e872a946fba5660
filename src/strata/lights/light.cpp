#include "strata/lights/light.h"

#include <cmath>

namespace strata {

float AreaLight::areaToSolidAngle(const Vec3& ref, const Vec3& p, const Vec3& n, float area,
                                  bool oneSided) {
  const Vec3 d = p - ref;
  const float dist2 = dot(d, d);
  if (!(dist2 > 0) || !(area > 0)) return 0;
  float cosLight = -dot(n, d) / std::sqrt(dist2);
  if (!oneSided) cosLight = std::fabs(cosLight);
  if (!(cosLight > 0)) return 0;
  const float pdf = dist2 / (area * cosLight);
  return std::isfinite(pdf) ? pdf : 0.0f;
}

}  // namespace strata
