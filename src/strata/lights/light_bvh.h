// `bvh` — a light BVH (Conty Estevez & Kulla 2018; pbrt-v4's BVHLightSampler): the bounded lights
// in a tree of LightBounds (lights/light_bounds.h), split where the surface area orientation
// heuristic is lowest (12 centroid buckets per axis), one light per leaf. A pick walks down from
// the root, at each node choosing a child with probability proportional to its importance at the
// shading point, so the probability of a light depends on where it is lit from — the many-lights
// problem the light array cannot see (lecture slide 60). Infinite lights sit beside the tree: each
// is picked with probability 1/(infinite lights + 1), the tree with the rest.
//
// The tree is built binary and then collapsed to four children per node (each node's children are
// its binary grandchildren, or a child that is a leaf): half the levels, and one node holds its
// children's bounds side by side (struct of arrays, 240 bytes), so that a level is one contiguous
// read and the four importances are one pass of 4-wide float arithmetic (GCC vector extensions;
// light_bvh.cpp). At 16k lights that is 2.75× fewer instructions per pick than the binary walk and
// 1.6× less time (README "Many lights", issue 24).
//
// pmf(ctx, light) replays the walk along the light's stored trail (two bits per level: which
// child), with the same arithmetic in the same order as sample(), so the probability MIS uses is
// bit for bit the probability of the pick. A node's bound is looser than its children's, so a walk
// can reach a node whose children all have importance 0 — no light below can contribute — and
// then the pick fails (nullopt; those lights have pmf 0): the pmfs sum to 1 − P(no pick).
// Unbiased (only lights that cannot contribute are never picked); the lost fraction is wasted
// shadow-ray budget, measured in light_bvh_test.cpp. O(depth) per pick and per pmf.
#pragma once

#include <cstdint>
#include <vector>

#include "strata/lights/light_sampler.h"

namespace strata {

class LightBvh : public LightSampler {
 public:
  explicit LightBvh(LightList lights);
  std::optional<SampledLight> sample(const LightSampleContext& ctx, uint64_t u) const override;
  float pmf(const LightSampleContext& ctx, const Light& light) const override;

  size_t nodeCount() const { return nodes_.size(); }  // four-wide nodes
  size_t leafCount() const;                           // lights in the tree, one per leaf
  int depth() const { return depth_; }                // levels of four-wide nodes
  size_t memoryBytes() const;                         // the tree, the trails and the light table

  // Four children's bounds as the traversal reads them, struct of arrays: each box as its centre
  // and bounding sphere, the normal cone with its sine beside its cosine, the emission spread, the
  // power, and the reach of the box along w for the exact plane cull (negative: no cull — two-sided
  // emitters or normals that are not all parallel). An unused slot has power 0.
  struct Node {
    alignas(16) float cx[4], cy[4], cz[4], radius[4], wx[4], wy[4], wz[4];
    alignas(16) float cosThetaO[4], sinThetaO[4], cosThetaE[4], phi[4], reach[4];
    alignas(16) int32_t twoSided[4];  // −1 where the child emits from both sides of its normals
    uint32_t child[4];                // a node, or a light index where `leaves` has bit k
    uint32_t leaves = 0;
  };

  struct BinaryNode;
  // Appends the binary subtree of lights[begin, end) and returns its node.
  static uint32_t buildBinary(std::vector<BinaryNode>& binary, std::vector<uint32_t>& lights,
                              size_t begin, size_t end, int depth,
                              const std::vector<LightBounds>& bounds);
  // Appends the four-wide node whose children are binary node b's children — or, where one is
  // interior, its two children — and returns its index.
  uint32_t collapse(const std::vector<BinaryNode>& binary, uint32_t b, uint64_t trail, int depth);

  // The probability of the tree (vs the infinite lights).
  double treeProbability() const;

  std::vector<const Light*> lights_;  // by Light::index()
  std::vector<const Light*> infinite_;
  std::vector<Node> nodes_;
  std::vector<uint64_t> trail_;  // per light index: its child slots, root first (bits 2k, 2k + 1)
  std::vector<bool> inTree_;     // per light index
  int depth_ = 0;
};

}  // namespace strata
