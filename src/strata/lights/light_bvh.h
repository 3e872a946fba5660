// `bvh` — a light BVH (Conty Estevez & Kulla 2018; pbrt-v4's BVHLightSampler): the bounded lights
// in a tree of LightBounds (lights/light_bounds.h), each light's power times Light::visibility()
// (render/light_visibility.h), split where the surface area orientation heuristic is lowest (12
// centroid buckets per axis), one light per leaf. A pick walks down from
// the root, at each node choosing a child with probability proportional to its importance at the
// shading point, so the probability of a light depends on where it is lit from — the many-lights
// problem the light array cannot see (lecture slide 60). Infinite lights sit beside the tree: each
// is picked with probability 1/(infinite lights + 1), the tree with the rest.
//
// The tree is built binary and then collapsed to eight children per node: a node starts with its
// binary node's two children and repeatedly opens the interior child with the most lights below
// it until it holds eight (or only leaves) — the wide-BVH collapse that keeps the levels few where
// the SAOH tree is lopsided. One node holds its children's bounds side by side (struct of arrays),
// so that a level is one contiguous read and the eight importances one pass of 8-wide float
// arithmetic (GCC vector extensions: one AVX2 instruction per operation, two SSE ones without;
// light_bvh.cpp), and the whole walk, not only the importances, is compiled for AVX2 and for
// baseline x86-64 (README "Many lights", issue 24).
//
// pmf(ctx, light) replays the walk along the light's stored trail (its child slot at every
// level), with the same arithmetic in the same order as sample(), so the probability MIS uses is
// bit for bit the probability of the pick. A node's bound is looser than its children's, so a walk
// can reach a node whose children all have importance 0 — no light below can contribute — and
// then the pick fails (nullopt; those lights have pmf 0): the pmfs sum to 1 − P(no pick).
// Unbiased (only lights that cannot contribute are never picked); the lost fraction is wasted
// shadow-ray budget, measured in light_bvh_test.cpp. O(depth) per pick and per pmf.
//
// A far group is not walked: seen from afar, a group's lights differ mainly by their power (the
// premise of Conty Estevez & Kulla's adaptive splitting, which goes further down only where a
// group is large for its distance). Where a chosen child's bounding sphere has a radius below
// kFarRatio times its distance to p, and the receiver has no glossy lobe (which can tell a far
// group's lights apart), its light is drawn in proportion to power among the lights below it.
// That is one draw from the child's alias table (sampling/alias_table.h; a table per interior
// child, O(lights × depth) in all), whose bins carry each outcome's light and share: one cache
// line per draw; pmf() computes the same float share from the light's power and the group's. A
// walk ends about where the groups start to look small. pmf() stops at the same level of the
// trail, by the same test on the same floats. kFarRatio = 0.3: README "Many lights" (issue 24,
// sixth round: the largest of a sweep that raised the relMSE on none of the rooms).
//
// The far draw's number y is not the walk's rescaled x but the same 64 bits hashed
// (counterBits(u, 1), a bijection: uniform). So a far child's bin is known before the level's
// choice, and the walk fetches the bins of every far child while it works the choice out (the
// draw's cache miss was a fifth of a pick in a 16k render; issue 24, tenth round). y is
// independent of x up to the hash's pseudo-random deviations: a light's probability differs from
// its pmf by about (2⁶⁴ · pmf)^(−1/2) relative — 10⁻⁸ for a light picked once in a thousand,
// 10⁻⁵ for one picked once in 10⁹ — far below any Monte Carlo error.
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

  static constexpr int kWidth = 8;          // children per node
  static constexpr float kFarRatio = 0.3f;  // bounding radius / distance below which: by power
  size_t nodeCount() const { return nodes_.size(); }  // eight-wide nodes
  size_t leafCount() const;                           // lights in the tree, one per leaf
  int depth() const { return depth_; }                // levels of eight-wide nodes
  size_t memoryBytes() const;                         // the tree, the trails and the light table

  // Eight children's bounds as the traversal reads them, struct of arrays: each box as its centre
  // and bounding sphere, the normal cone with its sine beside its cosine, the emission spread, the
  // power, and the reach of the box along w for the plane cull (negative: no cull — two-sided
  // emitters or normals that are not all parallel, LightBounds::normalTilt). An unused slot has
  // power 0.
  // The child indices and the leaf bits share the node's first cache line.
  struct Node {
    alignas(64) uint32_t child[kWidth];  // a node, or a light index where `leaves` has bit k
    uint32_t leaves = 0;
    alignas(32) float cx[kWidth], cy[kWidth], cz[kWidth], radius[kWidth];
    float wx[kWidth], wy[kWidth], wz[kWidth];
    float cosThetaO[kWidth], sinThetaO[kWidth], cosThetaE[kWidth], phi[kWidth], reach[kWidth];
    int32_t twoSided[kWidth];  // −1 where the child emits from both sides of its normals
  };

  struct BinaryNode;
  struct Tables;
  Tables tables() const;
  // Appends the binary subtree of lights[begin, end) and returns its node.
  static uint32_t buildBinary(std::vector<BinaryNode>& binary, std::vector<uint32_t>& lights,
                              size_t begin, size_t end, int depth,
                              const std::vector<LightBounds>& bounds);
  // Appends the eight-wide node that binary node b opens into (above) and returns its index;
  // `trail` is b's path of child slots from the root.
  uint32_t collapse(const std::vector<BinaryNode>& binary, uint32_t b, std::vector<uint8_t>& trail,
                    std::vector<std::vector<uint8_t>>& trails);

  // The probability of the tree (vs the infinite lights): 1 − i / (i + 1), 0 without a tree.
  double treeProbability_ = 0;

  // Per light index, and one past the last: the light, its power as the tree weighs it, and
  // where its trail of child slots starts — root first, in trailSlots_[trailStart, the next
  // record's) (empty: not in the tree). One record, so pmf() reads one line for all three.
  struct LightRecord {
    const Light* light;
    uint32_t trailStart;
    float power;
  };
  std::vector<LightRecord> records_;
  std::vector<const Light*> infinite_;
  std::vector<Node> nodes_;
  std::vector<uint8_t> trailSlots_;
  // Per node and slot (node · kWidth + slot): the child's lights, positions [first, first +
  // count) of the build's order (where every child's lights are a range), their total power
  // (float, summed in double), and an interior child's alias table of their powers at
  // farBins_[bins] (sampling/alias_table.h): each bin's threshold, and for its own outcome [0]
  // and its alias [1] the light and its share of the range's power — 32 bytes, two bins to a
  // cache line. A share is float(φ / range power), computed by one function for the bins and
  // for pmf().
  struct Range {
    uint32_t first, count, bins;
    float power;
  };
  struct FarBin {
    uint32_t threshold;
    float share[2];
    const Light* light[2];
  };
  std::vector<Range> ranges_;
  std::vector<FarBin> farBins_;
  int depth_ = 0;
};

}  // namespace strata
