// `bvh` — a light BVH (Conty Estevez & Kulla 2018; pbrt-v4's BVHLightSampler): the bounded lights
// in a binary tree of LightBounds (lights/light_bounds.h), split where the surface area
// orientation heuristic is lowest (12 centroid buckets per axis), one light per leaf. A pick walks
// down from the root, at each node choosing a child with probability proportional to its importance
// at the shading point, so the probability of a light depends on where it is lit from — the
// many-lights problem the light array cannot see (lecture slide 60). Infinite lights sit beside the
// tree: each is picked with probability 1/(infinite lights + 1), the tree with the rest.
//
// pmf(ctx, light) replays the walk along the light's stored branch trail (one bit per level), with
// the same arithmetic in the same order as sample(), so the probability MIS uses is bit for bit
// the probability of the pick. A node's bound is looser than its children's, so a walk can reach
// a node whose children both have importance 0 — no light below can contribute — and then the
// pick fails (nullopt; those lights have pmf 0): the pmfs sum to 1 − P(no pick). Unbiased (only
// lights that cannot contribute are never picked); the lost fraction is wasted shadow-ray budget,
// measured in light_bvh_test.cpp. O(depth) per pick and per pmf; memory: one node per light and per
// split (2N − 1 nodes of 56 bytes) plus an 8-byte trail and a light pointer per light.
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

  size_t nodeCount() const { return nodes_.size(); }
  int depth() const { return depth_; }
  size_t memoryBytes() const;  // the tree, the trails and the light table

 private:
  struct Node {
    PackedLightBounds bounds;
    uint32_t secondChildOrLight;  // interior: the second child (the first follows it); leaf: light
    bool leaf;
  };
  // Appends the subtree of lights[begin, end) and returns its node; `united` gets its bounds.
  uint32_t build(std::vector<uint32_t>& lights, size_t begin, size_t end, uint64_t trail, int depth,
                 const std::vector<LightBounds>& bounds, LightBounds& united);
  // The probability of the tree (vs the infinite lights) and of the first child at `node`.
  double treeProbability() const;
  double firstChildProbability(const Node& node, const LightSampleContext& ctx) const;

  std::vector<const Light*> lights_;  // by Light::index()
  std::vector<const Light*> infinite_;
  std::vector<Node> nodes_;
  std::vector<uint64_t> trail_;  // per light index: its branch bits, root first (bit k = level k)
  std::vector<bool> inTree_;     // per light index
  int depth_ = 0;
};

}  // namespace strata
