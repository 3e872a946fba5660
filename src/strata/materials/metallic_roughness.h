// `metallic_roughness` — glTF 2.0's metallic-roughness material (glTF 2.0 specification,
// Appendix B): a GGX specular lobe over a Lambertian base, blended from a dielectric of ior 1.5
// to a metal by `metallic`.
//   base_color [r, g, b] in [0, 1]
//   metallic in [0, 1]
//   roughness in [0, 1]: glTF's perceptual roughness; GGX α = roughness² (at least kMinGgxAlpha)
// and, from glTF only (KHR_materials_ior, KHR_materials_specular), the dielectric's Fresnel
//   specularColor [r, g, b] ≥ 0: ((ior − 1)/(ior + 1))² × specularColorFactor × its texture
//     (0.04 by default: ior 1.5, white)
//   specular in [0, 1]: specularFactor × its texture's alpha (1 by default)
// as the extension defines them: the dielectric's F0 = min(specularColor, 1) specular and
// F90 = specular, F_d = F0 + (F90 − F0)(1 − cos)⁵ per channel; every use of F_d below is with
// these (the constants quoted are for the defaults).
//
// f(wo, wi) = F(wo·h) f_ggx + (1 − metallic) base / π · (1 − F_d(cos θo)) (1 − F_d(cos θi))
// - f_ggx = D G2 / (4 cos θo cos θi): the glossy kind's lobe with R = 1 (GGX D of Walter et al.
//   2007, the height-correlated Smith G2 of Heitz 2014, visible-normal sampling of Heitz 2018).
// - F: Schlick 1994, F0 + (1 − F0)(1 − cos)⁵ with F0 = mix(0.04, base, metallic); F_d: the same
//   with the dielectric's F0 = ((1.5 − 1) / (1.5 + 1))² = 0.04 and F90 = 1. glTF's material is
//   mix(dielectric_brdf, metal_brdf, metallic), and Schlick is linear in F0, so the two specular
//   terms (1 − m) F_d f_ggx + m F_base f_ggx are exactly the one F f_ggx above.
//
// Energy. glTF's dielectric_brdf, fresnel_mix, weighs the diffuse by 1 − F_d(v·h) of each
// direction pair. That creates energy: for a white base, metallic 0, the directional albedo
// ∫ f cos θi dωi reaches 1.92 (roughness 0.01, θo = 89.95°; 1.59 at θo = 85°, roughness 0.05),
// because towards grazing the specular lobe reflects F(cos θo) → 1 of the light while v·h of the
// diffuse directions stays near cos 45°, so the diffuse keeps nearly all of it as well. Here the
// diffuse is weighed instead by the Fresnel transmittance into the base and back out of it,
// (1 − F_d(cos θo)) (1 − F_d(cos θi)): a smooth interface over a Lambertian substrate with its
// internal reflections dropped, like the coupled diffuse terms of Shirley et al. 1997 and
// Ashikhmin & Shirley 2000 without their renormalising constants. It is reciprocal (symmetric in
// wo and wi), and its albedo is closed-form: (1 − F_d(cos θo)) (1 − F̄_d), where
// F̄_d = 2∫₀¹ F_d(μ) μ dμ = F0 + (F90 − F0)/21.
//
// Why ρ ≤ 1 everywhere. ρ is linear in metallic (a mix of two BRDFs) and, per channel, in the
// base colour; bilinear, it peaks at a corner of the parameter square. The metal corners reflect
// at most what reaches the microfacets (F ≤ 1, G2 ≤ G1); the black dielectric is a
// Schlick-weighted GGX lobe alone; the white dielectric has
// ρ = E_spec(wo) + (1 − F_d(cos θo)) (1 − F̄_d). As α → 0, E_spec → F_d(cos θo) and
// ρ → 1 − F̄_d (1 − F_d(cos θo)) < 1, reaching 1 only as cos θo → 0. Measured with 300²
// stratified samples per case on 41 roughnesses in [0.01, 1] × 181 angles θo in [0°, 89.95°],
// and in 0.1° steps over [86°, 90°) at roughness ≤ 0.05: at most 0.9983 (α = 1e-4,
// θo = 89.8°, where the limit formula gives 0.9986). The alternative weight
// 1 − max(F_d(cos θo), F_d(cos θi)) reached 1.0000 on the coarse grid: no margin. The price: the
// white dielectric reflects 0.918 at normal incidence (glTF's: 1.000), the energy its internal
// reflections would have returned. bsdf_test.cpp's furnace tests check the bound.
//
// Sampling. One sample picks a lobe by uLobe: specular with p_s(wo) = s / (s + d), from the
// lobes' albedos at wo: s = lum F(cos θo) (the specular lobe's as α → 0), d = lum((1 − m) base)
// (1 − F_d(cos θo))(1 − F̄_d) (the diffuse lobe's, exact). p_s is clamped to [0.1, 0.9] unless
// d = 0 (a pure metal, a black base: p_s = 1): s misjudges rough lobes, whose microfacets see
// F(wo·h) up to 1, and the clamp bounds every sample's weight by 1/p_s + 1/(1 − p_s) ≤ 11.1.
// pdf = p_s pdf_ggx + (1 − p_s) cos θi / π exactly (MIS weighs by the density of the whole
// sampler), and a sample's weight is f cos θi / pdf with the full f and that pdf, so sample()
// agrees with eval() and pdf() whichever lobe drew wi.
#pragma once

#include <array>

#include "strata/materials/glossy.h"
#include "strata/materials/scattering.h"

namespace strata {

// Schlick 1994: F0 + (F90 − F0)(1 − cos θ)⁵, cos θ clamped to [0, 1].
Color schlickFresnel(const Color& f0, float cosTheta, const Color& f90 = Color(1.0f));

struct MetallicRoughnessMaterial {
  static constexpr std::string_view kName = "metallic_roughness";
  static constexpr std::array<const char*, 3> kFields = {"base_color", "metallic", "roughness"};
  static constexpr bool kSpecular = false;
  static constexpr bool kReflectsOnly = true;  // eval is 0 wherever wi.z ≤ 0 (scattering.h)
  static MetallicRoughnessMaterial read(const ParameterReader& r) {
    return {r.color("base_color", 0, 1), r.number("metallic", 0, 1), r.number("roughness", 0, 1)};
  }

  Color baseColor{1.0f};
  float metallic = 1;
  float roughness = 1;  // perceptual: α = roughness²
  Color specularColor{0.04f};
  float specular = 1;

  void applyTextures(const TextureValues& t) {
    baseColor = baseColor * t.baseColor;
    metallic *= t.metallic;
    roughness *= t.roughness;
    specularColor = specularColor * t.specularColor;
    specular *= t.specular;
  }
  // Only where the specular lobe takes ≥ 90 % of the samples (metals, grazing dielectrics): the
  // lobe term would starve a plastic's diffuse lobe of the lights away from the mirror direction.
  std::optional<float> glossyLobeAlpha(float cosThetaO) const;

  Color eval(const Vec3& wo, const Vec3& wi, bool) const;
  float pdf(const Vec3& wo, const Vec3& wi, bool) const;
  std::optional<BsdfSample> sample(const Vec3& wo, Point2 u, float uLobe, bool) const;

  // The specular lobe without its Fresnel factor: R = 1, α = max(roughness², kMinGgxAlpha).
  GlossyMaterial specularLobe() const;
  Color specularF0() const;
  Color specularF90() const;
  Color dielectricF0() const { return min(specularColor, Color(1.0f)) * specular; }
  Color dielectricTransmittance(float cosTheta) const;
  Color diffuseExitTransmittance() const;
  Color diffuseColor() const { return (1 - metallic) * baseColor; }
  // p_s, the probability that sample() draws from the specular lobe; depends on wo only through
  // cos θo = wo.z.
  float specularProbability(const Vec3& wo) const;
};

}  // namespace strata
