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
      : key_(hashCombine(hashCombine(mix64(seed), pixelIndex), sampleIndex)) {}

  float get1D() { return toUnitFloat(hashCombine(key_, dimension_++)); }
  Point2 get2D() {
    const float a = get1D();
    return {a, get1D()};
  }
  uint32_t dimension() const { return dimension_; }

 private:
  uint64_t key_;
  uint32_t dimension_ = 0;
};

using Sampler = IndependentSampler;

}  // namespace strata
