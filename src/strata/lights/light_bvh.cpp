#include "strata/lights/light_bvh.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "strata/sampling/warps.h"

namespace strata {

struct LightBvh::BinaryNode {
  LightBounds bounds;
  uint32_t first = 0, second = 0;  // interior: the children; leaf: `first` is the light
  bool leaf = false;
};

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
  if (bounded.empty()) return;
  std::vector<BinaryNode> binary;
  binary.reserve(2 * bounded.size() - 1);
  buildBinary(binary, bounded, 0, bounded.size(), 0, bounds);
  collapse(binary, 0, 0, 0);
  nodes_.shrink_to_fit();
}

namespace {

// Where to cut lights[begin, end) (sorted along the returned axis, in place): the split of 12
// centroid buckets per axis with the lowest orientation cost (light_bounds.h). Past depth 32, or
// when every centroid coincides, the median: the binary tree stays within 64 levels, so the
// four-wide one within the 32 levels of two bits that a trail holds.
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

// ---- the importance of four children at once ------------------------------------------------

// GCC's vector extensions: four floats (one per child) with the usual operators; a comparison
// gives a lane mask (−1 or 0), `mask ? a : b` selects per lane. Each lane's arithmetic is the
// scalar IEEE arithmetic, so a lane's importance does not depend on its neighbours.
using F4 = float __attribute__((vector_size(16)));
using I4 = int32_t __attribute__((vector_size(16)));

F4 load(const float (&v)[4]) {
  F4 r;
  std::memcpy(&r, v, sizeof r);
  return r;
}
F4 splat(float x) { return F4{x, x, x, x}; }
F4 maxOf(F4 a, F4 b) { return a > b ? a : b; }
F4 absOf(F4 a) { return a < 0 ? -a : a; }
// sqrtps: this file is compiled with -fno-math-errno (CMakeLists.txt), which changes no value.
F4 sqrtOf(F4 a) {
  F4 r;
  for (int i = 0; i < 4; ++i) r[i] = std::sqrt(a[i]);
  return r;
}
// √(1 − c²), the sine of an angle in [0, π] from its cosine.
F4 sinFromCos(F4 c) { return sqrtOf(maxOf(splat(0), 1 - c * c)); }
// cos(max(0, θa − θb)) from the cosines and sines of θa, θb ∈ [0, π] — no trigonometry.
F4 cosOfClampedDifference(F4 cosA, F4 sinA, F4 cosB, F4 sinB) {
  return cosA >= cosB ? splat(1) : cosA * cosB + sinA * sinB;
}

// The shading context as every level of one walk reads it.
struct Receiver {
  explicit Receiver(const LightSampleContext& ctx)
      : px(splat(ctx.p.x)),
        py(splat(ctx.p.y)),
        pz(splat(ctx.p.z)),
        nx(splat(ctx.n.x)),
        ny(splat(ctx.n.y)),
        nz(splat(ctx.n.z)),
        mx(splat(ctx.lobe.mirror.x)),
        my(splat(ctx.lobe.mirror.y)),
        mz(splat(ctx.lobe.mirror.z)),
        hasNormal(ctx.n != Vec3(0.0f)),
        hasLobe(ctx.lobe.alpha > 0) {
    const float alpha = std::max(ctx.lobe.alpha, 1e-4f);  // glossy.cpp's smallest α
    invAlpha2 = 1 / (alpha * alpha);
  }
  F4 px, py, pz, nx, ny, nz, mx, my, mz;
  bool hasNormal, hasLobe;
  float invAlpha2;
};

// light_bounds.h's importance, per child: φ · cos θx / d² · the receiver's bounded |cos θi| · the
// glossy lobe's weight, zero where the cone or the plane cull says no emitter faces p. Float
// arithmetic, five square roots for the four. Rounding can only matter where the true bound is
// within 1e-5 of "cannot light p", so the cone test keeps that much slack and such a group keeps
// a small positive importance instead of a false zero.
[[gnu::always_inline]] inline F4 importance(const LightBvh::Node& node, const Receiver& rx) {
  constexpr float kSlack = 1e-5f, kLobeFloor = 1e-2f;
  const F4 phi = load(node.phi), r = load(node.radius), reach = load(node.reach);
  I4 twoSided;
  std::memcpy(&twoSided, node.twoSided, sizeof twoSided);
  const F4 tx = rx.px - load(node.cx), ty = rx.py - load(node.cy), tz = rx.pz - load(node.cz);
  const F4 w0 = load(node.wx), w1 = load(node.wy), w2 = load(node.wz);
  // One-sided emitters that all face one way (θo = 0: a triangle, or parallel ones) light nothing
  // behind the lowest plane of their box along that normal — exact where the cone bound is loose
  // (a point on the ceiling beside a ceiling light, which the box subtends widely).
  const F4 along = tx * w0 + ty * w1 + tz * w2;
  const I4 behindPlane = (reach >= 0) & (along <= -reach - kSlack * (r + absOf(along)));
  const F4 dist2 = tx * tx + ty * ty + tz * tz, radius2 = r * r;
  const F4 invDist = dist2 > 0 ? 1 / sqrtOf(dist2) : splat(0);
  // The box's angular radius θb seen from p (all directions when p is inside its bounding sphere).
  const I4 outside = dist2 > radius2;
  const F4 sinB = outside ? r * invDist : splat(0);
  const F4 cosB = outside ? sinFromCos(sinB) : splat(-1);
  // From the lights towards p (0 where p is the centre: then p is inside the bounding sphere,
  // cos θb = −1, and every bound below is 1 whatever the direction).
  const F4 ux = tx * invDist, uy = ty * invDist, uz = tz * invDist;
  F4 cosW = w0 * ux + w1 * uy + w2 * uz;
  cosW = twoSided ? absOf(cosW) : cosW;
  const F4 sinW = sinFromCos(cosW);
  // θx = max(0, θw − θo − θb), as cosines; sin(θw − θo) by the difference formula.
  const F4 cosO = load(node.cosThetaO), sinO = load(node.sinThetaO);
  const I4 insideCone = cosW >= cosO;
  const F4 cosWo = insideCone ? splat(1) : cosW * cosO + sinW * sinO;
  const F4 sinWo = insideCone ? splat(0) : maxOf(splat(0), sinW * cosO - cosW * sinO);
  const F4 cosX = cosOfClampedDifference(cosWo, sinWo, cosB, sinB);
  const I4 beyondSpread = cosX <= load(node.cosThetaE) - kSlack;
  F4 result = phi * maxOf(cosX, splat(kSlack)) / maxOf(dist2, radius2);
  if (rx.hasNormal) {
    const F4 cosI = absOf(ux * rx.nx + uy * rx.ny + uz * rx.nz);
    result *= maxOf(cosOfClampedDifference(cosI, sinFromCos(cosI), cosB, sinB), splat(kSlack));
  }
  if (rx.hasLobe) {
    const F4 cosR = -(ux * rx.mx + uy * rx.my + uz * rx.mz);
    const F4 cosT = cosOfClampedDifference(cosR, sinFromCos(cosR), cosB, sinB);
    // D(θ/2) / D(0) = 1 / (cos²(θ/2) + sin²(θ/2) / α²)²  (ggxD in materials/glossy.cpp).
    const F4 q = 0.5f * (1 + cosT) + 0.5f * (1 - cosT) * rx.invAlpha2;
    result *= maxOf(1 / (q * q), splat(kLobeFloor));
  }
  return (phi > 0) & ~behindPlane & ~beyondSpread ? result : splat(0);
}

}  // namespace

uint32_t LightBvh::buildBinary(std::vector<BinaryNode>& binary, std::vector<uint32_t>& lights,
                               size_t begin, size_t end, int depth,
                               const std::vector<LightBounds>& bounds) {
  if (depth >= 64) throw std::length_error("light BVH deeper than 64 levels");
  const auto index = uint32_t(binary.size());
  binary.emplace_back();
  if (end - begin == 1) {
    binary[index] = {bounds[lights[begin]], lights[begin], 0, true};
    return index;
  }
  const size_t mid = chooseSplit(lights, begin, end, depth, bounds);
  const uint32_t first = buildBinary(binary, lights, begin, mid, depth + 1, bounds);
  const uint32_t second = buildBinary(binary, lights, mid, end, depth + 1, bounds);
  binary[index] = {unite(binary[first].bounds, binary[second].bounds), first, second, false};
  return index;
}

uint32_t LightBvh::collapse(const std::vector<BinaryNode>& binary, uint32_t b, uint64_t trail,
                            int depth) {
  depth_ = std::max(depth_, depth + 1);
  // The children: b's own if b is a leaf (the one-light tree), else each child, or its children.
  uint32_t slots[4], count = 0;
  if (binary[b].leaf) {
    slots[count++] = b;
  } else {
    for (uint32_t c : {binary[b].first, binary[b].second})
      if (binary[c].leaf) {
        slots[count++] = c;
      } else {
        slots[count++] = binary[c].first;
        slots[count++] = binary[c].second;
      }
  }
  const auto index = uint32_t(nodes_.size());
  nodes_.emplace_back();
  for (uint32_t k = 0; k < 4; ++k) {
    Node& node = nodes_[index];
    if (k >= count) {  // unused: power 0, importance 0
      node.cx[k] = node.cy[k] = node.cz[k] = node.radius[k] = node.wx[k] = node.wy[k] = 0;
      node.wz[k] = node.cosThetaO[k] = 1;
      node.sinThetaO[k] = node.cosThetaE[k] = node.phi[k] = 0;
      node.reach[k] = -1;
      node.twoSided[k] = 0;
      node.child[k] = 0;
      continue;
    }
    const LightBounds& l = binary[slots[k]].bounds;
    const Vec3 centre = (l.lo + l.hi) * 0.5f, half = (l.hi - l.lo) * 0.5f;
    node.cx[k] = centre.x;
    node.cy[k] = centre.y;
    node.cz[k] = centre.z;
    node.radius[k] = 0.5f * length(l.hi - l.lo);
    node.wx[k] = l.w.x;
    node.wy[k] = l.w.y;
    node.wz[k] = l.w.z;
    node.cosThetaO[k] = l.cosThetaO;
    node.sinThetaO[k] = std::sqrt(std::max(0.0f, 1 - l.cosThetaO * l.cosThetaO));
    node.cosThetaE[k] = l.cosThetaE;
    node.phi[k] = l.phi > 0 ? l.phi : 0;
    node.twoSided[k] = l.twoSided ? -1 : 0;
    node.reach[k] =
        l.oneNormal && !l.twoSided
            ? std::fabs(l.w.x) * half.x + std::fabs(l.w.y) * half.y + std::fabs(l.w.z) * half.z
            : -1;
    const uint64_t childTrail = trail | uint64_t(k) << (2 * depth);
    if (binary[slots[k]].leaf) {
      const uint32_t light = binary[slots[k]].first;
      node.child[k] = light;
      node.leaves |= 1u << k;
      trail_[light] = childTrail;
      inTree_[light] = true;
    } else {
      const uint32_t child = collapse(binary, slots[k], childTrail, depth + 1);
      nodes_[index].child[k] = child;  // nodes_ may have moved
    }
  }
  return index;
}

namespace {

// The four importances, compiled twice on x86-64: for AVX2 where the processor has it
// (three-operand instructions and blends: 166 instructions instead of 279) and for the baseline,
// chosen at load time. Both are the same IEEE single-precision operations (AVX2 does not enable
// FMA contraction), so the result — and every image — is the same on either.
#if defined(__x86_64__)
#define STRATA_AVX2_CLONE [[gnu::target_clones("avx2", "default")]]
#else
#define STRATA_AVX2_CLONE
#endif
STRATA_AVX2_CLONE void importances(const LightBvh::Node& node, const Receiver& rx,
                                   float (&out)[4]) {
  const F4 v = importance(node, rx);
  std::memcpy(out, &v, sizeof out);
}

// The probability of each of a node's four children at ctx: importance / their sum (≤ 0: no
// child can light ctx). In double, in slot order — one computation for sample() and pmf() alike.
struct ChildProbabilities {
  ChildProbabilities(const LightBvh::Node& node, const Receiver& rx) {
    importances(node, rx, imp);
    upTo[0] = imp[0];
    for (int k = 1; k < 4; ++k) upTo[k] = upTo[k - 1] + double(imp[k]);
  }
  double sum() const { return upTo[3]; }
  double of(int k) const { return double(imp[k]) / sum(); }
  float imp[4];
  double upTo[4];  // Σ imp[0..k]
};

}  // namespace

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
  const Receiver rx(ctx);
  const Node* node = &nodes_[0];
  for (;;) {
    const ChildProbabilities p(*node, rx);
    if (!(p.sum() > 0)) return std::nullopt;
    // The child whose part of [0, sum) holds x · sum: a child of importance 0 has an empty part
    // and is never chosen, but where x · sum rounds up to the sum, the count gives the last slot
    // and the last child that can light ctx is taken. x is rescaled to [0, 1) within the part.
    const double target = x * p.sum();
    int k = (target >= p.upTo[0]) + (target >= p.upTo[1]) + (target >= p.upTo[2]);
    while (!(p.imp[k] > 0)) --k;
    x = std::clamp((target - (k > 0 ? p.upTo[k - 1] : 0.0)) / double(p.imp[k]), 0.0,
                   std::nextafter(1.0, 0.0));
    pmf *= p.of(k);
    if (node->leaves >> k & 1) return SampledLight{lights_[node->child[k]], float(pmf)};
    node = &nodes_[node->child[k]];
  }
}

float LightBvh::pmf(const LightSampleContext& ctx, const Light& light) const {
  const uint32_t index = light.index();
  if (index >= lights_.size() || lights_[index] != &light) return 0;
  if (!inTree_[index]) return float((1 - treeProbability()) / double(infinite_.size()));
  double pmf = treeProbability();
  const Receiver rx(ctx);
  const Node* node = &nodes_[0];
  for (int level = 0;; ++level) {
    const int k = int(trail_[index] >> (2 * level) & 3);
    const ChildProbabilities p(*node, rx);
    if (!(p.imp[k] > 0)) return 0;  // culled: sample() never picks it here
    pmf *= p.of(k);
    if (node->leaves >> k & 1) return float(pmf);
    node = &nodes_[node->child[k]];
  }
}

size_t LightBvh::leafCount() const {
  size_t n = 0;
  for (const Node& node : nodes_) n += size_t(__builtin_popcount(node.leaves));
  return n;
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

}  // namespace strata
