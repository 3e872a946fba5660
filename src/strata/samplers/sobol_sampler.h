// `sobol` — the first two dimensions of the Sobol sequence (a (0, 2)-sequence in base 2: every
// power-of-two prefix of 2^m points has one point in each of the 2^m elementary intervals of
// every shape), used for every 2-D pair of the dimension table and its first dimension for every
// 1-D quantity — "padded", as pbrt-v4's PaddedSobolSampler — with
// - Owen scrambling by hashing (Burley 2020, "Practical Hash-based Owen Scrambling"), seeded per
//   (pixel, dimension): randomised QMC, each point uniform, the net property kept;
// - the sample order shuffled per (pixel, dimension) by an Owen scramble of the index (Burley
//   2020, §4), which keeps every power-of-two prefix a (0, m, 2)-net while decorrelating pairs.
// Progressive: any spp, best at powers of two.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "strata/samplers/permutation.h"
#include "strata/samplers/sampler.h"

namespace strata {

// Sobol dimension 0 (the van der Corput sequence) and 1 of index i, as 32-bit fixed point.
constexpr uint32_t sobolDimension0(uint32_t i) { return reverseBits(i); }

// Dimension 1 is the XOR of the generator columns of i's set bits; column k is the binary
// expansion of Pascal's triangle row k mod 2, built as v ← v ⊕ (v >> 1) from v = 2³¹ (Kollig &
// Keller 2002's sobol2). Precomputed per byte of i — XORs of 8 columns each, stored bit-reversed
// (reversal commutes with XOR), so the Owen scramble below takes them without reversing.
namespace detail {
constexpr std::array<std::array<uint32_t, 256>, 4> sobol1ReversedByByte() {
  std::array<uint32_t, 32> column{};
  for (uint32_t k = 0, v = 1u << 31; k < 32; ++k, v ^= v >> 1) column[k] = reverseBits(v);
  std::array<std::array<uint32_t, 256>, 4> table{};
  for (int byte = 0; byte < 4; ++byte)
    for (uint32_t x = 0; x < 256; ++x)
      for (int j = 0; j < 8; ++j)
        if (x >> j & 1) table[byte][x] ^= column[8 * byte + j];
  return table;
}
inline constexpr auto kSobol1Reversed = sobol1ReversedByByte();
}  // namespace detail

constexpr uint32_t sobolDimension1Reversed(uint32_t i) {
  const auto& t = detail::kSobol1Reversed;
  return t[0][i & 255] ^ t[1][i >> 8 & 255] ^ t[2][i >> 16 & 255] ^ t[3][i >> 24];
}
constexpr uint32_t sobolDimension1(uint32_t i) { return reverseBits(sobolDimension1Reversed(i)); }

// Owen-scrambled Sobol dimensions 0 and 1 of index i (each scramble: owenScramble of the value,
// written without the reversals that cancel).
constexpr uint32_t scrambledSobol0(uint32_t i, uint32_t seed) {
  return reverseBits(laineKarras(i, seed));
}
constexpr uint32_t scrambledSobol1(uint32_t i, uint32_t seed) {
  return reverseBits(laineKarras(sobolDimension1Reversed(i), seed));
}

class SobolSampler {
 public:
  static constexpr std::string_view kName = "sobol";
  static constexpr std::string_view kDescription =
      "Owen-scrambled Sobol points, padded per dimension pair (any spp, best at powers of two)";
  static constexpr bool kFixedSpp = false;
  static constexpr bool kBiased = false;
  static std::optional<std::string> configProblem(const SamplerConfig&) { return std::nullopt; }

  explicit SobolSampler(const SamplerConfig& config) : seed_(mix64(config.seed)) {}

  void startPixelSample(Point2i pixel, uint64_t index) {
    pixelKey_ =
        hashCombine(hashCombine(seed_, uint64_t(uint32_t(pixel.x))), uint64_t(uint32_t(pixel.y)));
    // 2³² samples per pixel before the sequence repeats; kept bit-reversed for the shuffle.
    reversedIndex_ = reverseBits(uint32_t(index));
    lowBitsKey_ = hashCombine(pixelKey_, index);
  }

  // The 32 scrambled bits on top, 32 random bits below (what a discrete choice needs).
  uint64_t getBits(uint32_t dimension) const {
    return (uint64_t(value1D(dimension)) << 32) | (counterBits(lowBitsKey_, dimension) >> 32);
  }
  float get1D(uint32_t dimension) const { return toUnitFloat(uint64_t(value1D(dimension)) << 32); }
  Point2 get2D(uint32_t dimension) const {
    const Seeds s = seeds(dimension);
    const uint32_t i = shuffledIndex(s);
    return {toUnitFloat(uint64_t(scrambledSobol0(i, s.x)) << 32),
            toUnitFloat(uint64_t(scrambledSobol1(i, s.y)) << 32)};
  }

 private:
  // The scramble seeds of the pair at `dimension`: the index shuffle's and each component's, from
  // one hash of (pixel, dimension) (the y seed an odd multiple of it: still a function of both).
  struct Seeds {
    uint32_t shuffle, x, y;
  };
  Seeds seeds(uint32_t dimension) const {
    const uint64_t h = dimensionHash(pixelKey_, dimension);
    return {uint32_t(h), uint32_t(h >> 32), uint32_t(h >> 32) * 0x9e3779b9u ^ uint32_t(h)};
  }
  // A 1-D quantity at `dimension`: the first component of its pair.
  uint32_t value1D(uint32_t dimension) const {
    const Seeds s = seeds(dimension);
    return scrambledSobol0(shuffledIndex(s), s.x);
  }
  // owenScramble(index, shuffle), from the index kept reversed.
  uint32_t shuffledIndex(const Seeds& s) const {
    return reverseBits(laineKarras(reversedIndex_, s.shuffle));
  }

  uint64_t seed_;
  uint64_t pixelKey_ = 0, lowBitsKey_ = 0;
  uint32_t reversedIndex_ = 0;
};

static_assert(PixelSampler<SobolSampler>);

}  // namespace strata
