// Sample generators. A Sampler yields the random numbers of ONE sample (one camera path) of one
// pixel: number k it returns is a pure function of (seed, pixel, sample index, k).
//
// `independent` — every dimension an independent uniform number (the reference: no tricks).
// Dimensions are consumed in a fixed order by the integrator, so replaying sample i of pixel p
// reproduces the same path exactly.
#pragma once

#include <cstdint>

#include "strata/core/hash.h"

namespace strata {

struct Point2 {
  float x, y;
};

class IndependentSampler {
 public:
  IndependentSampler(uint64_t seed, uint64_t pixelIndex, uint64_t sampleIndex)
      : key_(mix64(hashCombine(hashCombine(mix64(seed), pixelIndex), sampleIndex))) {}

  // Dimension k is output k of a SplitMix64 stream keyed by the hashed (seed, pixel, index):
  // mix64(key + (k + 1)·γ) — a generator that passes BigCrush (Steele et al. 2014), so the
  // dimensions of one sample are as independent as those of different samples.
  float get1D() { return toUnitFloat(mix64(key_ + (uint64_t(++dimension_)) * kGoldenGamma)); }
  Point2 get2D() {
    const float a = get1D();
    return {a, get1D()};
  }
  uint32_t dimension() const { return dimension_; }

 private:
  static constexpr uint64_t kGoldenGamma = 0x9e3779b97f4a7c15ull;
  uint64_t key_;
  uint32_t dimension_ = 0;
};

using Sampler = IndependentSampler;

}  // namespace strata
