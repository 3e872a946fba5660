// What a light BVH knows of a light or a group of lights (Conty Estevez & Kulla 2018, "Importance
// Sampling of Many Lights with Adaptive Tree Splitting", as pbrt-v4 uses it): a box around the
// emitters, the cone of their normals (axis w, half-angle θo) widened by the spread of each
// emitter's emission (θe; π/2 for a Lambertian surface), and their total power φ (luminance).
//
// The importance (light_bvh.cpp, eight children at a time) is the BVH's guess of the group's
// contribution at shading point p with normal n: φ · cos θx / d², where θx is the smallest angle
// the emitters' normals can make with the direction to p — the angle to p, less θo, less the
// angle θb the box subtends from p — and zero when even that is beyond θe: then no emitter in the
// box faces p. A bound, never an estimate that could miss: a group that can light p always gets
// importance > 0, so picking by importance is unbiased. The receiver's cos θi is bounded the
// same way, and a group wholly behind the receiver's plane is culled where its BSDF reflects only
// (LightSampleContext::reflectsOnly; as Cycles' light tree does without transmission); elsewhere
// |cos θi| (light from below still reaches a refractive surface). Lights facing one way are
// also culled exactly behind their plane.
//
// At a glossy surface the BSDF matters more than distance: on veach-mis the big far fill light
// outweighs the plates' own lights by φ/d², yet a sharp plate reflects only what lies near its
// mirror direction. So where the shading point has a GGX lobe (GlossyLobe), the importance is
// also weighed by the lobe at the smallest angle θ between the mirror direction and the box: D at
// a microfacet normal θ/2 off the normal, relative to D's peak (exact at normal incidence; the
// exact half vector of the closest direction measured worse, study_lights). A guess, not a bound,
// so it is floored at 1e-2 (a sweep on veach-mis: docs/lights-study.md): a light the guess
// undervalues keeps a fair chance, and every light keeps a positive one. strata's extension
// (pbrt-v4's BVH has no BSDF term); light_bvh_test.cpp and the consistency suite check it stays
// unbiased, study_lights measures what it buys.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "strata/core/vec.h"

namespace strata {

// A receiver's glossy lobe: the mirror image of the direction towards the viewer about the
// shading normal (world, unit) and GGX α; α = 0 for none.
struct GlossyLobe {
  Vec3 mirror;
  float alpha = 0;
};

struct LightBounds {
  Vec3 lo{std::numeric_limits<float>::infinity()}, hi{-std::numeric_limits<float>::infinity()};
  Vec3 w{0, 0, 1};      // normal cone axis
  float cosThetaO = 1;  // normal cone half-angle (−1: every direction)
  float cosThetaE = 0;  // emission spread beyond the normals (0: a Lambertian emitter, θe = π/2)
  float phi = 0;        // power, luminance
  bool twoSided = false;  // emits from both sides of its normals
  // How far any emitter's unit normal n can be from w, |n − w| at most: 0 for a triangle; a group
  // adds the distance between its halves' axes, so parallel emitters whose normals rounding left
  // an ulp apart stay within ~1e-7 per level. Up to kPlaneTilt the plane cull holds, with that
  // much more margin per unit of distance (light_bvh.cpp). A cone is not enough: cos θo rounds to
  // 1 below ~2.4e-4 rad, and a receiver just above a tilted neighbour's plane would be culled.
  float normalTilt = std::numeric_limits<float>::infinity();
};
inline constexpr float kPlaneTilt = 1e-4f;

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
  if (to >= M_PI) {
    cosTheta = -1;
    return;
  }
  const Vec3 axis = cross(w, w2);
  if (!(length(axis) > 1e-12f)) {
    // Parallel or opposite to float precision, with no axis to turn about: two normals of
    // parallel emitters that rounding left an ulp apart (dot 1 − 2⁻²⁴, so θd ≈ 3e-4) have a
    // cross product of exactly 0. Parallel, the wider cone widened by θd holds both; opposite,
    // only the whole sphere is certain.
    cosTheta = dot(w, w2) > 0 ? float(std::cos(std::max(ta, tb) + td)) : -1;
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
  // unionCone turns w by at most the angle between a.w and b.w, towards b.w.
  u.normalTilt = std::max(a.normalTilt, b.normalTilt) + length(a.w - b.w);
  return u;
}

// The surface area orientation heuristic's cost of a group (Conty Estevez & Kulla 2018, eq. 1):
// power × the solid-angle measure of its emission, M_Ω = 2π(1 − cos θo) + π/2 · (2θw sin θo −
// cos(θo − 2θw) − 2θo sin θo + cos θo) with θw = min(θo + θe, π), × the box's surface area × the
// regularisation Kr = (longest extent of the parent) / (its extent along the split axis), which
// keeps thin slabs from being cut across.
inline double orientationCost(const LightBounds& b, double kr) {
  const double cosO = std::clamp(double(b.cosThetaO), -1.0, 1.0);
  const double thetaO = std::acos(cosO),
               thetaE = std::acos(std::clamp(double(b.cosThetaE), -1.0, 1.0));
  const double thetaW = std::min(thetaO + thetaE, M_PI), sinO = std::sqrt(1 - cosO * cosO);
  const double mOmega =
      2 * M_PI * (1 - cosO) +
      M_PI / 2 * (2 * thetaW * sinO - std::cos(thetaO - 2 * thetaW) - 2 * thetaO * sinO + cosO);
  const Vec3 d = b.hi - b.lo;
  const double area = 2.0 * (double(d.x) * d.y + double(d.y) * d.z + double(d.z) * d.x);
  return double(b.phi) * mOmega * area * kr;
}

}  // namespace strata
