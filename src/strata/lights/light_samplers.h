// Every light sampler, by name (`--light-select NAME`). Adding one: its file, one entry in
// light_samplers.cpp, its test.
#pragma once

#include <memory>
#include <string_view>
#include <vector>

#include "strata/lights/light_sampler.h"

namespace strata {

struct LightSamplerInfo {
  std::string_view name, description;
  std::unique_ptr<LightSampler> (*make)(LightList lights);
};

// The first is the default of the presets with NEE.
const std::vector<LightSamplerInfo>& lightSamplerInfos();
const LightSamplerInfo* findLightSampler(std::string_view name);

}  // namespace strata
