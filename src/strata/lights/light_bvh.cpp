#include "strata/lights/light_bvh.h"

#include <algorithm>
#include <cstring>
#include <span>
#include <stdexcept>

#include "strata/core/hash.h"
#include "strata/sampling/alias_table.h"
#include "strata/sampling/warps.h"

namespace strata {

struct LightBvh::BinaryNode {
  LightBounds bounds;
  uint32_t first = 0, second = 0;  // interior: the children; leaf: `first` is the light
  bool leaf = false;
  uint32_t lightsBelow = 1;
  uint32_t begin = 0;  // its lights are positions [begin, begin + lightsBelow) of the order
};

// What a walk reads besides the nodes (light_bvh.h).
struct LightBvh::Tables {
  const Node* nodes;
  const Range* ranges;
  const FarBin* bins;
  const LightRecord* records;
};

LightBvh::Tables LightBvh::tables() const {
  return {nodes_.data(), ranges_.data(), farBins_.data(), records_.data()};
}

namespace {

// The share of a far child's power that is a light's, as its bins hold it and pmf() replays it.
[[gnu::always_inline]] inline float powerShare(float power, const LightBvh::Range& range) {
  return range.power > 0 ? float(double(power) / double(range.power)) : 0.0f;
}

}  // namespace

LightBvh::LightBvh(LightList lights) {
  std::vector<uint32_t> bounded;
  std::vector<LightBounds> bounds(lights.size());
  records_.assign(lights.size() + 1, {nullptr, 0, 0.0f});
  for (const Light* light : lights) {
    LightRecord& record = records_[light->index()];
    record.light = light;
    if (const std::optional<LightBounds> b = light->bounds()) {
      bounds[light->index()] = *b;
      bounds[light->index()].phi *= light->visibility();
      const float phi = bounds[light->index()].phi;
      record.power = phi > 0 ? phi : 0.0f;  // as the nodes hold it
      bounded.push_back(light->index());
    } else {
      infinite_.push_back(light);
    }
  }
  std::vector<std::vector<uint8_t>> trails(lights.size());
  if (!bounded.empty()) {
    std::vector<BinaryNode> binary;
    binary.reserve(2 * bounded.size() - 1);
    buildBinary(binary, bounded, 0, bounded.size(), 0, bounds);
    std::vector<uint8_t> trail;
    collapse(binary, 0, trail, trails);
    nodes_.shrink_to_fit();
    // Every child's lights are a range of the build's order: its total power, and an interior
    // child's (more than one light: it can be far) alias table of its lights' powers.
    const std::vector<uint32_t>& order = bounded;
    std::vector<double> power(order.size());
    for (size_t i = 0; i < order.size(); ++i) power[i] = records_[order[i]].power;
    std::vector<AliasBin> bins;
    for (Range& range : ranges_) {
      const std::span<const double> weights = std::span(power).subspan(range.first, range.count);
      double sum = 0;
      for (double w : weights) sum += w;
      range.power = float(sum);
      if (range.count < 2) continue;
      range.bins = uint32_t(farBins_.size());
      bins.clear();
      appendAliasTable(weights, bins);
      for (uint32_t i = 0; i < bins.size(); ++i) {
        const LightRecord &own = records_[order[range.first + i]],
                          &alias = records_[order[range.first + bins[i].alias]];
        farBins_.push_back({bins[i].threshold,
                            {powerShare(own.power, range), powerShare(alias.power, range)},
                            {own.light, alias.light}});
      }
    }
    farBins_.shrink_to_fit();
  }
  for (size_t i = 0; i < trails.size(); ++i) {
    records_[i].trailStart = uint32_t(trailSlots_.size());
    trailSlots_.insert(trailSlots_.end(), trails[i].begin(), trails[i].end());
  }
  records_.back().trailStart = uint32_t(trailSlots_.size());
  if (!nodes_.empty())
    treeProbability_ = 1.0 - double(infinite_.size()) / double(infinite_.size() + 1);
}

namespace {

// Where to cut lights[begin, end) (sorted along the returned axis, in place): the split of 12
// centroid buckets per axis with the lowest orientation cost (light_bounds.h). Past depth 32, or
// when every centroid coincides, the median: the binary tree stays within 64 levels (and so does
// the eight-wide one, whose every level opens at least one binary level).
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

// ---- the importance of eight children at once -----------------------------------------------

// GCC's vector extensions: eight floats (one per child) with the usual operators; a comparison
// gives a lane mask (−1 or 0), `mask ? a : b` selects per lane. Each lane's arithmetic is the
// scalar IEEE arithmetic, so a lane's importance does not depend on its neighbours.
constexpr int kWidth = LightBvh::kWidth;
using Floats = float __attribute__((vector_size(4 * kWidth)));
using Masks = int32_t __attribute__((vector_size(4 * kWidth)));

[[gnu::always_inline]] inline Floats load(const float (&v)[kWidth]) {
  Floats r;
  std::memcpy(&r, v, sizeof r);
  return r;
}
[[gnu::always_inline]] inline Floats splat(float x) { return Floats{} + x; }
[[gnu::always_inline]] inline Floats maxOf(Floats a, Floats b) { return a > b ? a : b; }
[[gnu::always_inline]] inline Floats absOf(Floats a) { return a < 0 ? -a : a; }
// sqrtps: this file is compiled with -fno-math-errno (CMakeLists.txt), which changes no value.
[[gnu::always_inline]] inline Floats sqrtOf(Floats a) {
  Floats r;
  for (int i = 0; i < kWidth; ++i) r[i] = std::sqrt(a[i]);
  return r;
}
// cos(max(0, θa − θb)) · |t|² from |t| cos θa, |t| sin θa, |t| cos θb, |t| sin θb, for θa, θb ∈
// [0, π] and |t| > 0 — no trigonometry, no division: the caller divides by |t|² once.
[[gnu::always_inline]] inline Floats cosOfClampedDifference(Floats cosA, Floats sinA, Floats cosB,
                                                            Floats sinB, Floats dist2) {
  return cosA >= cosB ? dist2 : cosA * cosB + sinA * sinB;
}

// The shading context as every level of one walk reads it.
struct Receiver {
  [[gnu::always_inline]] explicit Receiver(const LightSampleContext& ctx)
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
        reflectsOnly(hasNormal && ctx.reflectsOnly),
        hasLobe(ctx.lobe.alpha > 0) {
    const float alpha = std::max(ctx.lobe.alpha, 1e-4f);  // glossy.cpp's smallest α
    invAlpha2 = 1 / (alpha * alpha);
  }
  Floats px, py, pz, nx, ny, nz, mx, my, mz;
  bool hasNormal, reflectsOnly, hasLobe;
  float invAlpha2;
};

// light_bounds.h's importance, per child: φ · cos θx / d² · the receiver's bounded cos θi · the
// glossy lobe's weight, zero where the cone or the plane cull says no emitter faces p, or where
// the box is wholly behind a receiver that reflects only. Float
// arithmetic: for the eight, five square roots and one reciprocal (and one more reciprocal at a
// glossy receiver). Rounding can only matter where the true bound is
// within 1e-5 of "cannot light p", so the cone test keeps that much slack and such a group keeps
// a small positive importance instead of a false zero.
//
// `far` gets the children whose bounding sphere is small from p, radius < kFarRatio · distance,
// where the receiver has no glossy lobe.
[[gnu::always_inline]] inline Floats importance(const LightBvh::Node& node, const Receiver& rx,
                                                Masks& far) {
  constexpr float kSlack = 1e-5f, kLobeFloor = 1e-2f;
  const Floats phi = load(node.phi), r = load(node.radius), reach = load(node.reach);
  Masks twoSided;
  std::memcpy(&twoSided, node.twoSided, sizeof twoSided);
  const Floats tx = rx.px - load(node.cx), ty = rx.py - load(node.cy), tz = rx.pz - load(node.cz);
  const Floats w0 = load(node.wx), w1 = load(node.wy), w2 = load(node.wz);
  const Floats along = tx * w0 + ty * w1 + tz * w2;
  const Floats dist2 = tx * tx + ty * ty + tz * tz, radius2 = r * r;
  // Only at a receiver without a glossy lobe: a sharp lobe tells a far group's lights apart.
  far = rx.hasLobe ? Masks{} : radius2 < (LightBvh::kFarRatio * LightBvh::kFarRatio) * dist2;
  // Every angle below is between t, the direction from the box's centre to p, and a unit vector v:
  // |t| cos = t · v and |t| sin = |t × v| = √(|t|² − (t · v)²). The bounds work with these
  // products of |t| throughout (their comparisons do not change, and a cosine of a difference is
  // a sum of two products of them over |t|²), and divide by |t|² once, by a reciprocal computed
  // beside the square roots: a walk is latency-bound (a level's choice waits for its
  // importances), and this takes a square root, a reciprocal square root and a division off the
  // chain from the node's load to the importances.
  const Floats dist = sqrtOf(dist2);
  // One-sided emitters that all face one way (a triangle, or parallel ones: normals n within
  // kPlaneTilt of w) light nothing behind the lowest plane of their box along w — exact where the
  // cone bound is loose (a point on the ceiling beside a ceiling light, which the box subtends
  // widely). For x in the box, (p − x) · n ≤ along + reach + |p − x| · |n − w|, and
  // |p − x| ≤ dist + r; kSlack covers the rounding.
  const Masks behindPlane =
      (reach >= 0) & (along <= -reach - kSlack * (r + absOf(along)) - kPlaneTilt * (dist + r));
  auto timesSine = [&](Floats dotT) { return sqrtOf(maxOf(splat(0), dist2 - dotT * dotT)); };
  // 1 / max(|t|², r²): the 1/d² of the importance, and 1/|t|² wherever p is outside the bounding
  // sphere — the only place the cosines of differences are used.
  const Floats invDist2 = 1 / maxOf(dist2, radius2);
  // The box's angular radius θb seen from p (all directions when p is inside its bounding sphere:
  // then every bound below is 1).
  const Masks outside = dist2 > radius2;
  const Floats cosB = timesSine(r), sinB = r;
  auto clampedCosine = [&](Floats cosA, Floats sinA) {
    return outside ? cosOfClampedDifference(cosA, sinA, cosB, sinB, dist2) * invDist2 : splat(1);
  };
  // The angle θw from the cone's axis to p, then θx = max(0, θw − θo − θb); sin(θw − θo) by the
  // difference formula.
  const Floats cosW = twoSided ? absOf(along) : along, sinW = timesSine(along);
  const Floats cosO = load(node.cosThetaO), sinO = load(node.sinThetaO);
  const Masks insideCone = cosW >= cosO * dist;
  const Floats cosWo = insideCone ? dist : cosW * cosO + sinW * sinO;
  const Floats sinWo = insideCone ? splat(0) : maxOf(splat(0), sinW * cosO - cosW * sinO);
  const Floats cosX = clampedCosine(cosWo, sinWo);
  const Masks beyondSpread = cosX <= load(node.cosThetaE) - kSlack;
  Floats result = phi * invDist2 * maxOf(cosX, splat(kSlack));
  Masks behindReceiver{};
  if (rx.hasNormal) {
    // The direction to the box's centre is −t: |t| cos θi = −t · n, or its |·| where light from
    // behind can be transmitted.
    const Floats alongN = tx * rx.nx + ty * rx.ny + tz * rx.nz;
    const Floats cosI = clampedCosine(rx.reflectsOnly ? -alongN : absOf(alongN), timesSine(alongN));
    if (rx.reflectsOnly) behindReceiver = cosI <= -kSlack;
    result *= maxOf(cosI, splat(kSlack));
  }
  if (rx.hasLobe) {
    const Floats alongM = tx * rx.mx + ty * rx.my + tz * rx.mz;
    const Floats cosT = clampedCosine(-alongM, timesSine(alongM));
    // D(θ/2) / D(0) = 1 / (cos²(θ/2) + sin²(θ/2) / α²)²  (ggxD in materials/glossy.cpp).
    const Floats q = 0.5f * (1 + cosT) + 0.5f * (1 - cosT) * rx.invAlpha2;
    result *= maxOf(1 / (q * q), splat(kLobeFloor));
  }
  return (phi > 0) & ~behindPlane & ~beyondSpread & ~behindReceiver ? result : splat(0);
}

}  // namespace

uint32_t LightBvh::buildBinary(std::vector<BinaryNode>& binary, std::vector<uint32_t>& lights,
                               size_t begin, size_t end, int depth,
                               const std::vector<LightBounds>& bounds) {
  if (depth >= 64) throw std::length_error("light BVH deeper than 64 levels");
  const auto index = uint32_t(binary.size());
  binary.emplace_back();
  if (end - begin == 1) {
    binary[index] = {.bounds = bounds[lights[begin]],
                     .first = lights[begin],
                     .leaf = true,
                     .begin = uint32_t(begin)};
    return index;
  }
  const size_t mid = chooseSplit(lights, begin, end, depth, bounds);
  const uint32_t first = buildBinary(binary, lights, begin, mid, depth + 1, bounds);
  const uint32_t second = buildBinary(binary, lights, mid, end, depth + 1, bounds);
  binary[index] = {.bounds = unite(binary[first].bounds, binary[second].bounds),
                   .first = first,
                   .second = second,
                   .lightsBelow = binary[first].lightsBelow + binary[second].lightsBelow,
                   .begin = uint32_t(begin)};
  return index;
}

uint32_t LightBvh::collapse(const std::vector<BinaryNode>& binary, uint32_t b,
                            std::vector<uint8_t>& trail,
                            std::vector<std::vector<uint8_t>>& trails) {
  depth_ = std::max(depth_, int(trail.size()) + 1);
  // The children: b itself if b is a leaf (the one-light tree), else b's two, then the interior
  // one with the most lights below opened into its two, in place, until there are eight.
  uint32_t slots[kWidth], count = 0;
  if (binary[b].leaf) {
    slots[count++] = b;
  } else {
    slots[count++] = binary[b].first;
    slots[count++] = binary[b].second;
    while (count < kWidth) {
      int open = -1;
      for (int k = 0; k < int(count); ++k)
        if (!binary[slots[k]].leaf &&
            (open < 0 || binary[slots[k]].lightsBelow > binary[slots[open]].lightsBelow))
          open = k;
      if (open < 0) break;
      const BinaryNode& opened = binary[slots[open]];
      std::copy_backward(slots + open + 1, slots + count, slots + count + 1);
      slots[open] = opened.first;
      slots[open + 1] = opened.second;
      ++count;
    }
  }
  const auto index = uint32_t(nodes_.size());
  nodes_.emplace_back();
  ranges_.resize(nodes_.size() * kWidth, Range{0, 0, 0, 0.0f});
  for (uint32_t k = 0; k < uint32_t(kWidth); ++k) {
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
    ranges_[index * kWidth + k] = {binary[slots[k]].begin, binary[slots[k]].lightsBelow, 0, 0.0f};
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
        l.normalTilt <= kPlaneTilt && !l.twoSided
            ? std::fabs(l.w.x) * half.x + std::fabs(l.w.y) * half.y + std::fabs(l.w.z) * half.z
            : -1;
    trail.push_back(uint8_t(k));
    if (binary[slots[k]].leaf) {
      const uint32_t light = binary[slots[k]].first;
      node.child[k] = light;
      node.leaves |= 1u << k;
      trails[light] = trail;
    } else {
      const uint32_t child = collapse(binary, slots[k], trail, trails);
      nodes_[index].child[k] = child;  // nodes_ may have moved
    }
    trail.pop_back();
  }
  return index;
}

namespace {

// The probability of each of a node's children at ctx: importance / their sum (≤ 0: no child can
// light ctx). In double, in slot order — one computation for sample() and pmf() alike.
struct ChildProbabilities {
  [[gnu::always_inline]] ChildProbabilities(const LightBvh::Node& node, const Receiver& rx) {
    Masks farMask;
    const Floats v = importance(node, rx, farMask);
    std::memcpy(imp, &v, sizeof imp);
    for (int k = 0; k < kWidth; ++k) far |= uint32_t(farMask[k] & 1) << k;
    below[0] = 0;
    for (int k = 0; k < kWidth; ++k) below[k + 1] = below[k] + double(imp[k]);
  }
  double sum() const { return below[kWidth]; }
  double of(int k) const { return double(imp[k]) / sum(); }
  float imp[kWidth];
  uint32_t far = 0;  // bit k: child k is drawn from by power, not walked (light_bvh.h)
  // below[k] = Σ imp[0..k): slot k's part of [0, sum) is [below[k], below[k + 1]). The leading 0
  // makes slot 0's lower end a load like any other's: the pick subtracts it without a branch on
  // the slot, which was mispredicted for about one slot in eight and resolved only once the
  // choice was made (BM_LightPick 4–7 % faster at 1k and 16k lights; the same values).
  double below[kWidth + 1];
};

// The two walks, each compiled twice on x86-64 with the importances inlined: for AVX2 where the
// processor has it (8-wide registers, three-operand instructions and blends) and for the
// baseline, chosen at load time. Both are the same IEEE single-precision operations (AVX2 does not
// enable FMA contraction), so the result — and every image — is the same on either.
#if defined(__x86_64__)
#define STRATA_AVX2_CLONE [[gnu::target_clones("avx2", "default")]]
#else
#define STRATA_AVX2_CLONE
#endif

// A far child's lights, by power (light_bvh.h), drawn by drawByPower with the probability
// powerShare gives.
[[gnu::always_inline]] inline const LightBvh::Range& rangeOf(const LightBvh::Tables& t,
                                                             const LightBvh::Node* node, int k) {
  return t.ranges[size_t(node - t.nodes) * kWidth + size_t(k)];
}

// The light drawn by power with x ∈ [0, 1) from the range's alias table, its powerShare
// multiplied into pmf: one bin, which holds both outcomes' lights and shares (a binary search in
// prefix sums missed the cache at nearly every step; reading the light and its share from tables
// of their own missed three more times).
[[gnu::always_inline]] inline const Light* drawByPower(const LightBvh::Tables& t,
                                                       const LightBvh::Range& range, double x,
                                                       double& pmf) {
  const LightBvh::FarBin* bins = t.bins + range.bins;
  const AliasDraw draw = drawAliasBin(bins, range.count, x);
  const int outcome = draw.own ? 0 : 1;
  pmf *= double(bins[draw.bin].share[outcome]);
  return bins[draw.bin].light[outcome];
}

// sample()'s walk from the root with x ∈ [0, 1), and y ∈ [0, 1) for the draw in a far group: the
// light picked (null: every child of the node reached has importance 0), its probability
// multiplied into pmf.
STRATA_AVX2_CLONE const Light* pickInTree(const LightBvh::Tables& t, const LightSampleContext& ctx,
                                          double x, double y, double& pmf) {
  const Receiver rx(ctx);
  const LightBvh::Node* node = t.nodes;
  for (;;) {
    // The child indices and the children's ranges are read only once the importances are known;
    // fetching their lines now takes their misses off the chain from one level to the next.
    __builtin_prefetch(node->child);
    __builtin_prefetch(&rangeOf(t, node, 0));
    __builtin_prefetch(&rangeOf(t, node, kWidth / 2));
    const ChildProbabilities p(*node, rx);
    // The bin y falls in is known for every far child before the choice: fetching those (one
    // line each) while the choice is worked out hides the draw's miss, which was a fifth of a
    // pick at 16k lights (light_bvh.h).
    for (uint32_t far = p.far; far; far &= far - 1) {
      const LightBvh::Range& range = rangeOf(t, node, __builtin_ctz(far));
      if (range.count > 1) __builtin_prefetch(t.bins + range.bins + uint32_t(y * range.count));
    }
    if (!(p.sum() > 0)) return nullptr;
    // The child whose part of [0, sum) holds x · sum: a child of importance 0 has an empty part
    // and is never chosen, but where x · sum rounds up to the sum, the count gives the last slot
    // and the last child that can light ctx is taken. x is rescaled to [0, 1) within the part.
    const double target = x * p.sum();
    int k = 0;
    for (int j = 1; j < kWidth; ++j) k += target >= p.below[j];
    while (!(p.imp[k] > 0)) --k;
    x = std::clamp((target - p.below[k]) / double(p.imp[k]), 0.0, std::nextafter(1.0, 0.0));
    pmf *= p.of(k);
    if (node->leaves >> k & 1) return t.records[node->child[k]].light;
    if (p.far >> k & 1) return drawByPower(t, rangeOf(t, node, k), y, pmf);
    node = &t.nodes[node->child[k]];
  }
}

// pmf()'s walk along a trail of child slots: pmf times the probability of each (0 where one is
// culled: sample() never picks the light there), to the leaf or to a far child, where the light,
// of `power`, was drawn by power.
STRATA_AVX2_CLONE double replayTrail(const LightBvh::Tables& t, const LightSampleContext& ctx,
                                     const uint8_t* slot, float power, double pmf) {
  const Receiver rx(ctx);
  const LightBvh::Node* node = t.nodes;
  for (;; ++slot) {
    const int k = *slot;
    const ChildProbabilities p(*node, rx);
    if (!(p.imp[k] > 0)) return 0;
    pmf *= p.of(k);
    if (node->leaves >> k & 1) return pmf;
    if (p.far >> k & 1) return pmf * double(powerShare(power, rangeOf(t, node, k)));
    node = &t.nodes[node->child[k]];
  }
}

}  // namespace

std::optional<SampledLight> LightBvh::sample(const LightSampleContext& ctx, uint64_t u) const {
  if (records_.size() < 2) return std::nullopt;
  const double pTree = treeProbability_;
  const double x = double(u >> 11) * 0x1p-53;  // 53 bits: rescaled at every level
  if (x >= pTree) {
    const double pEach = (1 - pTree) / double(infinite_.size());
    const auto i = std::min(size_t((x - pTree) / pEach), infinite_.size() - 1);
    return SampledLight{infinite_[i], float(pEach)};
  }
  double pmf = pTree;
  // The far draw's number: the same bits hashed (a bijection, so uniform; light_bvh.h).
  const double y = double(counterBits(u, 1) >> 11) * 0x1p-53;
  // Without infinite lights pTree is 1: x as it is, without a division on the walk's way in.
  const Light* light = pickInTree(tables(), ctx, infinite_.empty() ? x : x / pTree, y, pmf);
  if (!light) return std::nullopt;
  return SampledLight{light, float(pmf)};
}

float LightBvh::pmf(const LightSampleContext& ctx, const Light& light) const {
  const uint32_t index = light.index();
  if (index + 1 >= records_.size() || records_[index].light != &light) return 0;
  const LightRecord& record = records_[index];
  if (record.trailStart == records_[index + 1].trailStart)
    return float((1 - treeProbability_) / double(infinite_.size()));
  return float(replayTrail(tables(), ctx, trailSlots_.data() + record.trailStart, record.power,
                           treeProbability_));
}

size_t LightBvh::leafCount() const {
  size_t n = 0;
  for (const Node& node : nodes_) n += size_t(__builtin_popcount(node.leaves));
  return n;
}

size_t LightBvh::memoryBytes() const {
  return nodes_.capacity() * sizeof(Node) + records_.capacity() * sizeof(LightRecord) +
         infinite_.capacity() * sizeof(const Light*) + trailSlots_.capacity() +
         ranges_.capacity() * sizeof(Range) + farBins_.capacity() * sizeof(FarBin);
}

}  // namespace strata
