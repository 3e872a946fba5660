#include "strata/lights/environment_light.h"

#include "strata/sampling/warps.h"

namespace strata {

EnvironmentLight::EnvironmentLight(const Color& radiance, float sceneRadius, uint32_t index)
    : Light(Type::Infinite, index), radiance_(radiance), sceneRadius_(sceneRadius) {}

std::optional<LightLiSample> EnvironmentLight::sampleLi(const LightSampleContext& ctx,
                                                        Point2 u) const {
  const Vec3 local = sampleCosineHemisphere(u);
  const float pdf = pdfCosineHemisphere(local);
  if (!(pdf > 0)) return std::nullopt;
  return LightLiSample{radiance_, Frame(ctx.n).toWorld(local), pdf, {}, true};
}

float EnvironmentLight::pdfLi(const LightSampleContext& ctx, const Vec3& wi, const Vec3&) const {
  const float cosTheta = dot(ctx.n, wi);
  return cosTheta > 0 ? cosTheta * kInvPi : 0.0f;
}

Color EnvironmentLight::power() const {
  return radiance_ * (4 * kPi * kPi * sceneRadius_ * sceneRadius_);
}

}  // namespace strata
