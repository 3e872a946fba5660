// A sequential stream of random numbers for code that is not a pixel sample: tests, benchmarks,
// set-up. Counter-based like every random number in strata: number k of the stream keyed by
// (seed, a, b) is a pure function of those four values. Pixel samples use a Sampler instead
// (samplers/sampler.h), whose dimensions have fixed meanings.
#pragma once

#include <cstdint>

#include "strata/core/hash.h"
#include "strata/core/vec.h"

namespace strata {

class RandomStream {
 public:
  RandomStream(uint64_t seed, uint64_t a, uint64_t b)
      : key_(mix64(hashCombine(hashCombine(mix64(seed), a), b))) {}

  // Output k is mix64(key + k·γ), SplitMix64's stream (Steele et al. 2014; passes BigCrush).
  uint64_t getBits() { return counterBits(key_, ++count_); }
  float get1D() { return toUnitFloat(getBits()); }
  Point2 get2D() {
    const float a = get1D();
    return {a, get1D()};
  }

 private:
  uint64_t key_;
  uint64_t count_ = 0;
};

}  // namespace strata
