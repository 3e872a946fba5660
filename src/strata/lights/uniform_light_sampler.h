// `uniform` — every light with probability 1/N, whatever its power or position.
#pragma once

#include <vector>

#include "strata/lights/light_sampler.h"
#include "strata/sampling/warps.h"

namespace strata {

class UniformLightSampler : public LightSampler {
 public:
  explicit UniformLightSampler(LightList lights) : lights_(lights.begin(), lights.end()) {}

  std::optional<SampledLight> sample(const LightSampleContext&, uint64_t u) const override {
    if (lights_.empty()) return std::nullopt;
    return SampledLight{lights_[sampleUniformIndex(u, lights_.size())], pmfOfOne()};
  }
  float pmf(const LightSampleContext&, const Light& light) const override {
    return light.index() < lights_.size() ? pmfOfOne() : 0.0f;
  }

 private:
  float pmfOfOne() const { return 1.0f / float(lights_.size()); }
  std::vector<const Light*> lights_;
};

}  // namespace strata
