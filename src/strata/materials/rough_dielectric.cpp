#include "strata/materials/rough_dielectric.h"

#include <algorithm>
#include <cmath>

#include "strata/materials/dielectric.h"
#include "strata/materials/glossy.h"

namespace strata {
namespace {

// The microfacet normal that scatters wo into wi, turned to h.z > 0 (Walter eq. 13 and 16), or
// nullopt where none does: wo must lie on the microfacet's front, and wi on its front for a
// reflection, on its back for a refraction (the "backfacing microfacet" cases of Walter §5.3).
std::optional<Vec3> halfVector(const Vec3& wo, const Vec3& wi, float eta) {
  Vec3 h = wi.z > 0 ? wo + wi : eta * wi + wo;
  const float len = length(h);
  if (!(len > 0)) return std::nullopt;
  h = h / len;
  if (h.z < 0) h = -h;
  const float woh = dot(wo, h), wih = dot(wi, h);
  if (woh <= 0 || (wi.z > 0 ? wih <= 0 : wih >= 0)) return std::nullopt;
  return h;
}

}  // namespace

Color RoughDielectricMaterial::eval(const Vec3& wo, const Vec3& wi, bool entering) const {
  if (wo.z <= 0 || wi.z == 0) return Color(0.0f);
  const float alpha = std::max(roughness, kMinGgxAlpha), eta = entering ? ior : 1 / ior;
  const std::optional<Vec3> h = halfVector(wo, wi, eta);
  if (!h) return Color(0.0f);
  const float cosI = std::fabs(wi.z), woh = dot(wo, *h);
  const float d = ggxD(*h, alpha), fresnel = fresnelDielectric(woh, eta);
  // G2 / (cos θo |cos θi|) = 2 / (root_o |cos θi| + root_i cos θo): the cosines cancel
  // (glossy.cpp).
  const float g2OverCosines = 2 / (ggxSmithRoot(wo, alpha) * cosI + ggxSmithRoot(wi, alpha) * wo.z);
  if (wi.z > 0) return Color(fresnel * d * g2OverCosines / 4);
  const float wih = dot(wi, *h), denominator = wih + woh / eta;
  return tint * ((1 - fresnel) * d * g2OverCosines * std::fabs(wih) * woh /
                 (denominator * denominator * eta * eta));
}

float RoughDielectricMaterial::pdf(const Vec3& wo, const Vec3& wi, bool entering) const {
  if (wo.z <= 0 || wi.z == 0) return 0.0f;
  const float alpha = std::max(roughness, kMinGgxAlpha), eta = entering ? ior : 1 / ior;
  const std::optional<Vec3> h = halfVector(wo, wi, eta);
  if (!h) return 0.0f;
  const float woh = dot(wo, *h), fresnel = fresnelDielectric(woh, eta);
  // D_wo(h) = G1(wo) (wo·h) D(h) / cos θo = 2 (wo·h) D(h) / (cos θo + root_o).
  const float visible = 2 * woh * ggxD(*h, alpha) / (wo.z + ggxSmithRoot(wo, alpha));
  if (wi.z > 0) return fresnel * visible / (4 * woh);
  const float wih = dot(wi, *h), denominator = wih + woh / eta;
  return (1 - fresnel) * visible * std::fabs(wih) / (denominator * denominator);
}

std::optional<BsdfSample> RoughDielectricMaterial::sample(const Vec3& wo, Point2 u, float uLobe,
                                                          bool entering) const {
  if (wo.z <= 0) return std::nullopt;
  const float alpha = std::max(roughness, kMinGgxAlpha), eta = entering ? ior : 1 / ior;
  const Vec3 h = sampleGgxVisibleNormal(wo, alpha, u);
  const float woh = dot(wo, h);
  if (woh <= 0) return std::nullopt;
  // Total internal reflection gives F = 1: uLobe < 1 then always reflects.
  const bool reflects = uLobe < fresnelDielectric(woh, eta);
  Vec3 wi;
  if (reflects) {
    wi = reflect(wo, h);
    if (wi.z <= 0) return std::nullopt;
  } else {
    // Snell's law about h: wi = −wo/η + (wo·h/η − cos θt) h.
    const float cosT = std::sqrt(std::max(0.0f, 1 - (1 - woh * woh) / (eta * eta)));
    wi = normalize(-wo / eta + (woh / eta - cosT) * h);
    if (wi.z >= 0) return std::nullopt;
  }
  const float p = pdf(wo, wi, entering);
  if (!(p > 0)) return std::nullopt;
  return BsdfSample{wi, eval(wo, wi, entering) * (std::fabs(wi.z) / p), p, false,
                    reflects ? 1.0f : eta};
}

}  // namespace strata
