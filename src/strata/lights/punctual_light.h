// Punctual lights: a point, a spot and a directional light (a scene file's "lights" entries of
// those types, and glTF's KHR_lights_punctual). Parameters:
//   point:       position [x, y, z], intensity [r, g, b] ≥ 0 (W/sr)
//   spot:        position, direction [x, y, z] (the way the light travels; any length but 0),
//                intensity, outer_cone_degrees in (0, 90] (default 45), inner_cone_degrees in
//                [0, outer] (default 0), falloff "gltf" (default) or "smoothstep"
//   directional: direction, irradiance [r, g, b] ≥ 0 (W/m², on a surface facing the light)
// Each is a delta light: all its light arrives from one direction, so no BSDF-sampled ray can ever
// hit it and only NEE finds it. Consequences, all in the integrator's NEE
// (integrators/path_integrator.cpp):
// - sampleLi returns the one direction with `delta` set and pdf 1 (the delta distribution's
//   weight, cancelled by the radiance's own delta: L is the irradiance-carrying I/d² or E);
// - its MIS weight is 1 (the other strategy's density for it is 0), and pdfLi is 0;
// - the brute-force `reference` and `bsdf` presets cannot see it (they have no NEE): a scene
//   with punctual lights renders them only under nee and mis (the CLI warns).
//
// Radiometry: point and spot emit radiant intensity I (W/sr), arriving as I/d²; the spot scales
// it by an angular attenuation between the outer cone (0) and the inner one (1): glTF's, the
// square of a linear ramp in cos θ (KHR_lights_punctual, "Inner and Outer Cone Angles"), or
// pbrt-v4's, the smoothstep t²(3 − 2t) of that ramp (SpotLight::I in pbrt-v4's lights.cpp; the
// pbrt-v4 reader's choice). A directional light
// gives irradiance E to a surface facing it. glTF's `range` is ignored: light falls off with the
// inverse square law everywhere (physically based; the extension allows this).
//
// Power (what the light array and BVH weigh it by): 4π·I for a point, the integral of the spot's
// attenuation over the sphere for a spot (smoothstep: 2π((1 − cos inner) + (cos inner − cos
// outer)/2) exactly, as ∫₀¹ t²(3 − 2t) dt = 1/2 — pbrt-v4's SpotLight::Phi), and π·R²·E for a
// directional light over a scene of bounding radius R (pbrt-v4's DistantLight::Phi).
#pragma once

#include <array>
#include <memory>
#include <string_view>

#include "strata/core/parameter_reader.h"
#include "strata/lights/light.h"

namespace strata {

// What every punctual light is: the spot's cone makes a point light a spot.
struct PunctualEmitter {
  enum class Kind { Point, Spot, Directional };
  enum class Falloff { Gltf, Smoothstep };  // the spot's ramp between its cones
  Kind kind = Kind::Point;
  Vec3 position{0.0f};             // point, spot
  Vec3 direction{0.0f, 0.0f, -1};  // spot, directional: unit, the way the light travels
  Color intensity{1.0f};           // I (W/sr) for point and spot, E (W/m²) for directional
  float innerConeRadians = 0, outerConeRadians = kPi / 4;  // spot: full below inner, 0 past outer
  Falloff falloff = Falloff::Gltf;
};

// The scene-file kinds share their emitter and its factory; each reads its own fields.
template <PunctualEmitter::Kind K>
struct PunctualLightDesc {
  static constexpr bool kDelta = true;
  std::unique_ptr<Light> make(const LightContext& context) const;

  PunctualEmitter emitter{K};
};

struct PointLightDesc : PunctualLightDesc<PunctualEmitter::Kind::Point> {
  static constexpr std::string_view kName = "point";
  static constexpr std::array<const char*, 2> kFields = {"position", "intensity"};
  static PointLightDesc read(const ParameterReader& r);
};

struct SpotLightDesc : PunctualLightDesc<PunctualEmitter::Kind::Spot> {
  static constexpr std::string_view kName = "spot";
  static constexpr std::array<const char*, 6> kFields = {
      "position", "direction", "intensity", "outer_cone_degrees", "inner_cone_degrees", "falloff"};
  static SpotLightDesc read(const ParameterReader& r);
};

struct DirectionalLightDesc : PunctualLightDesc<PunctualEmitter::Kind::Directional> {
  static constexpr std::string_view kName = "directional";
  static constexpr std::array<const char*, 2> kFields = {"direction", "irradiance"};
  static DirectionalLightDesc read(const ParameterReader& r);
};

class PunctualLight : public Light {
 public:
  PunctualLight(const PunctualEmitter& emitter, float sceneRadius, uint32_t index = 0);

  std::optional<LightLiSample> sampleLi(const LightSampleContext& ctx, Point2 u) const override;
  float pdfLi(const LightSampleContext&, const Vec3&, const Vec3&) const override { return 0; }
  Color power() const override;
  // Point and spot: a point with its emission cone; directional: none (picked beside the BVH,
  // like infinite lights).
  std::optional<LightBounds> bounds() const override;

  // The spot's angular attenuation for a direction `cosTheta` off its axis (1 for a point light).
  float attenuation(float cosTheta) const;

 private:
  PunctualEmitter desc_;
  float cosInner_, cosOuter_;
  float sceneRadius_;
};

template <PunctualEmitter::Kind K>
std::unique_ptr<Light> PunctualLightDesc<K>::make(const LightContext& context) const {
  return std::make_unique<PunctualLight>(emitter, context.sceneRadius, context.index);
}

}  // namespace strata
