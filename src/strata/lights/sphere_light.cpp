#include "strata/lights/sphere_light.h"

#include <cmath>

#include "strata/core/vec3d.h"
#include "strata/sampling/warps.h"

namespace strata {

namespace {

// The cone of directions a sphere subtends at an outside point.
struct SphereCone {
  bool outside;
  double dist2;         // |center − ref|²
  double sin2ThetaMax;  // r² / d²
  double oneMinusCos;   // 1 − cos θ_max, without cancellation (see sphere_light.h)
};

SphereCone sphereCone(const Vec3& center, float radius, const Vec3& ref) {
  SphereCone c;
  const Vec3d d = Vec3d(center) - Vec3d(ref);
  c.dist2 = dot(d, d);
  const double r2 = double(radius) * double(radius);
  c.outside = c.dist2 > r2;
  c.sin2ThetaMax = c.outside ? r2 / c.dist2 : 1.0;
  c.oneMinusCos = c.sin2ThetaMax / (1 + safeSqrt(1 - c.sin2ThetaMax));
  return c;
}

// Uniform cone density; 0 where it is not finite in float, so sampleLi and pdfLi agree.
float conePdf(const SphereCone& c) {
  const float pdf = float(1.0 / (2 * M_PI * c.oneMinusCos));
  return std::isfinite(pdf) ? pdf : 0.0f;
}

}  // namespace

SphereLight::SphereLight(const Vec3& center, float radius, const Material& material, uint32_t index)
    : AreaLight(material, index),
      center_(center),
      radius_(radius),
      area_(4 * kPi * radius * radius) {}

std::optional<LightLiSample> SphereLight::sampleLi(const LightSampleContext& ctx, Point2 u) const {
  const Vec3& ref = ctx.p;
  if (!(radius_ > 0) || !(area_ > 0)) return std::nullopt;
  const SphereCone cone = sphereCone(center_, radius_, ref);
  LightLiSample s{};
  if (cone.outside) {
    s.pdf = conePdf(cone);
    if (!(s.pdf > 0)) return std::nullopt;
    // Uniform in the cone: 1 − cos θ = u0 (1 − cos θ_max), exact in double. warps.h's
    // sampleUniformCone is not used: its float cos θ near 1 cannot resolve small cones.
    const double oneMinusCosTheta = double(u.x) * cone.oneMinusCos;
    const double cosTheta = 1 - oneMinusCosTheta;
    const double sin2Theta = oneMinusCosTheta * (2 - oneMinusCosTheta);
    const double sinThetaMax = std::sqrt(cone.sin2ThetaMax);
    // The angle α at the centre between the direction to ref and the sampled point, from the
    // angles rather than a ray–sphere intersection (which loses the point for distant spheres).
    const double cosAlpha =
        sin2Theta / sinThetaMax + cosTheta * safeSqrt(1 - sin2Theta / cone.sin2ThetaMax);
    const double sinAlpha = safeSqrt(1 - cosAlpha * cosAlpha);
    const double phi = 2 * M_PI * double(u.y);
    const Vec3d axis = (1.0 / std::sqrt(cone.dist2)) * (Vec3d(center_) - Vec3d(ref));
    Vec3d bs, bt;
    orthonormalBasis(axis, bs, bt);
    const Vec3d n =
        -(sinAlpha * std::cos(phi) * bs + sinAlpha * std::sin(phi) * bt + cosAlpha * axis);
    s.pLight = (Vec3d(center_) + double(radius_) * n).toFloat();
    s.L = emission();  // from outside one always sees the emitting outside
  } else {
    s.pLight = center_ + radius_ * sampleUniformSphere(u);
    s.pdf = areaToSolidAngle(ref, s.pLight, normalize(s.pLight - center_), area_, false);
    s.L = Color(0.0f);
  }
  const Vec3 d = s.pLight - ref;
  const float distance = length(d);
  if (!(distance > 0) || !(s.pdf > 0) || !std::isfinite(s.pdf)) return std::nullopt;
  s.wi = d / distance;
  return s;
}

float SphereLight::pdfLi(const LightSampleContext& ctx, const Vec3&, const Vec3& pLight) const {
  if (!(radius_ > 0) || !(area_ > 0)) return 0;
  const SphereCone cone = sphereCone(center_, radius_, ctx.p);
  if (cone.outside) return conePdf(cone);
  return areaToSolidAngle(ctx.p, pLight, normalize(pLight - center_), area_, false);
}

}  // namespace strata
