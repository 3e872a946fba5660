// An emissive sphere as a light; its outside emits. From outside, sampleLi samples the cone of
// directions the sphere subtends uniformly (pbrt-v4 §6.2.4); from inside, the sphere's area
// uniformly (the inside does not emit, so the radiance is 0, but the density is a valid one and
// pdfLi reports the same, so MIS weights stay consistent).
//
// The cone is computed in double, with 1 − cos θ_max as sin²θ_max / (1 + cos θ_max): equal to it
// but free of cancellation, so a small distant light (veach-mis: r = 0.0333 at d ≈ 10,
// 1 − cos θ_max ≈ 5.5e-6) keeps full precision. Where the density overflows float (r/d ≲ 3e-20),
// sampleLi gives nullopt and pdfLi 0: the two always agree.
#pragma once

#include "strata/lights/light.h"

namespace strata {

class SphereLight : public AreaLight {
 public:
  SphereLight(const Vec3& center, float radius, const Material& material, uint32_t index = 0);

  std::optional<LightLiSample> sampleLi(const LightSampleContext& ctx, Point2 u) const override;
  float pdfLi(const LightSampleContext& ctx, const Vec3& wi, const Vec3& pLight) const override;
  // Φ = π · A · Le with A = 4πr².
  Color power() const override { return emission() * (kPi * area_); }
  // Its box; normals in every direction (θo = π), Lambertian emission.
  std::optional<LightBounds> bounds() const override {
    LightBounds b;
    b.lo = center_ - Vec3(radius_);
    b.hi = center_ + Vec3(radius_);
    b.cosThetaO = -1;
    b.phi = luminance(power());
    return b;
  }

 private:
  Vec3 center_;
  float radius_, area_;
};

}  // namespace strata
