// Deliberately wrong twins of the light array, which the statistical tests must reject.
// Overstated: its picks, with every probability it reports (of the pick, and to MIS) 2 % higher
// than the probability it really picks with — under NEE every estimate is 2 % low.
// ForgottenPmf: truthful to NEE, but the probability MIS weighs light hits by is 1, as if the
// light had not been selected (a classic MIS bug).
#pragma once

#include <memory>

#include "strata/lights/light_array.h"
#include "strata/render/render_scene.h"

namespace strata::test {

class OverstatedLightArray : public LightArray {
 public:
  using LightArray::LightArray;
  std::optional<SampledLight> sample(const LightSampleContext& ctx, uint64_t u) const override {
    std::optional<SampledLight> s = LightArray::sample(ctx, u);
    if (s) s->pmf *= 1.02f;
    return s;
  }
  float pmf(const LightSampleContext& ctx, const Light& light) const override {
    return 1.02f * LightArray::pmf(ctx, light);
  }
};

class ForgottenPmfLightArray : public LightArray {
 public:
  using LightArray::LightArray;
  float pmf(const LightSampleContext&, const Light&) const override { return 1.0f; }
};

template <class T>
RenderScene::LightSamplerFactory make() {
  return [](LightList lights) { return std::make_unique<T>(lights); };
}

}  // namespace strata::test
