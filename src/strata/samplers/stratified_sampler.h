// `stratified` — jittered strata, one sample per stratum (the lecture's slide 8): every 2-D pair
// of the dimension table gets an n × n grid of strata and every 1-D quantity n² strata, with
// spp = n². The pairs are decorrelated ("padded", as pbrt does): sample i of pixel p takes stratum
// π(i) of a pseudo-random permutation π chosen per (pixel, dimension), so lens, light and
// direction strata do not move together.
//
// `stratified-unpadded` — the lecture's warning made visible (a teaching sampler): one
// permutation per pixel, the same for every dimension, so sample i takes the same stratum in the
// lens, the light and the BSDF direction. Each dimension alone is stratified, but the joint point
// is not uniform: two pairs always share a stratum, so integrands that couple them are biased.
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <string_view>

#include "strata/samplers/permutation.h"
#include "strata/samplers/sampler.h"

namespace strata {

template <bool kPadded>
class StratifiedSamplerT {
 public:
  static constexpr std::string_view kName = kPadded ? "stratified" : "stratified-unpadded";
  static constexpr std::string_view kDescription =
      kPadded ? "jittered n x n strata in every dimension pair (spp = n^2), pairs decorrelated"
              : "teaching sampler: stratified, but the same stratum order in every dimension pair "
                "(correlated, and biased where dimensions couple)";
  static constexpr bool kFixedSpp = true;    // the strata are laid out for spp = n²
  static constexpr bool kBiased = !kPadded;  // where dimensions couple (the lecture's warning)

  // Why the spp cannot be used (it must be a square), naming the nearest valid values.
  static std::optional<std::string> configProblem(const SamplerConfig& config) {
    const int spp = config.spp;
    const int n = int(std::sqrt(double(spp)));
    if (n * n == spp) return std::nullopt;
    return "needs a square number of samples per pixel (n x n strata); nearest: " +
           std::to_string(n * n) + " or " + std::to_string((n + 1) * (n + 1));
  }

  explicit StratifiedSamplerT(const SamplerConfig& config)
      : seed_(mix64(config.seed)),
        spp_(uint32_t(config.spp)),
        n_(uint32_t(std::sqrt(double(config.spp)))) {}

  void startPixelSample(Point2i pixel, uint64_t index) {
    pixelKey_ =
        hashCombine(hashCombine(seed_, uint64_t(uint32_t(pixel.x))), uint64_t(uint32_t(pixel.y)));
    index_ = uint32_t(index % spp_);  // beyond spp (a resume to more spp is refused) strata repeat
    jitterKey_ = hashCombine(pixelKey_, index);
  }

  uint64_t getBits(uint32_t dimension) const {
    // Stratum s of spp, jittered by 64 random bits: ⌊(s · 2⁶⁴ + j) / spp⌋, exact in 128 bits.
    const unsigned __int128 s = stratum(dimension, spp_);
    return uint64_t(((s << 64) + jitter(dimension)) / spp_);
  }
  float get1D(uint32_t dimension) const { return toUnitFloat(getBits(dimension)); }
  Point2 get2D(uint32_t dimension) const {
    const uint32_t s = stratum(dimension, spp_);
    const float jx = toUnitFloat(jitter(dimension)), jy = toUnitFloat(jitter(dimension + 1));
    // Rounding could push (x + j) / n to 1 at the top stratum: keep the point below 1.
    auto coordinate = [&](uint32_t cell, float j) {
      return std::min((float(cell) + j) / float(n_), 0x1.fffffep-1f);
    };
    return {coordinate(s % n_, jx), coordinate(s / n_, jy)};
  }

 private:
  // The stratum of the current sample in `dimension`: its index permuted per (pixel, dimension),
  // or per pixel only when unpadded.
  uint32_t stratum(uint32_t dimension, uint32_t count) const {
    return permutationElement(index_, count,
                              uint32_t(dimensionHash(pixelKey_, kPadded ? dimension : 0)));
  }
  uint64_t jitter(uint32_t dimension) const { return counterBits(jitterKey_, dimension + 1); }

  uint64_t seed_;
  uint32_t spp_, n_;
  uint64_t pixelKey_ = 0, jitterKey_ = 0;
  uint32_t index_ = 0;
};

using StratifiedSampler = StratifiedSamplerT<true>;
using UnpaddedStratifiedSampler = StratifiedSamplerT<false>;

static_assert(PixelSampler<StratifiedSampler> && PixelSampler<UnpaddedStratifiedSampler>);

}  // namespace strata
