// The light BVH's node (lights/light_bvh.h): eight children's LightBounds quantised to 16 bits,
// 256 bytes a node (pbrt-v4's CompactLightBounds idea; 512 bytes in floats), so that twice the
// tree fits a cache level (README "Many lights", issue 24, fourth round).
//
// The importance (light_bvh.cpp) must stay a bound: a child it gives 0 can light nothing. So
// every quantity is rounded outward, against the value the walk decodes (the same float
// operations), never to the nearest:
// - the centre: 16 bits per axis over the node's box (origin + q · scale, one scale for the
//   three axes); the radius, in the same units, rounded up until the sphere holds the child's
//   box about the decoded centre;
// - the cone axis w: three 16-bit components q / 2^14 (exact in float), the grid vector next to
//   w with |q| ≤ 2^14 — no normalisation in the walk; the cone widens by the angle between w and
//   q, and cos θe drops by 4 (1 − |q| / 2^14), which covers a cosine measured against a vector
//   shorter than 1 (the angle it implies errs by at most that much in cosine);
// - cos θo and cos θe: q / 2^14, rounded down (a wider cone, a wider spread); sin θo is derived
//   in the walk, so the pair stays one angle;
// - the plane cull's reach, rounded up about the decoded centre and the quantised axis; a lane's
//   cull also allows for the axis error δ = |w − q / 2^14| (0 for axis-aligned normals), stored
//   once per node as the largest over the lanes that cull: a point behind the plane by at least
//   reach + δ (distance + radius) is behind every emitter.
// The power stays a float: it scales the importance and needs no bound.
#pragma once

#include <cstdint>

#include "strata/core/vec.h"
#include "strata/lights/light_bounds.h"

namespace strata {

constexpr float kUnitQuantum = 0x1p-14f;  // cone axes and cosines: q · 2^−14, exact in float

struct alignas(64) CompactLightNode {
  static constexpr int kWidth = 8;
  // The first cache line: what the walk reads to decode and to descend.
  uint32_t child[kWidth];  // a node, or a light index where `leaves` has bit k
  float origin[3];         // a child's centre is origin + q · scale per axis
  float scale;
  float normalError = 0;  // δ, the largest |w − q / 2^14| among the lanes with a plane cull
  uint8_t leaves = 0, twoSided = 0, planeCull = 0;  // one bit per lane
  // The lanes, struct of arrays. An unused slot has power 0.
  alignas(32) float phi[kWidth];
  // Two 16-bit fields per lane in one 32-bit word, the first in the low half: the walk splits
  // eight words with one shift or mask (widening an array of eight 16-bit values costs GCC four
  // instructions). Centre and radius, reach: unsigned; axis and cosines: signed.
  uint16_t centreXY[kWidth][2], centreZRadius[kWidth][2];
  int16_t axisXY[kWidth][2], axisZCosThetaO[kWidth][2];
  uint16_t cosThetaEReach[kWidth][2];  // cos θe as the bits of an int16_t
};
static_assert(sizeof(CompactLightNode) == 256);

// Sets the node's frame (origin, scale) to hold the boxes of children[0, count).
void setNodeFrame(CompactLightNode& node, const LightBounds* children, int count);
// Writes child bounds b into lane k of a node whose frame is set; an empty b (power 0) makes the
// lane unused.
void quantiseLane(CompactLightNode& node, int k, const LightBounds& b);

// Lane k as the walk decodes it (the same float operations), for the build's checks and tests.
struct DecodedLane {
  Vec3 centre;
  float radius;
  Vec3 w;  // |w| ≤ 1
  float cosThetaO, cosThetaE, reach, phi;
  bool twoSided, planeCull;
};
DecodedLane decodeLane(const CompactLightNode& node, int k);

}  // namespace strata
