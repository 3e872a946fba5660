// The light-sampler interface: which light the next shadow ray goes to, chosen for a shading
// context, and the probability of any given light for that context. Context-aware, so that a
// light BVH (whose probabilities depend on the shading point) fits behind it.
//
// `sample(ctx, u)` draws from 64 random bits (sampleUniformIndex in sampling/warps.h), so that
// pmf() is the probability of the pick to well below float resolution for any number of lights
// (the light BVH's draw in a far group: to about 10⁻⁸ for a light picked once in a thousand;
// lights/light_bvh.h).
// The kinds, by name, are the registry's (lights/light_samplers.h).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>

#include "strata/lights/light.h"

namespace strata {

struct SampledLight {
  const Light* light;
  float pmf;  // the probability that sample() returned this light, for this context
};

using LightList = std::span<const Light* const>;

class LightSampler {
 public:
  virtual ~LightSampler() = default;
  // nullopt when there is no light, or (for context-aware samplers) none that can reach ctx.
  virtual std::optional<SampledLight> sample(const LightSampleContext& ctx, uint64_t u) const = 0;
  virtual float pmf(const LightSampleContext& ctx, const Light& light) const = 0;
};

}  // namespace strata
