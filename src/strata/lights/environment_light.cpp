#include "strata/lights/environment_light.h"

#include <algorithm>
#include <cfloat>
#include <cmath>

#include "strata/sampling/warps.h"

namespace strata {

EnvironmentLight::EnvironmentLight(const Color& radiance, float sceneRadius, uint32_t index)
    : Light(Type::Infinite, index), radiance_(radiance), sceneRadius_(sceneRadius) {}

std::optional<LightLiSample> EnvironmentLight::sampleLi(const LightSampleContext& ctx,
                                                        Point2 u) const {
  const Vec3 wi = Frame(ctx.n).toWorld(sampleCosineHemisphere(u));
  // The density from pdfLi itself, so that the two agree to the bit (also at the horizon).
  const float pdf = pdfLi(ctx, wi, {});
  if (!(pdf > 0)) return std::nullopt;
  return LightLiSample{radiance_, wi, pdf, {}, true};
}

float EnvironmentLight::pdfLi(const LightSampleContext& ctx, const Vec3& wi, const Vec3&) const {
  const float cosTheta = dot(ctx.n, wi);
  return cosTheta > 0 ? cosTheta * kInvPi : 0.0f;
}

Color EnvironmentLight::power() const {
  // In double, capped at the largest float: R may be up to kMaxCoordinate, and an infinite power
  // would count as no importance at all in the light array.
  const double area = 4 * M_PI * M_PI * double(sceneRadius_) * double(sceneRadius_);
  auto channel = [&](float le) { return float(std::min<double>(FLT_MAX, le * area)); };
  return {channel(radiance_.x), channel(radiance_.y), channel(radiance_.z)};
}

}  // namespace strata
