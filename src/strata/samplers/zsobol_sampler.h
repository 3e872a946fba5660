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

#include <array>
#include <bit>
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

// The shuffled global index of Morton index `morton` (pixel code << sampleBits | sample index) in
// the pair at `dimension`: each base-4 digit (from the top, `digits` of them) replaced by its image
// under one of the 24 permutations of {0,1,2,3}, chosen by hashing the digits above it. With an odd
// `sampleBits` the lowest digit is a single bit, flipped or not the same way.
constexpr uint64_t zsobolIndex(uint64_t morton, uint32_t dimension, uint64_t seed, int digits,
                               int sampleBits) {
  constexpr std::array<std::array<uint8_t, 4>, 24> kPermutations = {{
      {0, 1, 2, 3}, {0, 1, 3, 2}, {0, 2, 1, 3}, {0, 2, 3, 1}, {0, 3, 1, 2}, {0, 3, 2, 1},
      {1, 0, 2, 3}, {1, 0, 3, 2}, {1, 2, 0, 3}, {1, 2, 3, 0}, {1, 3, 0, 2}, {1, 3, 2, 0},
      {2, 0, 1, 3}, {2, 0, 3, 1}, {2, 1, 0, 3}, {2, 1, 3, 0}, {2, 3, 0, 1}, {2, 3, 1, 0},
      {3, 0, 1, 2}, {3, 0, 2, 1}, {3, 1, 0, 2}, {3, 1, 2, 0}, {3, 2, 0, 1}, {3, 2, 1, 0},
  }};
  const uint64_t key = dimensionHash(seed, dimension);
  const int odd = sampleBits & 1;
  uint64_t index = 0;
  for (int digit = digits - 1; digit >= odd; --digit) {
    const int shift = 2 * digit - odd;
    const uint64_t above = shift + 2 < 64 ? morton >> (shift + 2) : 0;
    // The top 5+ bits of the hash, reduced mod 24 (a bias below 1e-17: irrelevant for strata).
    const uint64_t choice = hashCombine(key, above ^ (uint64_t(digit) << 58)) % 24;
    index |= uint64_t(kPermutations[choice][(morton >> shift) & 3]) << shift;
  }
  if (odd) index |= (morton & 1) ^ (hashCombine(key, (morton >> 1) | (1ull << 63)) & 1);
  return index;
}

class ZSobolSampler {
 public:
  static constexpr std::string_view kName = "zsobol";
  static constexpr std::string_view kDescription =
      "Morton-ordered Owen-scrambled Sobol (Ahmed & Wonka 2020): blue-noise error across pixels; "
      "spp fixed in advance, best at powers of two";
  static constexpr bool kFixedSpp = true;
  static std::optional<std::string> sppProblem(int) { return std::nullopt; }

  explicit ZSobolSampler(const SamplerConfig& config)
      : seed_(mix64(config.seed)),
        sampleBits_(std::bit_width(uint32_t(std::max(config.spp, 1) - 1))),
        digits_((2 * std::bit_width(
                         uint32_t(std::max({config.resolution.x, config.resolution.y, 1}) - 1)) +
                 sampleBits_ + 1) /
                2) {}

  void startPixelSample(Point2i pixel, uint64_t index) {
    morton_ = (mortonCode(uint32_t(pixel.x), uint32_t(pixel.y)) << sampleBits_) | index;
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
    // Sobol's 32-bit generator matrices see the low 32 index bits: 2³² samples per image.
    const auto i = uint32_t(zsobolIndex(morton_, dimension, seed_, digits_, sampleBits_));
    const uint64_t h = dimensionHash(seed_, dimension);
    return {toUnitFloat(uint64_t(owenScramble(sobolDimension0(i), uint32_t(h))) << 32),
            toUnitFloat(uint64_t(owenScramble(sobolDimension1(i), uint32_t(h >> 32))) << 32)};
  }

 private:
  uint32_t value1D(uint32_t dimension) const {
    const auto i = uint32_t(zsobolIndex(morton_, dimension, seed_, digits_, sampleBits_));
    return owenScramble(sobolDimension0(i), uint32_t(dimensionHash(seed_, dimension)));
  }

  uint64_t seed_;
  int sampleBits_;  // k: a pixel's block holds 2^k ≥ spp indices
  int digits_;      // base-4 digits of a Morton index (pixel bits of a 2^n square + k)
  uint64_t morton_ = 0, lowBitsKey_ = 0;
};

static_assert(PixelSampler<ZSobolSampler>);

}  // namespace strata
