#include "strata/render/settings.h"

namespace strata {

std::vector<SettingValue> describeSettings(const Settings& s) {
  auto str = [](std::string_view v) { return std::string(v); };
  return {
      {"width", int64_t(s.width)},
      {"height", int64_t(s.height)},
      {"spp", int64_t(s.spp)},
      {"seed", s.seed},
      {"sampler", s.sampler},
      {"integrator", s.integrator},
      {"max_depth", int64_t(s.maxDepth)},
      {"directions", str(nameOf(kDirectionSamplingNames, s.directions))},
      {"nee", s.nee},
      {"mis", str(nameOf(kMisModeNames, s.mis))},
      {"light_select", s.lightSelect},
      {"triangle_sampling", str(nameOf(kTriangleSamplingNames, s.triangleSampling))},
      {"rr", s.russianRoulette},
  };
}

std::vector<std::string_view> ineffectiveSettings(const Settings& s) {
  // Light selection, triangle sampling and the MIS heuristic only act on NEE's shadow rays and on
  // the weights of the light hits NEE competes with.
  if (!s.nee) return {"mis", "light_select", "triangle_sampling"};
  return {};
}

}  // namespace strata
