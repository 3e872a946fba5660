#include "strata/materials/metallic_roughness.h"

#include <algorithm>

#include "strata/sampling/warps.h"

namespace strata {
namespace {

// The cosine-weighted hemispherical average of Schlick's (1 − μ)⁵: 2∫₀¹ (1 − μ)⁵ μ dμ = 2 B(2, 6)
// = 1/21, so F̄_d = F0 + (F90 − F0)/21.
constexpr float kSchlickCosineMean = 1.0f / 21;
// The smallest probability either lobe is chosen with while it has any weight (header).
constexpr float kMinLobeProbability = 0.1f;

float schlickWeight(float cosTheta) {
  const float m = 1 - std::clamp(cosTheta, 0.0f, 1.0f);
  const float m2 = m * m;
  return m2 * m2 * m;
}

}  // namespace

Color schlickFresnel(const Color& f0, float cosTheta, const Color& f90) {
  return f0 + (f90 - f0) * schlickWeight(cosTheta);
}

// 1 − F_d(cos θ): the fraction that crosses the dielectric's interface into the base.
Color MetallicRoughnessMaterial::dielectricTransmittance(float cosTheta) const {
  return Color(1.0f) - schlickFresnel(dielectricF0(), cosTheta, Color(specular));
}

// 1 − F̄_d: the fraction of the base's Lambertian exitance that crosses the interface outwards.
Color MetallicRoughnessMaterial::diffuseExitTransmittance() const {
  return Color(1.0f) - dielectricF0() - (Color(specular) - dielectricF0()) * kSchlickCosineMean;
}

GlossyMaterial MetallicRoughnessMaterial::specularLobe() const {
  return {Color(1.0f), std::max(roughness * roughness, kMinGgxAlpha)};
}

Color MetallicRoughnessMaterial::specularF0() const {
  return (1 - metallic) * dielectricF0() + metallic * baseColor;
}

Color MetallicRoughnessMaterial::specularF90() const {
  return Color((1 - metallic) * specular + metallic);
}

float MetallicRoughnessMaterial::specularProbability(const Vec3& wo) const {
  const float d =
      luminance(diffuseColor() * dielectricTransmittance(wo.z) * diffuseExitTransmittance());
  if (!(d > 0)) return 1.0f;
  const float s = luminance(schlickFresnel(specularF0(), wo.z, specularF90()));
  return std::clamp(s / (s + d), kMinLobeProbability, 1 - kMinLobeProbability);
}

std::optional<float> MetallicRoughnessMaterial::glossyLobeAlpha(float cosThetaO) const {
  if (specularProbability({0, 0, cosThetaO}) < 0.9f) return std::nullopt;
  return specularLobe().roughness;
}

Color MetallicRoughnessMaterial::eval(const Vec3& wo, const Vec3& wi, bool) const {
  if (wo.z <= 0 || wi.z <= 0) return Color(0.0f);
  const Vec3 h = normalize(wo + wi);
  const Color specular =
      schlickFresnel(specularF0(), dot(wo, h), specularF90()) * specularLobe().eval(wo, wi, true);
  const Color diffuse = kInvPi * dielectricTransmittance(wo.z) * dielectricTransmittance(wi.z);
  return specular + diffuseColor() * diffuse;
}

float MetallicRoughnessMaterial::pdf(const Vec3& wo, const Vec3& wi, bool) const {
  if (wo.z <= 0 || wi.z <= 0) return 0.0f;
  const float ps = specularProbability(wo);
  return ps * specularLobe().pdf(wo, wi, true) + (1 - ps) * pdfCosineHemisphere(wi);
}

std::optional<BsdfSample> MetallicRoughnessMaterial::sample(const Vec3& wo, Point2 u, float uLobe,
                                                            bool) const {
  if (wo.z <= 0) return std::nullopt;
  Vec3 wi;
  if (uLobe < specularProbability(wo)) {
    const std::optional<BsdfSample> s = specularLobe().sample(wo, u, uLobe, true);
    if (!s) return std::nullopt;
    wi = s->wi;
  } else {
    wi = sampleCosineHemisphere(u);
  }
  const float p = pdf(wo, wi, true);
  if (!(p > 0)) return std::nullopt;
  return BsdfSample{wi, eval(wo, wi, true) * (wi.z / p), p, false};
}

}  // namespace strata
