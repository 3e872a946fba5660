// `independent` — every dimension an independent uniform random number: the reference sampler,
// no stratification. Dimension d of sample i of pixel p is output d + 1 of a SplitMix64 stream
// keyed by hash(seed, p, i) (Steele et al. 2014: passes BigCrush, so the dimensions of one sample
// are as independent as those of different samples).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "strata/core/hash.h"
#include "strata/samplers/sampler.h"

namespace strata {

class IndependentSampler {
 public:
  static constexpr std::string_view kName = "independent";
  static constexpr std::string_view kDescription =
      "independent uniform random numbers in every dimension (no stratification)";
  static constexpr bool kFixedSpp = false;  // any spp, and a resume may raise it
  static constexpr bool kBiased = false;
  static std::optional<std::string> configProblem(const SamplerConfig&) { return std::nullopt; }

  explicit IndependentSampler(const SamplerConfig& config) : seed_(mix64(config.seed)) {}

  void startPixelSample(Point2i pixel, uint64_t index) {
    key_ = hashCombine(
        hashCombine(hashCombine(seed_, uint64_t(uint32_t(pixel.x))), uint64_t(uint32_t(pixel.y))),
        index);
  }
  uint64_t getBits(uint32_t dimension) const { return counterBits(key_, uint64_t(dimension) + 1); }
  float get1D(uint32_t dimension) const { return toUnitFloat(getBits(dimension)); }
  Point2 get2D(uint32_t dimension) const { return {get1D(dimension), get1D(dimension + 1)}; }

 private:
  uint64_t seed_;
  uint64_t key_ = 0;
};

static_assert(PixelSampler<IndependentSampler>);

}  // namespace strata
