#include "strata/samplers/registry.h"

#include <stdexcept>
#include <utility>

namespace strata {

namespace {
template <size_t... I>
std::vector<SamplerInfo> infos(std::index_sequence<I...>) {
  return {SamplerInfo{std::variant_alternative_t<I, AnySampler>::kName,
                      std::variant_alternative_t<I, AnySampler>::kDescription,
                      std::variant_alternative_t<I, AnySampler>::kFixedSpp,
                      std::variant_alternative_t<I, AnySampler>::kBiased,
                      &std::variant_alternative_t<I, AnySampler>::configProblem}...};
}

template <size_t I = 0>
AnySampler make(std::string_view name, const SamplerConfig& config) {
  if constexpr (I == std::variant_size_v<AnySampler>) {
    throw std::invalid_argument("unknown sampler " + std::string(name));
  } else {
    using S = std::variant_alternative_t<I, AnySampler>;
    if (name == S::kName) return AnySampler(std::in_place_index<I>, config);
    return make<I + 1>(name, config);
  }
}
}  // namespace

const std::vector<SamplerInfo>& samplerInfos() {
  static const std::vector<SamplerInfo> all =
      infos(std::make_index_sequence<std::variant_size_v<AnySampler>>());
  return all;
}

bool isSamplerName(std::string_view name) {
  for (const SamplerInfo& info : samplerInfos())
    if (info.name == name) return true;
  return false;
}

bool samplerNeedsFixedSpp(std::string_view name) {
  for (const SamplerInfo& info : samplerInfos())
    if (info.name == name) return info.fixedSpp;
  return false;
}

std::optional<std::string> samplerConfigProblem(std::string_view name,
                                                const SamplerConfig& config) {
  for (const SamplerInfo& info : samplerInfos())
    if (info.name == name) return info.configProblem(config);
  return std::nullopt;
}

AnySampler makeSampler(std::string_view name, const SamplerConfig& config) {
  return make(name, config);
}

}  // namespace strata
