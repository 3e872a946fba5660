#include "strata/lights/light_samplers.h"

#include "strata/lights/light_array.h"
#include "strata/lights/light_bvh.h"
#include "strata/lights/uniform_light_sampler.h"

namespace strata {

namespace {
template <class T>
std::unique_ptr<LightSampler> make(LightList lights) {
  return std::make_unique<T>(lights);
}
}  // namespace

const std::vector<LightSamplerInfo>& lightSamplerInfos() {
  static const std::vector<LightSamplerInfo> all = {
      {"bvh",
       "a light BVH: probability by each node's importance at the shading point, weighed by a "
       "glossy BSDF's lobe (Conty & Kulla 2018)",
       make<LightBvh>},
      {"power", "the light array: probability proportional to power (area x luminance)",
       make<LightArray>},
      {"uniform", "every light with probability 1/N", make<UniformLightSampler>},
  };
  return all;
}

const LightSamplerInfo* findLightSampler(std::string_view name) {
  for (const LightSamplerInfo& info : lightSamplerInfos())
    if (info.name == name) return &info;
  return nullptr;
}

}  // namespace strata
