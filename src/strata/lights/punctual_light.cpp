#include "strata/lights/punctual_light.h"

#include <algorithm>
#include <cmath>

namespace strata {

namespace {
Vec3 readPosition(const ParameterReader& r) {
  return r.vector("position", -kMaxCoordinate, kMaxCoordinate);
}
Vec3 readDirection(const ParameterReader& r) {
  const Vec3 d = r.vector("direction", -kMaxSceneValue, kMaxSceneValue);
  const float l = length(d);
  if (!(l > 0 && std::isfinite(l))) r.fail("direction", "must be a vector of non-zero length");
  return d / l;
}
}  // namespace

PointLightDesc PointLightDesc::read(const ParameterReader& r) {
  PointLightDesc d;
  d.emitter.position = readPosition(r);
  d.emitter.intensity = r.color("intensity", 0, float(kMaxSceneValue));
  return d;
}

SpotLightDesc SpotLightDesc::read(const ParameterReader& r) {
  SpotLightDesc d;
  PunctualEmitter& e = d.emitter;
  e.position = readPosition(r);
  e.direction = readDirection(r);
  e.intensity = r.color("intensity", 0, float(kMaxSceneValue));
  constexpr double kRadiansPerDegree = M_PI / 180;
  if (r.has("outer_cone_degrees"))
    e.outerConeRadians = float(r.number("outer_cone_degrees", 1e-4, 90) * kRadiansPerDegree);
  if (r.has("inner_cone_degrees"))
    e.innerConeRadians =
        std::min(float(r.number("inner_cone_degrees", 0, e.outerConeRadians / kRadiansPerDegree) *
                       kRadiansPerDegree),
                 e.outerConeRadians);
  if (r.has("falloff"))
    e.falloff = r.choice("falloff", {"gltf", "smoothstep"}) == 1
                    ? PunctualEmitter::Falloff::Smoothstep
                    : PunctualEmitter::Falloff::Gltf;
  return d;
}

DirectionalLightDesc DirectionalLightDesc::read(const ParameterReader& r) {
  DirectionalLightDesc d;
  d.emitter.direction = readDirection(r);
  d.emitter.intensity = r.color("irradiance", 0, float(kMaxSceneValue));
  return d;
}

PunctualLight::PunctualLight(const PunctualEmitter& desc, float sceneRadius, uint32_t index)
    : Light(Type::Delta, index),
      desc_(desc),
      cosInner_(std::cos(desc.innerConeRadians)),
      cosOuter_(std::cos(desc.outerConeRadians)),
      sceneRadius_(sceneRadius) {}

float PunctualLight::attenuation(float cosTheta) const {
  if (desc_.kind != PunctualEmitter::Kind::Spot) return 1.0f;
  if (desc_.falloff == PunctualEmitter::Falloff::Smoothstep) {
    // pbrt-v4's SmoothStep(cos θ, cos outer, cos inner); equal cones make it a step.
    if (!(cosInner_ > cosOuter_)) return cosTheta < cosOuter_ ? 0.0f : 1.0f;
    const float t = std::clamp((cosTheta - cosOuter_) / (cosInner_ - cosOuter_), 0.0f, 1.0f);
    return t * t * (3 - 2 * t);
  }
  // KHR_lights_punctual: scale = 1 / max(0.001, cos inner − cos outer), ramp squared.
  const float scale = 1.0f / std::max(0.001f, cosInner_ - cosOuter_);
  const float t = std::clamp((cosTheta - cosOuter_) * scale, 0.0f, 1.0f);
  return t * t;
}

std::optional<LightLiSample> PunctualLight::sampleLi(const LightSampleContext& ctx, Point2) const {
  if (desc_.kind == PunctualEmitter::Kind::Directional)
    return LightLiSample{desc_.intensity, -desc_.direction, 1.0f, {}, true, true};
  const Vec3 toLight = desc_.position - ctx.p;
  const float d2 = dot(toLight, toLight);
  if (!(d2 > 0) || !std::isfinite(d2)) return std::nullopt;
  const Vec3 wi = toLight / std::sqrt(d2);
  const float falloff = attenuation(dot(-wi, desc_.direction));
  if (!(falloff > 0)) return std::nullopt;
  return LightLiSample{desc_.intensity * (falloff / d2), wi, 1.0f, desc_.position, false, true};
}

Color PunctualLight::power() const {
  switch (desc_.kind) {
    case PunctualEmitter::Kind::Point:
      return desc_.intensity * (4 * kPi);
    case PunctualEmitter::Kind::Spot: {
      if (desc_.falloff == PunctualEmitter::Falloff::Smoothstep)
        return desc_.intensity *
               (2 * kPi * ((1 - cosInner_) + std::max(0.0f, cosInner_ - cosOuter_) / 2));
      // ∫ attenuation dω = 2π ∫ t(c)² dc over c = cos θ ∈ [cos outer, 1]: the ramp rises over
      // [cos outer, cos inner] (width w, or 0.001 at least) and is 1 beyond, so the integral is
      // 2π (w'/3 + (1 − cos inner)) with w' the part of the ramp that lies within the cone.
      const float width = std::max(0.001f, cosInner_ - cosOuter_);
      const float ramp = std::min(width, 1 - cosOuter_);
      const float t1 = ramp / width;  // the ramp's value where it ends (1 unless clipped at c = 1)
      const float integral = ramp * t1 * t1 / 3 + std::max(0.0f, 1 - cosOuter_ - ramp);
      return desc_.intensity * (2 * kPi * integral);
    }
    case PunctualEmitter::Kind::Directional:
      break;
  }
  return desc_.intensity * (kPi * sceneRadius_ * sceneRadius_);
}

std::optional<LightBounds> PunctualLight::bounds() const {
  if (desc_.kind == PunctualEmitter::Kind::Directional) return std::nullopt;
  LightBounds b;
  b.lo = b.hi = desc_.position;
  b.phi = luminance(power());
  if (desc_.kind == PunctualEmitter::Kind::Point) {
    b.cosThetaO = -1;  // every direction
  } else {
    b.w = desc_.direction;  // one axis, light within the outer cone about it
    b.cosThetaO = 1;
    b.cosThetaE = cosOuter_;
  }
  return b;
}

}  // namespace strata
