#include "strata/materials/dielectric.h"

#include <algorithm>
#include <cmath>

namespace strata {

std::optional<BsdfSample> DielectricMaterial::sample(const Vec3& wo, Point2, float uLobe,
                                                     bool entering) const {
  const float eta = entering ? ior : 1.0f / ior;
  // Choosing each lobe with its own Fresnel weight makes both weights F/F and (1−F)/(1−F);
  // refraction keeps only the 1/eta² radiance compression and the tint. Total internal reflection
  // returns F = 1, and uLobe < 1 then always reflects.
  if (uLobe < fresnelDielectric(wo.z, eta))
    return BsdfSample{{-wo.x, -wo.y, wo.z}, Color(1.0f), 0.0f, true};
  const float sin2T = (1.0f - wo.z * wo.z) / (eta * eta);
  const float cosT = std::sqrt(std::max(0.0f, 1.0f - sin2T));
  return BsdfSample{{-wo.x / eta, -wo.y / eta, -cosT}, tint / (eta * eta), 0.0f, true, eta};
}

// The Fresnel equations for the s- and p-polarised amplitudes, averaged in power (Born & Wolf,
// §1.5). Snell's law gives cos θt; no real θt means total internal reflection.
float fresnelDielectric(float cosThetaI, float eta) {
  const float sin2T = (1.0f - cosThetaI * cosThetaI) / (eta * eta);
  if (sin2T >= 1.0f) return 1.0f;
  const float cosT = std::sqrt(1.0f - sin2T);
  const float rs = (cosThetaI - eta * cosT) / (cosThetaI + eta * cosT);
  const float rp = (eta * cosThetaI - cosT) / (eta * cosThetaI + cosT);
  return 0.5f * (rs * rs + rp * rp);
}

}  // namespace strata
