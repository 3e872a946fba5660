// `glossy` — GGX (Trowbridge–Reitz) microfacet reflection with the height-correlated Smith
// masking-shadowing term, constant Fresnel = reflectance, sampled by visible normals (Heitz 2018).
//   reflectance [r, g, b] in [0, 1]
//   roughness in [1e-4, 1]: GGX α (not perceptual roughness)
#pragma once

#include <array>

#include "strata/materials/scattering.h"

namespace strata {

// Roughness 0 would make D a delta that eval() cannot represent. At α = 1e-4 the surface is a
// mirror for every practical purpose, yet α² = 1e-8 and the squared denominators of D (≥ 1e-16)
// stay far above the float underflow limit, so D, pdf and weight remain finite. Every GGX lobe
// clamps its α to this.
constexpr float kMinGgxAlpha = 1e-4f;

// GGX distribution with isotropic α, in the local frame.
float ggxD(const Vec3& m, float alpha);
float ggxSmithG1(const Vec3& w, float alpha);
// |cos θ| (1 + 2Λ(w)) = √(α² (x² + y²) + z²), from which every Smith term is a ratio (glossy.cpp).
float ggxSmithRoot(const Vec3& w, float alpha);
// Heitz 2018, "Sampling the GGX Distribution of Visible Normals": a microfacet normal m drawn with
// density D_wo(m) = G1(wo) max(0, wo·m) D(m) / wo.z.
Vec3 sampleGgxVisibleNormal(const Vec3& wo, float alpha, Point2 u);

struct GlossyMaterial {
  static constexpr std::string_view kName = "glossy";
  static constexpr std::array<const char*, 2> kFields = {"reflectance", "roughness"};
  static constexpr bool kSpecular = false;
  static constexpr bool kReflectsOnly = true;  // eval is 0 wherever wi.z ≤ 0 (scattering.h)
  static GlossyMaterial read(const ParameterReader& r) {
    return {r.color("reflectance", 0, 1), r.number("roughness", 1e-4, 1.0)};
  }

  Color reflectance{1.0f};
  float roughness = 0.1f;

  void applyTextures(const TextureValues& t) { reflectance = reflectance * t.baseColor; }
  std::optional<float> glossyLobeAlpha(float) const { return roughness; }

  Color eval(const Vec3& wo, const Vec3& wi, bool) const;
  float pdf(const Vec3& wo, const Vec3& wi, bool) const;
  std::optional<BsdfSample> sample(const Vec3& wo, Point2 u, float uLobe, bool) const;
};

}  // namespace strata
