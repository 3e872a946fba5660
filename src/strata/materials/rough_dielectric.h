// `rough_dielectric` — frosted glass: GGX microfacet reflection and refraction (Walter et al. 2007,
// "Microfacet Models for Refraction through Rough Surfaces"), sampled by visible normals.
//   roughness in [1e-4, 1]: GGX α (as `glossy`'s; glTF's perceptual roughness r is α = r²)
//   ior in (1, 4]: index of refraction inside (outside is 1); at 1 the refraction would be a delta
//   tint [r, g, b] in [0, 1] (optional, default white): scales the refracted light only (glTF's
//     KHR_materials_transmission tints by the base colour; reflection stays white, as Fresnel's)
//
// Entering (wo outside) η = ior, else 1 / ior: η is the index of wi's side over wo's when wi is
// refracted. Reflection (wi.z > 0), with h = normalize(wo + wi):
//   f_r = F(wo·h) D(h) G2(wo, wi) / (4 cos θo cos θi)                         (Walter eq. 20)
// Refraction (wi.z < 0), with the generalised half vector h = ±normalize(η wi + wo) (eq. 16),
// turned to h.z > 0, and only where wo and wi each lie on their side of that microfacet:
//   f_t = tint (1 − F(wo·h)) D(h) G2 |wi·h| |wo·h| / (|cos θo| |cos θi| (wi·h + wo·h / η)²) / η²
// (eq. 21 with η_o = 1, η_i = η; the last 1/η² is the radiance compression, as the smooth
// `dielectric`'s: Veach 1997 §5.2). F: the exact unpolarised Fresnel reflectance; G2: the
// height-correlated Smith term 1 / (1 + Λ(wo) + Λ(wi)) of |cos θ| (Heitz 2014, eq. 99).
//
// Sampling (Heitz 2018's visible normals): h ~ D_wo(h) = G1(wo) max(0, wo·h) D(h) / cos θo, then
// reflect with probability F(wo·h), refract otherwise. The pdf is exact:
//   p(wi) = F D_wo(h) / (4 |wo·h|)                      (reflection Jacobian, eq. 14)
//   p(wi) = (1 − F) D_wo(h) |wi·h| / (wi·h + wo·h / η)²  (refraction Jacobian, eq. 17)
// so the weight f |cos θi| / p is G2 / G1(wo) (× tint / η² through refraction): at most 1 before
// the tint and compression. Single scattering: light that would bounce between microfacets is
// lost (bsdf_test.cpp measures how much).
#pragma once

#include <array>

#include "strata/materials/scattering.h"

namespace strata {

struct RoughDielectricMaterial {
  static constexpr std::string_view kName = "rough_dielectric";
  static constexpr std::array<const char*, 3> kFields = {"roughness", "ior", "tint"};
  static constexpr bool kSpecular = false;
  static RoughDielectricMaterial read(const ParameterReader& r) {
    const float ior = r.number("ior", 1.0, 4.0);
    // At ior 1 every microfacet passes wo straight on: the refraction is a delta, no density.
    if (ior == 1) r.fail("ior", "must be above 1 for a rough surface (`dielectric` passes ior 1)");
    return {r.number("roughness", 1e-4, 1.0), ior,
            r.has("tint") ? r.color("tint", 0, 1) : Color(1.0f)};
  }

  float roughness = 0.1f;  // GGX α
  float ior = 1.5f;
  Color tint{1.0f};

  // glTF: the base colour tints, the roughness texture scales the perceptual roughness √α.
  void applyTextures(const TextureValues& t) {
    tint = tint * t.baseColor;
    roughness *= t.roughness * t.roughness;
  }

  Color eval(const Vec3& wo, const Vec3& wi, bool entering) const;
  float pdf(const Vec3& wo, const Vec3& wi, bool entering) const;
  std::optional<BsdfSample> sample(const Vec3& wo, Point2 u, float uLobe, bool entering) const;
};

}  // namespace strata
