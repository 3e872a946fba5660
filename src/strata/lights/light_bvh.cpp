#include "strata/lights/light_bvh.h"

#include <algorithm>
#include <stdexcept>

#include "strata/sampling/warps.h"

namespace strata {

LightBvh::LightBvh(LightList lights) : lights_(lights.begin(), lights.end()) {
  std::vector<uint32_t> bounded;
  lightBounds_.resize(lights_.size());
  trail_.assign(lights_.size(), 0);
  inTree_.assign(lights_.size(), false);
  for (const Light* light : lights_) {
    if (const std::optional<LightBounds> b = light->bounds()) {
      lightBounds_[light->index()] = *b;
      bounded.push_back(light->index());
    } else {
      infinite_.push_back(light);
    }
  }
  if (!bounded.empty()) {
    nodes_.reserve(2 * bounded.size() - 1);
    build(bounded, 0, bounded.size(), 0, 0);
  }
}

uint32_t LightBvh::build(std::vector<uint32_t>& lights, size_t begin, size_t end, uint64_t trail,
                         int depth) {
  if (depth >= 64) throw std::length_error("light BVH deeper than 64 levels");
  depth_ = std::max(depth_, depth);
  const auto index = uint32_t(nodes_.size());
  if (end - begin == 1) {
    const uint32_t light = lights[begin];
    nodes_.push_back({lightBounds_[light], light, true});
    trail_[light] = trail;
    inTree_[light] = true;
    return index;
  }
  Vec3 lo(std::numeric_limits<float>::infinity()), hi(-std::numeric_limits<float>::infinity());
  auto centroid = [&](uint32_t l) { return (lightBounds_[l].lo + lightBounds_[l].hi) * 0.5f; };
  for (size_t i = begin; i < end; ++i) {
    lo = min(lo, centroid(lights[i]));
    hi = max(hi, centroid(lights[i]));
  }
  const Vec3 extent = hi - lo;
  const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
  const size_t mid = begin + (end - begin) / 2;
  std::nth_element(lights.begin() + long(begin), lights.begin() + long(mid),
                   lights.begin() + long(end), [&](uint32_t a, uint32_t b) {
                     return centroid(a)[axis] < centroid(b)[axis] ||
                            (centroid(a)[axis] == centroid(b)[axis] && a < b);
                   });
  nodes_.push_back({});
  build(lights, begin, mid, trail, depth + 1);
  const uint32_t second = build(lights, mid, end, trail | (1ull << depth), depth + 1);
  Node& node = nodes_[index];
  node.leaf = false;
  node.secondChildOrLight = second;
  node.bounds = unite(nodes_[index + 1].bounds, nodes_[second].bounds);
  return index;
}

double LightBvh::treeProbability() const {
  if (nodes_.empty()) return 0;
  return 1.0 - double(infinite_.size()) / double(infinite_.size() + 1);
}

double LightBvh::firstChildProbability(const Node& node, const LightSampleContext& ctx) const {
  const double a = importance(nodes_[&node - nodes_.data() + 1].bounds, ctx.p, ctx.n);
  const double b = importance(nodes_[node.secondChildOrLight].bounds, ctx.p, ctx.n);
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
  if (nodes_.size() == 1 && !(importance(node->bounds, ctx.p, ctx.n) > 0)) return std::nullopt;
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
  if (nodes_.size() == 1 && !(importance(node->bounds, ctx.p, ctx.n) > 0)) return 0;
  return float(pmf);
}

}  // namespace strata
