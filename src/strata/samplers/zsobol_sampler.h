// `zsobol` — Ahmed & Wonka 2020, "Screen-Space Blue-Noise Diffusion of Monte Carlo Sampling Error
// via Hierarchical Ordering of Pixels" (pbrt-v4's default sampler). One Sobol (0, 2)-sequence is
// shared by the whole image: pixels are laid along a Morton (Z) curve, and pixel p owns the
// consecutive indices [morton(p)·2^k, (morton(p) + 1)·2^k) with 2^k ≥ spp. Every aligned block of
// a (0, 2)-sequence is a (0, m, 2)-net, so a pixel's samples are as well stratified as padded
// Sobol's, and neighbouring pixels (neighbouring blocks) together form nets too: their errors are
// negatively correlated — the error is blue noise across the image.
//
// Per dimension pair, the index's base-4 digits are shuffled by random permutations of {0,1,2,3},
// each chosen by a hash of the digits above it (a nested, i.e. Owen-style, scramble of the Morton
// hierarchy): blocks map to blocks, so the nets survive, while different dimensions see the pixels
// in different orders and are decorrelated. The points themselves are then Owen-scrambled per
// dimension (Burley 2020), seeded by (seed, dimension) only — a pixel-keyed scramble would undo
// the shared sequence. Needs spp (and the resolution) in advance: kFixedSpp. Any spp is valid;
// powers of two fill their blocks exactly.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <bitset>
#include <optional>
#include <string>
#include <string_view>

#include "strata/samplers/permutation.h"
#include "strata/samplers/sampler.h"
#include "strata/samplers/sobol_sampler.h"

namespace strata {

// Interleaves the bits of x and y (x in the even bits): the Morton code of a pixel.
constexpr uint64_t mortonCode(uint32_t x, uint32_t y) {
  const auto spread = [](uint64_t v) {
    v = (v | (v << 16)) & 0x0000ffff0000ffffull;
    v = (v | (v << 8)) & 0x00ff00ff00ff00ffull;
    v = (v | (v << 4)) & 0x0f0f0f0f0f0f0f0full;
    v = (v | (v << 2)) & 0x3333333333333333ull;
    return (v | (v << 1)) & 0x5555555555555555ull;
  };
  return spread(x) | (spread(y) << 1);
}

// Base-4 digit d of a Morton index covers bits [2d − odd, 2d − odd + 2), odd = sampleBits & 1:
// with an odd number of sample bits the lowest digit is the single bit 0.
namespace detail {
// Digits [lo, hi) of `morton`, each replaced by its image under one of the 24 permutations of
// {0,1,2,3}, chosen by hashing (key, the digits above it, the level).
constexpr uint64_t permuteDigits(uint64_t morton, uint64_t key, int odd, int lo, int hi) {
  constexpr std::array<std::array<uint8_t, 4>, 24> kPermutations = {{
      {0, 1, 2, 3}, {0, 1, 3, 2}, {0, 2, 1, 3}, {0, 2, 3, 1}, {0, 3, 1, 2}, {0, 3, 2, 1},
      {1, 0, 2, 3}, {1, 0, 3, 2}, {1, 2, 0, 3}, {1, 2, 3, 0}, {1, 3, 0, 2}, {1, 3, 2, 0},
      {2, 0, 1, 3}, {2, 0, 3, 1}, {2, 1, 0, 3}, {2, 1, 3, 0}, {2, 3, 0, 1}, {2, 3, 1, 0},
      {3, 0, 1, 2}, {3, 0, 2, 1}, {3, 1, 0, 2}, {3, 1, 2, 0}, {3, 2, 0, 1}, {3, 2, 1, 0},
  }};
  uint64_t index = 0;
  for (int digit = hi - 1; digit >= lo; --digit) {
    const int shift = 2 * digit - odd;
    const uint64_t above = shift + 2 < 64 ? morton >> (shift + 2) : 0;
    // Reduced mod 24 by a multiply-shift of the top 32 bits (a bias below 1e-8: irrelevant here).
    const uint64_t h = hashCombine(key, above ^ (uint64_t(digit) << 58));
    index |= uint64_t(kPermutations[((h >> 32) * 24) >> 32][(morton >> shift) & 3]) << shift;
  }
  return index;
}
// The single lowest bit of an odd sampleBits, flipped or not by a hash of the bits above it.
constexpr uint64_t permuteOddBit(uint64_t morton, uint64_t key) {
  return (morton & 1) ^ (hashCombine(key, (morton >> 1) | (1ull << 63)) & 1);
}
}  // namespace detail

// The shuffled global index of Morton index `morton` (pixel code << sampleBits | sample index) in
// the pair at `dimension`: all `digits` base-4 digits permuted, each by a permutation chosen by
// the digits above it. Blocks map to blocks, so a pixel's samples stay one aligned block.
constexpr uint64_t zsobolIndex(uint64_t morton, uint32_t dimension, uint64_t seed, int digits,
                               int sampleBits) {
  const uint64_t key = dimensionHash(seed, dimension);
  const int odd = sampleBits & 1;
  return detail::permuteDigits(morton, key, odd, odd, digits) |
         (odd ? detail::permuteOddBit(morton, key) : 0);
}

class ZSobolSampler {
 public:
  static constexpr std::string_view kName = "zsobol";
  static constexpr std::string_view kDescription =
      "Morton-ordered Owen-scrambled Sobol (Ahmed & Wonka 2020): blue-noise error across pixels; "
      "spp fixed in advance, best at powers of two";
  static constexpr bool kFixedSpp = true;
  static constexpr bool kBiased = false;
  // Sobol's 32-bit generator matrices see 32 index bits: the Morton indices of the whole image
  // (its pixels padded to a power-of-two square, each pixel's spp to a power of two) must fit,
  // or distant pixels would share their points.
  static std::optional<std::string> configProblem(const SamplerConfig& config) {
    const int pixelBits = 2 * sideBits(config.resolution), sampleBits = sampleBitsOf(config.spp);
    if (pixelBits + sampleBits <= 32) return std::nullopt;
    const int side = 1 << (pixelBits / 2);
    return "needs spp x pixels <= 2^32 (the image padded to a " + std::to_string(side) + "x" +
           std::to_string(side) + " square, spp to a power of two): at most " +
           std::to_string(1ull << (32 - std::min(pixelBits, 32))) + " spp at this resolution";
  }

  explicit ZSobolSampler(const SamplerConfig& config)
      : seed_(mix64(config.seed)),
        sampleBits_(sampleBitsOf(config.spp)),
        digits_((2 * sideBits(config.resolution) + sampleBits_ + 1) / 2) {}

  void startPixelSample(Point2i pixel, uint64_t index) {
    const uint64_t code = mortonCode(uint32_t(pixel.x), uint32_t(pixel.y));
    if (code != cachedPixel_) {
      cachedPixel_ = code;
      cached_.reset();
    }
    morton_ = (code << sampleBits_) | index;
    lowBitsKey_ = hashCombine(
        hashCombine(hashCombine(seed_, uint64_t(uint32_t(pixel.x))), uint64_t(uint32_t(pixel.y))),
        index);
  }

  // The 32 scrambled bits on top, 32 random bits below (what a discrete choice needs).
  uint64_t getBits(uint32_t dimension) const {
    return (uint64_t(value1D(dimension)) << 32) | (counterBits(lowBitsKey_, dimension) >> 32);
  }
  float get1D(uint32_t dimension) const { return toUnitFloat(uint64_t(value1D(dimension)) << 32); }
  Point2 get2D(uint32_t dimension) const {
    const Shuffle s = shuffle(dimension);
    return {toUnitFloat(uint64_t(scrambledSobol0(s.index, uint32_t(s.key))) << 32),
            toUnitFloat(uint64_t(scrambledSobol1(s.index, uint32_t(s.key >> 32))) << 32)};
  }

 private:
  // The shuffled index (Sobol's 32-bit generator matrices see its low 32 bits: 2³² samples per
  // image) and the dimension's hash, which also seeds the Owen scrambles of the points.
  struct Shuffle {
    uint32_t index;
    uint64_t key;
  };
  // The pixel's digits (those above the sample bits) depend only on (pixel, dimension): they are
  // permuted once per pixel and dimension and cached; each sample permutes only its own digits.
  static constexpr uint32_t kCachedDimensions = 128;
  static int sampleBitsOf(int spp) { return std::bit_width(uint32_t(std::max(spp, 1) - 1)); }
  static int sideBits(Point2i resolution) {
    return std::bit_width(uint32_t(std::max({resolution.x, resolution.y, 1}) - 1));
  }
  Shuffle shuffle(uint32_t dimension) const {
    const int odd = sampleBits_ & 1, firstPixelDigit = (sampleBits_ + odd) / 2;
    uint64_t key, pixelDigits;
    if (dimension < kCachedDimensions && cached_[dimension]) {
      key = cacheKey_[dimension];
      pixelDigits = cachePixelDigits_[dimension];
    } else {
      key = dimensionHash(seed_, dimension);
      pixelDigits = detail::permuteDigits(morton_, key, odd, firstPixelDigit, digits_);
      if (dimension < kCachedDimensions) {
        cached_[dimension] = true;
        cacheKey_[dimension] = key;
        cachePixelDigits_[dimension] = pixelDigits;
      }
    }
    const uint64_t index = pixelDigits |
                           detail::permuteDigits(morton_, key, odd, odd, firstPixelDigit) |
                           (odd ? detail::permuteOddBit(morton_, key) : 0);
    return {uint32_t(index), key};
  }
  uint32_t value1D(uint32_t dimension) const {
    const Shuffle s = shuffle(dimension);
    return scrambledSobol0(s.index, uint32_t(s.key));
  }

  uint64_t seed_;
  int sampleBits_;  // k: a pixel's block holds 2^k ≥ spp indices
  int digits_;      // base-4 digits of a Morton index (pixel bits of a 2^n square + k)
  uint64_t morton_ = 0, lowBitsKey_ = 0;
  uint64_t cachedPixel_ = ~0ull;
  mutable std::bitset<kCachedDimensions> cached_;
  mutable std::array<uint64_t, kCachedDimensions> cacheKey_{}, cachePixelDigits_{};
};

static_assert(PixelSampler<ZSobolSampler>);

}  // namespace strata
