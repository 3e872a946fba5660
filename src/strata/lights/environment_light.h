// The environment ("environment" in a scene file, or a "lights" entry of that type): radiance
// arriving from every direction that escapes the scene — a constant sky, or an equirectangular
// (lat-long) map.
//   radiance [r, g, b] ≥ 0: a constant sky (nothing else may be given with it), or
//   file: the map (EXR, Radiance .hdr, or PNG/JPEG taken as sRGB), relative to the scene file;
//     every texel finite and ≥ 0
//   scale ≥ 0 (default 1): radiance = scale · texel; rotation_degrees (default 0): see below
//
// Mapping (+y up; Blender's equirectangular convention after its z-up → y-up export, and the u of
// Khronos glTF-Sample-Viewer's panorama shader): for a direction d = (x, y, z),
//   θ = acos(y) ∈ [0, π] from +y,  φ = atan2(z, x) ∈ (−π, π],
//   u = 1/2 + φ / (2π),  v = θ / π,
// so row 0 (v = 0) is the zenith, the image centre looks along +x, u = 3/4 along +z and the left
// and right edges along −x, as seen from inside the sphere (not mirrored). rotation_degrees = α
// turns the map about +y by the right-hand rule (counter-clockwise seen from above): what the
// unrotated map shows in direction d is seen in direction R_y(α) d.
//
// Radiance: scale · the texel (u, v) lies in — nearest texel, piecewise constant. So Le, the
// sampling density and pdfLi describe one and the same function, and closed forms (a map that is
// L above the horizon and 0 below gives a diffuse floor exactly ρL) hold without filtering error;
// the price is visible texels in a mirror when the map is coarse.
//
// NEE's strategies (--env-sampling):
// - importance, with a map: a piecewise-constant distribution over texels ∝ luminance · sin θ of
//   the row centre (sampling/distribution2d.h; PBR 3rd ed. §14.2.4, pbrt-v3 InfiniteAreaLight). A
//   point (u, v) of density p(u, v) is direction d with dω = 2π² sin θ du dv, so
//   pdf_ω = p(u, v) / (2π² sin θ). Black texels (zero luminance, texels being ≥ 0) have density
//   0: sampleLi never returns them and pdfLi is 0 there. They send no light, so NEE misses
//   nothing (and where NEE's density is 0, emissionWeight counts a path's own escape in full).
// - importance, constant sky: cosine-weighted about the context's shading normal, pdf cos θ / π
//   on that hemisphere — for a constant Le this is the exact importance of Le · cos θ (a diffuse
//   surface's estimate then has no variance), and a reflecting BSDF scatters only into that
//   hemisphere, so NEE without MIS still covers every contributing direction.
// - uniform: uniform over the sphere, pdf 1/(4π), map or not.
//
// Power, for light selection: a sphere of the scene's bounding radius R bathed in the sky,
// Φ = π · 4πR² · L̄ per channel, L̄ the radiance averaged over the sphere of directions (each
// texel weighted by its exact solid angle) — pbrt-v4's ImageInfiniteLight::Phi, and for a constant
// sky its UniformInfiniteLight::Phi.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string_view>

#include "strata/core/parameter_reader.h"
#include "strata/lights/light.h"
#include "strata/sampling/distribution2d.h"
#include "strata/settings/settings.h"
#include "strata/textures/texture.h"

namespace strata {

// Without a map it is the constant `radiance`; with one, radiance(ω) = scale · map(ω).
struct EnvironmentDesc {
  static constexpr std::string_view kName = "environment";
  static constexpr std::array<const char*, 4> kFields = {"radiance", "file", "scale",
                                                         "rotation_degrees"};
  static constexpr bool kDelta = false;
  static EnvironmentDesc read(const ParameterReader& r);
  // None for a sky that sends no light at all (black, a black map, or scale 0).
  std::unique_ptr<Light> make(const LightContext& context) const;

  explicit EnvironmentDesc(const Color& radiance = Color(1.0f)) : radiance(radiance) {}

  Color radiance;
  std::shared_ptr<const Texture> map;
  float scale = 1;
  float rotationDegrees = 0;
};

// Whether the environment sends any light at all (a black sky or map, or scale 0, does not).
bool emitsLight(const EnvironmentDesc& sky);

class EnvironmentLight : public Light {
 public:
  // sky.map's texels must be finite and ≥ 0 (the loader checks).
  EnvironmentLight(const EnvironmentDesc& sky, float sceneRadius,
                   EnvironmentSampling sampling = EnvironmentSampling::Importance,
                   uint32_t index = 0);

  std::optional<LightLiSample> sampleLi(const LightSampleContext& ctx, Point2 u) const override;
  float pdfLi(const LightSampleContext& ctx, const Vec3& wi, const Vec3& pLight) const override;
  Color Le(const Ray& ray) const override { return radiance(ray.direction); }
  Color power() const override;

  // The radiance arriving from direction w (any length, not zero).
  Color radiance(const Vec3& w) const;
  // The map coordinates (u, v) ∈ [0, 1]² of direction w, and back (the mapping above).
  Point2 mapCoordinates(const Vec3& w) const;
  Vec3 direction(Point2 uv) const;

 private:
  Color constant_;
  std::shared_ptr<const Texture> map_;
  float scale_;
  float cosRotation_, sinRotation_;
  EnvironmentSampling sampling_;
  std::optional<Distribution2D> distribution_;  // a map under importance sampling
  Color meanRadiance_;                          // over the sphere of directions
  float sceneRadius_;
};

}  // namespace strata
