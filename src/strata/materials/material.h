// Surface materials as plain data: a name, a kind with its parameters, and the emission. Any
// material may emit: emission is the radiance leaving the front face (the side its
// counter-clockwise winding faces; a sphere's outside), or both faces of a triangle when
// `emission_two_sided` is set (pbrt-v4's twosided area lights), read by the area light it makes
// (lights/light.h). Reflection is two-sided. The scattering functions are each kind's own
// (diffuse.h, mirror.h, dielectric.h, glossy.h, metallic_roughness.h, rough_dielectric.h); bsdf.h
// dispatches to them.
//
// Adding a material kind: its header (parameters, read(), eval/pdf/sample — see scattering.h),
// one entry in MaterialKind below, its test. The scene loader and the BSDF find it from here.
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <variant>

#include "strata/core/vec.h"
#include "strata/materials/dielectric.h"
#include "strata/materials/diffuse.h"
#include "strata/materials/glossy.h"
#include "strata/materials/metallic_roughness.h"
#include "strata/materials/mirror.h"
#include "strata/materials/rough_dielectric.h"

namespace strata {

using MaterialKind =
    std::variant<DiffuseMaterial, MirrorMaterial, DielectricMaterial, GlossyMaterial,
                 MetallicRoughnessMaterial, RoughDielectricMaterial>;

// KHR_texture_transform of one texture reference: uv' = T · R · S · uv with T the offset, R the
// rotation by r (clockwise in uv: u' = cos r · u + sin r · v, v' = −sin r · u + cos r · v) and S
// the scale, as the 2 × 3 matrix m: u' = m0 u + m1 v + m2, v' = m3 u + m4 v + m5.
// Beer–Lambert: the fraction of radiance left after `distance` through a medium that absorbs
// σ_a per unit length, exp(−σ_a d) per channel; a channel with σ_a = 0 keeps all of it (also
// over an infinite distance, where the product σ_a d would be 0 · ∞).
inline Color beerLambertTransmittance(const Color& absorption, float distance) {
  auto channel = [&](float sigma) { return sigma > 0 ? std::exp(-sigma * distance) : 1.0f; };
  return {channel(absorption.x), channel(absorption.y), channel(absorption.z)};
}

// texCoord: the uv set the texture reads (glTF's textureInfo.texCoord, 0 or 1).
struct UvTransform {
  float m[6] = {1, 0, 0, 0, 1, 0};
  bool identity = true;
  int texCoord = 0;

  static UvTransform of(Point2 offset, float rotation, Point2 scale) {
    const float c = std::cos(rotation), s = std::sin(rotation);
    return {{c * scale.x, s * scale.y, offset.x, -s * scale.x, c * scale.y, offset.y}, false};
  }
  Point2 apply(Point2 uv) const {
    if (identity) return uv;
    return {m[0] * uv.x + m[1] * uv.y + m[2], m[3] * uv.x + m[4] * uv.y + m[5]};
  }
};

// The image textures a material's parameters are multiplied by, as indices into Scene::textures
// (kNone: untextured); glTF's metallic-roughness conventions (materials/textured.h applies them).
struct MaterialTextures {
  static constexpr int kNone = -1;
  int baseColor = kNone;  // × base colour / albedo / reflectance (sRGB-decoded), alpha × α
  int metallicRoughness = kNone;  // B × metallic, G × roughness
  int normal = kNone;             // tangent-space normal map
  int emission = kNone;           // × emission (sRGB-decoded)
  int alphaMap = kNone;           // its alpha × α (MTL's map_d: a coverage map of its own)
  int specular = kNone;           // its alpha × specular (glTF's KHR_materials_specular)
  int specularColor = kNone;      // × specular colour (sRGB-decoded)
  int bump = kNone;               // a height map, its red channel (MTL's grey bump / map_Bump)
  float normalScale = 1;          // scales the map's x and y
  float bumpScale = 1;            // the displacement is bumpScale × height, in scene units
  float alpha = 1;                // base colour's alpha factor
  float alphaCutoff = -1;         // alpha mode MASK: cut out where α < cutoff; < 0: opaque
  // Each texture's uv transform (the base colour's also places the alpha it holds).
  UvTransform baseColorUv, metallicRoughnessUv, normalUv, emissionUv, alphaMapUv, specularUv,
      specularColorUv, bumpUv;

  bool any() const {
    return baseColor != kNone || metallicRoughness != kNone || normal != kNone ||
           emission != kNone || alphaMap != kNone || specular != kNone || specularColor != kNone ||
           bump != kNone || alphaCutoff >= 0;
  }
};

struct Material {
  std::string name;
  MaterialKind kind = DiffuseMaterial{};
  Color emission{0.0f};  // emitted radiance, W·sr⁻¹·m⁻² per channel
  MaterialTextures textures;
  // The absorption coefficient σ_a (per unit length, per channel) of the medium behind the
  // surface, inside the closed mesh it bounds (glTF's KHR_materials_volume); 0: none. A path that
  // refracts in through the front face travels in it until it refracts out through a surface
  // with a medium of its own (integrators/path_integrator.cpp; media do not nest).
  Color absorption{0.0f};
  // Triangles emit `emission` from both faces (pbrt-v4's twosided area lights; spheres: the outside
  // only). Last, so that aggregate initialisers {name, kind, emission, textures} keep their
  // meaning.
  bool emissionTwoSided = false;

  bool isEmissive() const { return !isBlack(emission); }
  bool isSpecular() const {
    return std::visit([](const auto& k) { return k.kSpecular; }, kind);
  }
  // The GGX α of the glossy lobe that dominates sampling at cos θo, if any (scattering.h).
  std::optional<float> glossyLobeAlpha(float cosThetaO) const {
    return std::visit(
        [&](const auto& k) -> std::optional<float> {
          if constexpr (requires { k.glossyLobeAlpha(cosThetaO); })
            return k.glossyLobeAlpha(cosThetaO);
          return std::nullopt;
        },
        kind);
  }
  std::string_view kindName() const {
    return std::visit([](const auto& k) { return k.kName; }, kind);
  }
  // The parameters, when the material is of kind K (else null).
  template <class K>
  const K* as() const {
    return std::get_if<K>(&kind);
  }
};

}  // namespace strata
