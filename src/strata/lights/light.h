// The light interface (after pbrt-v4's): a light is sampled from a shading context, gives the
// density of any direction from a context, tells the radiance it emits, and its power.
//
// - sampleLi(ctx, u): a direction towards the light, the radiance arriving along it, its
//   solid-angle density at ctx.p, and where the shadow ray ends. nullopt exactly when the density
//   would be 0; a returned sample has 0 < pdf < ∞.
// - pdfLi(ctx, wi, pLight): the density sampleLi gives wi. Area lights take the point pLight the
//   ray found on them (the integrator knows it from Embree: no second intersection, so the pdf
//   is evaluated at exactly the point the radiance came from); infinite lights ignore it.
// - L(n, uv, w): radiance an area light's surface point (geometric normal n, texture coordinates
//   uv) sends towards w. Le(ray): radiance an
//   infinite light sends along a ray that escapes the scene. Both read the emission from its one
//   source (the emissive material, or the environment), for path hits and NEE alike.
// - power(): emitted flux Φ, what the light array weighs lights by, times visibility(): the share
//   of it that is not blocked right at the light (render/light_visibility.h; 1 unless measured).
// - bounds(): where the light is, which way it faces and its power, for the light BVH
//   (lights/light_bounds.h); none for infinite lights.
//
// Kinds: triangle_light.h, sphere_light.h (area: made from emissive shapes), and the kinds a scene
// file names, listed in light_kinds.h: environment_light.h (infinite), punctual_light.h (delta).
// Each sampled one is χ²-tested in NAME_test.cpp (delta lights against their closed form). Adding a
// kind: its file, one entry in light_kinds.h, its test.
#pragma once

#include <cstdint>
#include <optional>

#include "strata/core/ray.h"
#include "strata/core/vec.h"
#include "strata/lights/light_bounds.h"
#include "strata/materials/textured.h"
#include "strata/settings/settings.h"

namespace strata {

// Where light is gathered: the shading point and its shading normal, turned to the side the path
// arrived from (the hemisphere a reflecting BSDF scatters into).
struct LightSampleContext {
  Vec3 p;
  Vec3 n;
  float time = 0;        // the path's time: where moving lights are (lights/moving_light.h)
  GlossyLobe lobe = {};  // the BSDF's glossy lobe, which the light BVH weighs by (light_bounds.h)
  // The BSDF reflects only (materials/scattering.h): light from behind the plane through p with
  // normal n is never scattered, and the light BVH culls lights wholly behind it.
  bool reflectsOnly = false;
};

struct LightLiSample {
  Color L;             // radiance arriving at ctx.p from the light along wi
  Vec3 wi;             // unit direction from ctx.p towards the light
  float pdf;           // solid-angle density of wi
  Vec3 pLight;         // the point on the light (area lights); the shadow ray ends there
  bool infinite;       // an infinite light: the shadow ray is unbounded
  bool delta = false;  // a punctual light: pdf is the delta's weight 1, MIS weight 1
};

// What a light kind's make() is given besides its own parameters (render/render_scene.cpp).
struct LightContext {
  float sceneRadius;  // of a sphere around the whole scene at any time (infinite lights' power)
  const Settings& settings;
  uint32_t index;  // the light's position in the render scene's list
};

class Light {
 public:
  // Delta: punctual lights (punctual_light.h), which only NEE can find.
  enum class Type { Area, Infinite, Delta };

  Light(Type type, uint32_t index) : type_(type), index_(index) {}
  virtual ~Light() = default;

  Type type() const { return type_; }
  // Position in the render scene's list of lights (what light samplers index by).
  uint32_t index() const { return index_; }

  virtual std::optional<LightLiSample> sampleLi(const LightSampleContext& ctx, Point2 u) const = 0;
  virtual float pdfLi(const LightSampleContext& ctx, const Vec3& wi, const Vec3& pLight) const = 0;
  virtual Color L(const Vec3& /*n*/, const TexCoords& /*uv*/, const Vec3& /*w*/) const {
    return Color(0.0f);
  }
  virtual Color Le(const Ray&) const { return Color(0.0f); }
  virtual Color power() const = 0;
  virtual std::optional<LightBounds> bounds() const { return std::nullopt; }
  float visibility() const { return visibility_; }
  void setVisibility(float v) { visibility_ = v; }

 private:
  Type type_;
  uint32_t index_;
  float visibility_ = 1;
};

// An emissive surface: a one-sided Lambertian emitter whose radiance is its material's emission
// (the side the geometric normal faces; nothing behind), or a two-sided one
// (a triangle of a Material::emissionTwoSided material; a sphere's inside never emits).
// With an emission texture (or an alpha mask) the radiance varies over the surface: `textures`
// are the scene's, which the material refers to (materials/textured.h).
class AreaLight : public Light {
 public:
  AreaLight(const Material& material, uint32_t index, TextureList textures = {},
            bool twoSided = false)
      : Light(Type::Area, index), material_(&material), textures_(textures), twoSided_(twoSided) {}
  // The untextured emission (the material's factor).
  const Color& emission() const { return material_->emission; }
  Color emission(const TexCoords& uv) const { return emissionAt(*material_, textures_, uv); }
  bool textured() const {
    return material_->textures.emission != MaterialTextures::kNone ||
           material_->textures.alphaCutoff >= 0;
  }
  bool twoSided() const { return twoSided_; }
  Color L(const Vec3& n, const TexCoords& uv, const Vec3& w) const override {
    return dot(n, w) > 0 || twoSided() ? emission(uv) : Color(0.0f);
  }

 protected:
  // Solid-angle density at `ref` of uniform area sampling, for point p with unit normal n:
  // pdf_ω = d² / (A · cos θ_light), cos θ_light = dot(n, −wi). One-sided: 0 unless cos θ_light > 0;
  // two-sided (the inside of a sphere) takes |cos θ_light|. 0 when the density is not finite.
  static float areaToSolidAngle(const Vec3& ref, const Vec3& p, const Vec3& n, float area,
                                bool oneSided);

 private:
  const Material* material_;
  TextureList textures_;
  bool twoSided_;
};

}  // namespace strata
