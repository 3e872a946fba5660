#include "strata/lights/light_bvh.h"

#include <algorithm>
#include <stdexcept>

#include "strata/sampling/warps.h"

namespace strata {

LightBvh::LightBvh(LightList lights) : lights_(lights.begin(), lights.end()) {
  std::vector<uint32_t> bounded;
  std::vector<LightBounds> bounds(lights_.size());
  trail_.assign(lights_.size(), 0);
  inTree_.assign(lights_.size(), false);
  for (const Light* light : lights_) {
    if (const std::optional<LightBounds> b = light->bounds()) {
      bounds[light->index()] = *b;
      bounded.push_back(light->index());
    } else {
      infinite_.push_back(light);
    }
  }
  if (!bounded.empty()) {
    nodes_.reserve(2 * bounded.size() - 1);
    LightBounds all;
    build(bounded, 0, bounded.size(), 0, 0, bounds, all);
  }
}

namespace {

// Where to cut lights[begin, end) (sorted along the returned axis, in place): the split of 12
// centroid buckets per axis with the lowest orientation cost (light_bounds.h). Past depth 32, or
// when every centroid coincides, the median: the tree stays within the 64 levels a trail holds.
size_t chooseSplit(std::vector<uint32_t>& lights, size_t begin, size_t end, int depth,
                   const std::vector<LightBounds>& bounds) {
  auto centroid = [&](uint32_t l) { return (bounds[l].lo + bounds[l].hi) * 0.5f; };
  Vec3 lo(std::numeric_limits<float>::infinity()), hi(-std::numeric_limits<float>::infinity());
  for (size_t i = begin; i < end; ++i) {
    lo = min(lo, centroid(lights[i]));
    hi = max(hi, centroid(lights[i]));
  }
  const Vec3 extent = hi - lo;
  const float longest = std::max(extent.x, std::max(extent.y, extent.z));
  constexpr int kBuckets = 12;
  auto bucketOf = [&](uint32_t l, int axis) {
    return std::min(kBuckets - 1, int(kBuckets * (centroid(l)[axis] - lo[axis]) / extent[axis]));
  };
  int bestAxis = -1, bestBucket = 0;
  double bestCost = std::numeric_limits<double>::infinity();
  for (int axis = 0; depth < 32 && axis < 3; ++axis) {
    if (!(extent[axis] > 0)) continue;
    LightBounds bucket[kBuckets];
    int count[kBuckets] = {};
    for (size_t i = begin; i < end; ++i) {
      const int b = bucketOf(lights[i], axis);
      bucket[b] = unite(bucket[b], bounds[lights[i]]);
      ++count[b];
    }
    const double kr = longest / extent[axis];
    LightBounds below[kBuckets];  // below[i]: buckets 0..i
    below[0] = bucket[0];
    for (int i = 1; i < kBuckets; ++i) below[i] = unite(below[i - 1], bucket[i]);
    LightBounds above;  // buckets i+1..
    int countBelow = int(end - begin);
    for (int i = kBuckets - 2; i >= 0; --i) {
      above = unite(above, bucket[i + 1]);
      countBelow -= count[i + 1];
      if (countBelow == 0 || countBelow == int(end - begin)) continue;
      const double cost = orientationCost(below[i], kr) + orientationCost(above, kr);
      if (cost < bestCost) bestCost = cost, bestAxis = axis, bestBucket = i;
    }
  }
  if (bestAxis >= 0) {
    const auto mid =
        std::partition(lights.begin() + long(begin), lights.begin() + long(end),
                       [&](uint32_t l) { return bucketOf(l, bestAxis) <= bestBucket; });
    return size_t(mid - lights.begin());
  }
  const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
  const size_t mid = begin + (end - begin) / 2;
  std::nth_element(lights.begin() + long(begin), lights.begin() + long(mid),
                   lights.begin() + long(end), [&](uint32_t a, uint32_t b) {
                     return centroid(a)[axis] < centroid(b)[axis] ||
                            (centroid(a)[axis] == centroid(b)[axis] && a < b);
                   });
  return mid;
}

}  // namespace

uint32_t LightBvh::build(std::vector<uint32_t>& lights, size_t begin, size_t end, uint64_t trail,
                         int depth, const std::vector<LightBounds>& bounds, LightBounds& united) {
  if (depth >= 64) throw std::length_error("light BVH deeper than 64 levels");
  depth_ = std::max(depth_, depth);
  const auto index = uint32_t(nodes_.size());
  if (end - begin == 1) {
    const uint32_t light = lights[begin];
    united = bounds[light];
    nodes_.push_back({pack(united), light, true});
    trail_[light] = trail;
    inTree_[light] = true;
    return index;
  }
  const size_t mid = chooseSplit(lights, begin, end, depth, bounds);
  nodes_.push_back({});
  LightBounds firstBounds, secondBounds;
  build(lights, begin, mid, trail, depth + 1, bounds, firstBounds);
  const uint32_t second =
      build(lights, mid, end, trail | (1ull << depth), depth + 1, bounds, secondBounds);
  united = unite(firstBounds, secondBounds);
  Node& node = nodes_[index];
  node.leaf = false;
  node.secondChildOrLight = second;
  node.bounds = pack(united);
  return index;
}

size_t LightBvh::memoryBytes() const {
  return nodes_.capacity() * sizeof(Node) + lights_.capacity() * sizeof(const Light*) +
         infinite_.capacity() * sizeof(const Light*) + trail_.capacity() * sizeof(uint64_t) +
         inTree_.capacity() / 8;
}

double LightBvh::treeProbability() const {
  if (nodes_.empty()) return 0;
  return 1.0 - double(infinite_.size()) / double(infinite_.size() + 1);
}

double LightBvh::firstChildProbability(const Node& node, const LightSampleContext& ctx) const {
  const double a = importance(nodes_[&node - nodes_.data() + 1].bounds, ctx.p, ctx.n, ctx.lobe);
  const double b = importance(nodes_[node.secondChildOrLight].bounds, ctx.p, ctx.n, ctx.lobe);
  return a + b > 0 ? a / (a + b) : -1;  // −1: neither child can light ctx
}

std::optional<SampledLight> LightBvh::sample(const LightSampleContext& ctx, uint64_t u) const {
  if (lights_.empty()) return std::nullopt;
  const double pTree = treeProbability();
  double x = double(u >> 11) * 0x1p-53;  // 53 bits: rescaled at every level
  if (x >= pTree) {
    const double pEach = (1 - pTree) / double(infinite_.size());
    const auto i = std::min(size_t((x - pTree) / pEach), infinite_.size() - 1);
    return SampledLight{infinite_[i], float(pEach)};
  }
  x /= pTree;
  double pmf = pTree;
  const Node* node = &nodes_[0];
  while (!node->leaf) {
    const double p = firstChildProbability(*node, ctx);
    if (p < 0) return std::nullopt;
    if (x < p) {
      x /= p;
      pmf *= p;
      node = node + 1;
    } else {
      x = std::min((x - p) / (1 - p), std::nextafter(1.0, 0.0));
      pmf *= 1 - p;
      node = &nodes_[node->secondChildOrLight];
    }
  }
  if (nodes_.size() == 1 && !(importance(node->bounds, ctx.p, ctx.n, ctx.lobe) > 0))
    return std::nullopt;
  return SampledLight{lights_[node->secondChildOrLight], float(pmf)};
}

float LightBvh::pmf(const LightSampleContext& ctx, const Light& light) const {
  const uint32_t index = light.index();
  if (index >= lights_.size() || lights_[index] != &light) return 0;
  if (!inTree_[index]) return float((1 - treeProbability()) / double(infinite_.size()));
  double pmf = treeProbability();
  const Node* node = &nodes_[0];
  for (int level = 0; !node->leaf; ++level) {
    const double p = firstChildProbability(*node, ctx);
    if (p < 0) return 0;
    if ((trail_[index] >> level & 1) == 0) {
      pmf *= p;
      node = node + 1;
    } else {
      pmf *= 1 - p;
      node = &nodes_[node->secondChildOrLight];
    }
  }
  if (nodes_.size() == 1 && !(importance(node->bounds, ctx.p, ctx.n, ctx.lobe) > 0)) return 0;
  return float(pmf);
}

}  // namespace strata
