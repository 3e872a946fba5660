// Every sampler type, and the choice of one by name at run time (`--sampler`, render.sampler).
// Adding a sampler: its header, one entry in AnySampler below, its test.
#pragma once

#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "strata/samplers/independent_sampler.h"
#include "strata/samplers/sobol_sampler.h"
#include "strata/samplers/stratified_sampler.h"
#include "strata/samplers/zsobol_sampler.h"

namespace strata {

using AnySampler = std::variant<IndependentSampler, StratifiedSampler, UnpaddedStratifiedSampler,
                                SobolSampler, ZSobolSampler>;

struct SamplerInfo {
  std::string_view name, description;
  bool fixedSpp;  // its numbers depend on the spp (see SamplerConfig)
  bool biased;    // on purpose: a teaching example (see SamplerConfig)
  // Why the sampler cannot render with a configuration (spp, resolution), if it cannot.
  std::optional<std::string> (*configProblem)(const SamplerConfig& config);
};

// In the order of AnySampler; the first is the default.
const std::vector<SamplerInfo>& samplerInfos();
bool isSamplerName(std::string_view name);
// Whether the sampler called `name` needs its spp fixed in advance (false for unknown names).
bool samplerNeedsFixedSpp(std::string_view name);
// Why the sampler called `name` cannot render with `config`, if it cannot.
std::optional<std::string> samplerConfigProblem(std::string_view name, const SamplerConfig& config);

// The sampler called `name` (which must be one of samplerInfos()), configured for a render.
AnySampler makeSampler(std::string_view name, const SamplerConfig& config);

}  // namespace strata
