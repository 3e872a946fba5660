// Punctual lights (glTF KHR_lights_punctual): a point, a spot and a directional light. Each is a
// delta light: all its light arrives from one direction, so no BSDF-sampled ray can ever hit it
// and only NEE finds it. Consequences, all in the integrator's NEE
// (integrators/path_integrator.cpp):
// - sampleLi returns the one direction with `delta` set and pdf 1 (the delta distribution's
//   weight, cancelled by the radiance's own delta: L is the irradiance-carrying I/d² or E);
// - its MIS weight is 1 (the other strategy's density for it is 0), and pdfLi is 0;
// - the brute-force `reference` and `bsdf` presets cannot see it (they have no NEE): a scene
//   with punctual lights renders them only under nee and mis (the CLI warns).
//
// Radiometry: point and spot emit radiant intensity I (W/sr), arriving as I/d²; the spot scales
// it by glTF's angular attenuation, the square of a linear ramp in cos θ from the outer cone (0)
// to the inner one (1) (KHR_lights_punctual, "Inner and Outer Cone Angles"). A directional light
// gives irradiance E to a surface facing it. glTF's `range` is ignored: light falls off with the
// inverse square law everywhere (physically based; the extension allows this).
//
// Power (what the light array and BVH weigh it by): 4π·I for a point, the integral of the spot's
// attenuation over the sphere for a spot, and π·R²·E for a directional light over a scene of
// bounding radius R (pbrt-v4's DistantLight::Phi).
#pragma once

#include "strata/lights/light.h"
#include "strata/scene/scene.h"

namespace strata {

class PunctualLight : public Light {
 public:
  PunctualLight(const PunctualLightDesc& desc, float sceneRadius, uint32_t index = 0);

  std::optional<LightLiSample> sampleLi(const LightSampleContext& ctx, Point2 u) const override;
  float pdfLi(const LightSampleContext&, const Vec3&, const Vec3&) const override { return 0; }
  Color power() const override;
  // Point and spot: a point with its emission cone; directional: none (picked beside the BVH,
  // like infinite lights).
  std::optional<LightBounds> bounds() const override;

  // The spot's angular attenuation for a direction `cosTheta` off its axis (1 for a point light).
  float attenuation(float cosTheta) const;

 private:
  PunctualLightDesc desc_;
  float cosInner_, cosOuter_;
  float sceneRadius_;
};

}  // namespace strata
