#include "strata/materials/glossy.h"

#include <algorithm>
#include <cmath>

namespace strata {
// |cos θ| (1 + 2Λ(w)) for GGX, where Λ(w) = (√(1 + α² tan²θ) − 1) / 2 (Heitz 2014,
// "Understanding the Masking-Shadowing Function", eq. 72). Expressed without tan θ, so it stays
// finite at the horizon; every Smith term below is a ratio of these roots and the cosines, which
// removes the 1/cos θ singularities instead of cancelling them numerically.
float ggxSmithRoot(const Vec3& w, float alpha) {
  return std::sqrt(alpha * alpha * (w.x * w.x + w.y * w.y) + w.z * w.z);
}

Color GlossyMaterial::eval(const Vec3& wo, const Vec3& wi, bool) const {
  if (wo.z <= 0 || wi.z <= 0) return Color(0.0f);
  // f = R D G2 / (4 cos θo cos θi) with the height-correlated Smith G2 = 1 / (1 + Λo + Λi)
  // (Heitz 2014, eq. 99) = 2 cos θo cos θi / (root_o cos θi + root_i cos θo): the cosines cancel.
  const float alpha = std::max(roughness, kMinGgxAlpha);
  const Vec3 m = normalize(wo + wi);
  const float denominator =
      2.0f * (ggxSmithRoot(wo, alpha) * wi.z + ggxSmithRoot(wi, alpha) * wo.z);
  return reflectance * (ggxD(m, alpha) / denominator);
}

float GlossyMaterial::pdf(const Vec3& wo, const Vec3& wi, bool) const {
  if (wo.z <= 0 || wi.z <= 0) return 0.0f;
  // Visible normals mapped through the reflection Jacobian dω_m/dω_i = 1 / (4 wo·m):
  // D_wo(m) / (4 wo·m) = G1(wo) D(m) / (4 cos θo) = D(m) / (2 (cos θo + root_o)).
  const float alpha = std::max(roughness, kMinGgxAlpha);
  return ggxD(normalize(wo + wi), alpha) / (2.0f * (wo.z + ggxSmithRoot(wo, alpha)));
}

std::optional<BsdfSample> GlossyMaterial::sample(const Vec3& wo, Point2 u, float, bool) const {
  const float alpha = std::max(roughness, kMinGgxAlpha);
  const Vec3 wi = reflect(wo, sampleGgxVisibleNormal(wo, alpha, u));
  if (wi.z <= 0) return std::nullopt;
  // f cos θi / pdf = R G2 / G1(wo) = R cos θi (cos θo + root_o) / (root_o cos θi + root_i cos θo).
  // root_i ≥ cos θi bounds this by R, so it cannot blow up at grazing angles.
  const float rootO = ggxSmithRoot(wo, alpha), rootI = ggxSmithRoot(wi, alpha);
  const float g2OverG1 = wi.z * (wo.z + rootO) / (rootO * wi.z + rootI * wo.z);
  return BsdfSample{wi, reflectance * g2OverG1, pdf(wo, wi, false), false};
}

// Walter et al. 2007, "Microfacet Models for Refraction through Rough Surfaces", eq. 33:
// D = α² / (π cos⁴θ (α² + tan²θ)²) = α² / (π (α² cos²θ + sin²θ)²). The sine is taken from m.x, m.y
// rather than 1 − cos²θ, which would cancel catastrophically at the peak of a narrow lobe.
float ggxD(const Vec3& m, float alpha) {
  if (m.z <= 0) return 0.0f;
  const float a2 = alpha * alpha;
  const float d = a2 * m.z * m.z + m.x * m.x + m.y * m.y;
  return a2 / (kPi * d * d);
}

// G1 = 1 / (1 + Λ(w)) = 2 cos θ / (cos θ + root); zero for directions below the macrosurface.
float ggxSmithG1(const Vec3& w, float alpha) {
  if (w.z <= 0) return 0.0f;
  return 2.0f * w.z / (w.z + ggxSmithRoot(w, alpha));
}

// Heitz 2018, listing 1: stretch wo to the α = 1 configuration, where the visible microfacets
// project to a unit disk seen from wo; sample that projection uniformly (the lower half disk
// squashed onto the visible part of the hemisphere), lift it, and unstretch the normal.
Vec3 sampleGgxVisibleNormal(const Vec3& wo, float alpha, Point2 u) {
  const Vec3 vh = normalize(Vec3(alpha * wo.x, alpha * wo.y, wo.z));
  const float lengthSq = vh.x * vh.x + vh.y * vh.y;
  const Vec3 t1 = lengthSq > 0 ? Vec3(-vh.y, vh.x, 0.0f) / std::sqrt(lengthSq) : Vec3(1, 0, 0);
  const Vec3 t2 = cross(vh, t1);
  const float r = std::sqrt(u.x), phi = 2.0f * kPi * u.y;
  const float p1 = r * std::cos(phi);
  const float s = 0.5f * (1.0f + vh.z);
  const float p2 = (1.0f - s) * std::sqrt(std::max(0.0f, 1.0f - p1 * p1)) + s * r * std::sin(phi);
  const Vec3 nh = t1 * p1 + t2 * p2 + vh * std::sqrt(std::max(0.0f, 1.0f - p1 * p1 - p2 * p2));
  return normalize(Vec3(alpha * nh.x, alpha * nh.y, std::max(0.0f, nh.z)));
}

}  // namespace strata
