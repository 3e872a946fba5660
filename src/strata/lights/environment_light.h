// A constant environment ("environment": {"radiance": [r, g, b]}): radiance Le arrives from every
// direction that escapes the scene.
//
// NEE samples it cosine-weighted about the context's shading normal, pdf = cos θ / π on that
// hemisphere and 0 below: a reflecting BSDF at the context scatters only into that hemisphere, so
// this strategy covers every direction that can contribute (and NEE without MIS stays unbiased),
// and for a diffuse surface the estimate Le · albedo has no variance at all from the cosine.
// Its power, for light selection, is that of a sphere of the scene's bounding radius R bathed in
// Le: Φ = π · 4πR² · Le (pbrt-v4's UniformInfiniteLight::Phi).
#pragma once

#include "strata/lights/light.h"

namespace strata {

class EnvironmentLight : public Light {
 public:
  EnvironmentLight(const Color& radiance, float sceneRadius, uint32_t index = 0);

  std::optional<LightLiSample> sampleLi(const LightSampleContext& ctx, Point2 u) const override;
  float pdfLi(const LightSampleContext& ctx, const Vec3& wi, const Vec3& pLight) const override;
  Color Le(const Ray&) const override { return radiance_; }
  Color power() const override;

 private:
  Color radiance_;
  float sceneRadius_;
};

}  // namespace strata
