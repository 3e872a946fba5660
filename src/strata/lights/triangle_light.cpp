#include "strata/lights/triangle_light.h"

#include <algorithm>
#include <cmath>

#include "strata/core/vec3d.h"
#include "strata/sampling/warps.h"

namespace strata {

namespace {

// The angle between two unit vectors, accurate near 0 and π (pbrt-v4's AngleBetween).
double angleBetween(const Vec3d& a, const Vec3d& b) {
  if (dot(a, b) < 0) return M_PI - 2 * std::asin(std::min(1.0, length(a + b) / 2));
  return 2 * std::asin(std::min(1.0, length(b - a) / 2));
}

// Below this solid angle (sr) Spherical mode falls back to Area sampling: the spherical
// triangle's angles and arcs become differences of nearly equal numbers, while for so small a
// light the 1/d² variation Area sampling suffers from is negligible anyway. Close to 2π (the
// shading point almost on the plane, above the interior) every corner angle tends to π and Arvo's
// formula divides by sin α → 0, so that end falls back too.
constexpr double kMinSphericalSolidAngle = 1e-4;
constexpr double kMaxSphericalSolidAngle = 2 * M_PI - 1e-4;

// Arvo (1995): the direction for (u0, u1) uniform over the spherical triangle with unit corners
// a, b, c and solid angle omega. u0 picks the sub-triangle (a, b, c') of area u0·Ω, c' on arc ac;
// u1 picks the point on arc b → c' with the right density. Written as pbrt-v4's
// SampleSphericalTriangle, but with the area from Van Oosterom–Strackee rather than α+β+γ−π.
std::optional<Vec3d> sampleSphericalTriangle(const Vec3d& a, const Vec3d& b, const Vec3d& c,
                                             double omega, Point2 u) {
  const Vec3d nab = cross(a, b), nca = cross(c, a);
  if (!(dot(nab, nab) > 0) || !(dot(nca, nca) > 0)) return std::nullopt;
  const double alpha = angleBetween(normalize(nab), -normalize(nca));  // the angle at corner a
  const double cosAlpha = std::cos(alpha), sinAlpha = std::sin(alpha);

  const double apPi = M_PI + double(u.x) * omega;  // A' + π, A' the sub-triangle's area
  const double sinPhi = std::sin(apPi) * cosAlpha - std::cos(apPi) * sinAlpha;  // sin(A' + π − α)
  const double cosPhi = std::cos(apPi) * cosAlpha + std::sin(apPi) * sinAlpha;
  const double k1 = cosPhi + cosAlpha;
  const double k2 = sinPhi - sinAlpha * dot(a, b);
  const double cosBp = (k2 + (k2 * cosPhi - k1 * sinPhi) * cosAlpha) /
                       ((k2 * sinPhi + k1 * cosPhi) * sinAlpha);  // cos of arc a → c'
  if (!std::isfinite(cosBp)) return std::nullopt;
  const double cosB = std::clamp(cosBp, -1.0, 1.0);
  const Vec3d cPerp = c - dot(c, a) * a;
  if (!(dot(cPerp, cPerp) > 0)) return std::nullopt;
  const Vec3d cp = cosB * a + safeSqrt(1 - cosB * cosB) * normalize(cPerp);

  const double cosTheta = 1 - double(u.y) * (1 - dot(cp, b));
  const Vec3d cpPerp = cp - dot(cp, b) * b;
  if (!(dot(cpPerp, cpPerp) > 0)) return b;  // c' = b: the arc is a point
  const Vec3d w = cosTheta * b + safeSqrt(1 - cosTheta * cosTheta) * normalize(cpPerp);
  return normalize(w);
}

}  // namespace

TriangleLight::TriangleLight(const Vec3& p0, const Vec3& p1, const Vec3& p2,
                             const Material& material, TriangleSampling mode, uint32_t index,
                             TextureList textures, const Uvs& uvs)
    : AreaLight(material, index, textures, material.emissionTwoSided),
      p0_(p0),
      p1_(p1),
      p2_(p2),
      n_(normalize(cross(p1 - p0, p2 - p0))),
      area_(0.5f * length(cross(p1 - p0, p2 - p0))),
      uvs_(uvs),
      meanEmission_(emission()),
      mode_(mode) {
  if (!textured()) return;
  // The mean over the triangle: the centroids of the n² sub-triangles of a regular subdivision
  // (upright and inverted ones alike, each of area A/n²).
  constexpr int n = 16;
  Color sum(0.0f);
  auto at = [&](float b1, float b2) { return emission(interpolateTexCoords(uvs, b1, b2)); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; i + j < n; ++j) {
      sum += at((i + 1.0f / 3) / n, (j + 1.0f / 3) / n);
      if (i + j + 1 < n) sum += at((i + 2.0f / 3) / n, (j + 2.0f / 3) / n);
    }
  meanEmission_ = max(sum / float(n * n), emission() * 1e-4f);
}

// Whether `ref` is on an emitting side of the triangle's plane (strictly off the plane).
bool TriangleLight::inFront(const Vec3& ref) const {
  const Vec3d p0(p0_);
  const Vec3d ng = cross(Vec3d(p1_) - p0, Vec3d(p2_) - p0);
  const double side = dot(ng, Vec3d(ref) - p0);
  return twoSided() ? side != 0 : side > 0;
}

// tan(Ω/2) = |R₀·(R₁×R₂)| / (r₀r₁r₂ + (R₀·R₁) r₂ + (R₀·R₂) r₁ + (R₁·R₂) r₀),  Rᵢ = pᵢ − ref.
// The triple product is evaluated as (ref − p₀)·((p₁ − p₀)×(p₂ − p₀)), which involves no
// cancellation between large terms; atan2 keeps Ω correct past π (negative denominator).
double TriangleLight::solidAngle(const Vec3& ref) const {
  const Vec3d o(ref), p0(p0_), p1(p1_), p2(p2_);
  const Vec3d r0 = p0 - o, r1 = p1 - o, r2 = p2 - o;
  const double triple = std::fabs(dot(o - p0, cross(p1 - p0, p2 - p0)));
  const double l0 = length(r0), l1 = length(r1), l2 = length(r2);
  const double denom = l0 * l1 * l2 + dot(r0, r1) * l2 + dot(r0, r2) * l1 + dot(r1, r2) * l0;
  return 2 * std::atan2(triple, denom);
}

// The decision sampleLi and pdfLi both make in Spherical mode, as a pure function of (triangle,
// ref): the solid angle to sample uniformly, or 0 to use Area sampling. Only meaningful with ref
// in front of the triangle.
double TriangleLight::sphericalSolidAngle(const Vec3& ref) const {
  const double omega = solidAngle(ref);
  if (!std::isfinite(omega) || omega < kMinSphericalSolidAngle || omega > kMaxSphericalSolidAngle)
    return 0;
  return omega;
}

// Completes a sample at point p sampled with solid-angle density pdf.
std::optional<LightLiSample> TriangleLight::finish(const Vec3& ref, const Vec3& p,
                                                   float pdf) const {
  const Vec3 d = p - ref;
  const float distance = length(d);
  if (!(distance > 0) || !(pdf > 0) || !std::isfinite(pdf)) return std::nullopt;
  // Only reached with ref on an emitting side (sampleLi checks), so that side is seen.
  return LightLiSample{emissionAtPoint(p), d / distance, pdf, p, false};
}

std::optional<LightLiSample> TriangleLight::sampleArea(const Vec3& ref, Point2 u) const {
  const Point2 b = sampleUniformTriangle(u);
  const Vec3 p = p0_ * b.x + p1_ * b.y + p2_ * (1.0f - b.x - b.y);
  return finish(ref, p, areaToSolidAngle(ref, p, n_, area_, !twoSided()));
}

std::optional<LightLiSample> TriangleLight::sampleSpherical(const Vec3& ref, Point2 u,
                                                            double omega) const {
  const Vec3d o(ref), p0(p0_), p1(p1_), p2(p2_);
  const std::optional<Vec3d> w =
      sampleSphericalTriangle(normalize(p0 - o), normalize(p1 - o), normalize(p2 - o), omega, u);
  if (!w) return std::nullopt;
  // Where the direction meets the triangle (Möller–Trumbore), as barycentrics. They are clamped
  // into the triangle: the sampled direction lies inside the spherical triangle up to rounding.
  const Vec3d e1 = p1 - p0, e2 = p2 - p0, sv = o - p0;
  const Vec3d s1 = cross(*w, e2);
  const double divisor = dot(s1, e1);
  if (divisor == 0 || !std::isfinite(divisor)) return std::nullopt;
  double b1 = std::clamp(dot(sv, s1) / divisor, 0.0, 1.0);
  double b2 = std::clamp(dot(*w, cross(sv, e1)) / divisor, 0.0, 1.0);
  if (b1 + b2 > 1) {
    const double sum = b1 + b2;
    b1 /= sum;
    b2 /= sum;
  }
  const Vec3 p = ((1 - b1 - b2) * p0 + b1 * p1 + b2 * p2).toFloat();
  return finish(ref, p, float(1.0 / omega));
}

std::optional<LightLiSample> TriangleLight::sampleLi(const LightSampleContext& ctx,
                                                     Point2 u) const {
  if (!(area_ > 0)) return std::nullopt;
  if (!inFront(ctx.p)) return std::nullopt;  // behind or edge-on: density 0
  if (mode_ == TriangleSampling::Spherical) {
    const double omega = sphericalSolidAngle(ctx.p);
    if (omega > 0) return sampleSpherical(ctx.p, u, omega);
  }
  return sampleArea(ctx.p, u);
}

float TriangleLight::pdfLi(const LightSampleContext& ctx, const Vec3&, const Vec3& pLight) const {
  if (!(area_ > 0)) return 0;
  if (!inFront(ctx.p)) return 0;
  if (mode_ == TriangleSampling::Spherical) {
    const double omega = sphericalSolidAngle(ctx.p);
    if (omega > 0) return float(1.0 / omega);
  }
  return areaToSolidAngle(ctx.p, pLight, n_, area_, !twoSided());
}

Color TriangleLight::emissionAtPoint(const Vec3& p) const {
  if (!textured()) return emission();
  // Barycentrics of p from the sub-triangle areas (p lies on the triangle).
  const Vec3 e1 = p1_ - p0_, e2 = p2_ - p0_, d = p - p0_;
  const float whole = dot(cross(e1, e2), n_);
  const float b1 = dot(cross(d, e2), n_) / whole, b2 = dot(cross(e1, d), n_) / whole;
  return emission(interpolateTexCoords(uvs_, b1, b2));
}

}  // namespace strata
