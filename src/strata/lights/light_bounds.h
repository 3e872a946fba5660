// What a light BVH knows of a light or a group of lights (Conty Estevez & Kulla 2018, "Importance
// Sampling of Many Lights with Adaptive Tree Splitting", as pbrt-v4 uses it): a box around the
// emitters, the cone of their normals (axis w, half-angle θo) widened by the spread of each
// emitter's emission (θe; π/2 for a Lambertian surface), and their total power φ (luminance).
//
// importance(p, n) is the BVH's guess of the group's contribution at shading point p with normal
// n: φ · cos θx / d², where θx is the smallest angle the emitters' normals can make with the
// direction to p — the angle to p, less θo, less the angle θb the box subtends from p — and
// zero when even that is beyond θe: then no emitter in the box faces p. A bound, never an
// estimate that could miss: a group that can light p always gets importance > 0, so picking by
// importance is unbiased. The receiver's |cos θi| is bounded the same way (|·|: light from
// below still reaches a refractive surface). Lights facing one way are also culled exactly
// behind their plane.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "strata/core/vec.h"

namespace strata {

struct LightBounds {
  Vec3 lo{std::numeric_limits<float>::infinity()}, hi{-std::numeric_limits<float>::infinity()};
  Vec3 w{0, 0, 1};      // normal cone axis
  float cosThetaO = 1;  // normal cone half-angle (−1: every direction)
  float cosThetaE = 0;  // emission spread beyond the normals (0: a Lambertian emitter, θe = π/2)
  float phi = 0;        // power, luminance
  bool twoSided = false;  // emits from both sides of its normals
};

// The smallest cone holding both cones (pbrt-v4's DirectionCone::Union, written for θ = acos).
inline void unionCone(Vec3& w, float& cosTheta, const Vec3& w2, float cosTheta2) {
  const double ta = std::acos(std::clamp(double(cosTheta), -1.0, 1.0));
  const double tb = std::acos(std::clamp(double(cosTheta2), -1.0, 1.0));
  const double td = std::acos(std::clamp(double(dot(w, w2)), -1.0, 1.0));
  if (std::min(td + tb, M_PI) <= ta) return;
  if (std::min(td + ta, M_PI) <= tb) {
    w = w2;
    cosTheta = cosTheta2;
    return;
  }
  const double to = 0.5 * (ta + td + tb);
  const Vec3 axis = cross(w, w2);
  if (to >= M_PI || !(length(axis) > 1e-12f)) {
    cosTheta = -1;
    return;
  }
  // Rotate w towards w2 by θo − θa (Rodrigues, about the unit axis).
  const Vec3 k = normalize(axis);
  const double r = to - ta;
  const Vec3 rotated = w * float(std::cos(r)) + cross(k, w) * float(std::sin(r)) +
                       k * (dot(k, w) * float(1 - std::cos(r)));
  w = normalize(rotated);
  cosTheta = float(std::cos(to));
}

inline LightBounds unite(const LightBounds& a, const LightBounds& b) {
  if (a.phi == 0 && !(a.lo.x <= a.hi.x)) return b;
  if (b.phi == 0 && !(b.lo.x <= b.hi.x)) return a;
  LightBounds u = a;
  u.lo = min(a.lo, b.lo);
  u.hi = max(a.hi, b.hi);
  unionCone(u.w, u.cosThetaO, b.w, b.cosThetaO);
  u.cosThetaE = std::min(a.cosThetaE, b.cosThetaE);
  u.phi = a.phi + b.phi;
  u.twoSided = a.twoSided || b.twoSided;
  return u;
}

// cos(max(0, θa − θb)) from the cosines and sines of θa, θb ∈ [0, π].
inline double cosOfClampedDifference(double cosA, double sinA, double cosB, double sinB) {
  if (cosA >= cosB) return 1;  // θa ≤ θb
  return cosA * cosB + sinA * sinB;
}

inline double importance(const LightBounds& b, const Vec3& p, const Vec3& n) {
  if (!(b.phi > 0)) return 0;
  const Vec3 centre = (b.lo + b.hi) * 0.5f;
  const Vec3 toP = p - centre;
  // One-sided emitters that all face one way (θo = 0: a triangle, or parallel ones) light nothing
  // behind the lowest plane of their box along that normal — exact where the cone bound is loose
  // (a point on the ceiling beside a ceiling light, which the box subtends widely).
  if (b.cosThetaO >= 1 && !b.twoSided) {
    const Vec3 half = (b.hi - b.lo) * 0.5f;
    const float reach =
        std::fabs(b.w.x) * half.x + std::fabs(b.w.y) * half.y + std::fabs(b.w.z) * half.z;
    if (dot(toP, b.w) <= -reach) return 0;
  }
  const double radius = 0.5 * double(length(b.hi - b.lo));
  const double d2 = std::max(double(dot(toP, toP)), radius * radius);
  const double d = std::sqrt(double(dot(toP, toP)));
  // The box's angular radius seen from p (all directions when p is inside its bounding sphere).
  double cosB = -1, sinB = 0;
  if (d > radius) {
    sinB = radius / d;
    cosB = std::sqrt(std::max(0.0, 1 - sinB * sinB));
  }
  const Vec3 wi = d > 0 ? toP / float(d) : Vec3(0, 0, 1);  // from the lights towards p
  double cosW = dot(b.w, wi);
  if (b.twoSided) cosW = std::fabs(cosW);
  const double sinW = std::sqrt(std::max(0.0, 1 - cosW * cosW));
  const double cosO = b.cosThetaO, sinO = std::sqrt(std::max(0.0, 1 - cosO * cosO));
  // θx = max(0, θw − θo − θb), as cosines.
  const double cosWo = cosOfClampedDifference(cosW, sinW, cosO, sinO);
  const double sinWo = std::sqrt(std::max(0.0, 1 - cosWo * cosWo));
  const double cosX = cosOfClampedDifference(cosWo, sinWo, cosB, sinB);
  if (cosX <= b.cosThetaE) return 0;
  double result = b.phi * cosX / d2;
  if (n != Vec3(0.0f)) {
    const double cosI = std::fabs(dot(wi, n)), sinI = std::sqrt(std::max(0.0, 1 - cosI * cosI));
    result *= cosOfClampedDifference(cosI, sinI, cosB, sinB);
  }
  return result;
}

}  // namespace strata
