#include "strata/lights/light_samplers.h"

#include <optional>

#include "strata/lights/light_array.h"
#include "strata/lights/light_bvh.h"
#include "strata/lights/uniform_light_sampler.h"

namespace strata {

namespace {
template <class T>
std::unique_ptr<LightSampler> make(LightList lights) {
  return std::make_unique<T>(lights);
}

// The BVH's importance is a light's power times a function of its bounds and the shading point
// (lights/light_bounds.h). Where every light is bounded and all share one bound — the two
// triangles of a rectangular quad light, as in the Cornell box and textured-room — that factor is
// common to all, so the BVH picks in proportion to power at every shading point: the light
// array's distribution (to its slots' rounding, < 1/16N per light), which it draws without a walk.
// Issue 24, fourth round: there the two gave the same relMSE to 4 digits and the BVH only cost
// time.
bool boundsCannotTellLightsApart(LightList lights) {
  std::optional<LightBounds> first;
  for (const Light* light : lights) {
    const std::optional<LightBounds> b = light->bounds();
    if (!b) return false;
    if (!first) first = b;
    if (b->lo != first->lo || b->hi != first->hi || b->w != first->w ||
        b->cosThetaO != first->cosThetaO || b->cosThetaE != first->cosThetaE ||
        b->twoSided != first->twoSided || b->normalTilt != first->normalTilt)
      return false;
  }
  return first.has_value();
}

std::unique_ptr<LightSampler> makeBvh(LightList lights) {
  if (boundsCannotTellLightsApart(lights)) return std::make_unique<LightArray>(lights);
  return std::make_unique<LightBvh>(lights);
}
}  // namespace

const std::vector<LightSamplerInfo>& lightSamplerInfos() {
  static const std::vector<LightSamplerInfo> all = {
      {"bvh",
       "a light BVH: probability by each node's importance at the shading point, weighed by a "
       "glossy BSDF's lobe (Conty & Kulla 2018); where all lights share one bound (one quad's "
       "triangles), the power array, whose distribution that is",
       makeBvh},
      {"power",
       "the light array: probability proportional to power (area x luminance; with "
       "--light-visibility, times the share of it that gets away from the light)",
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
