#include "strata/settings/settings.h"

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
      {"light_visibility", s.lightVisibility},
      {"ris_source", s.risSource},
      {"ris_candidates", int64_t(s.risCandidates)},
      {"ris_weight", str(nameOf(kRisWeightNames, s.risWeight))},
      {"triangle_sampling", str(nameOf(kTriangleSamplingNames, s.triangleSampling))},
      {"env_sampling", str(nameOf(kEnvironmentSamplingNames, s.envSampling))},
      {"rr", s.russianRoulette},
      {"guiding", s.guiding},
      {"guide_selection", str(nameOf(kGuideSelectionNames, s.guideSelection))},
  };
}

std::vector<IneffectiveSetting> ineffectiveSettings(const Settings& s) {
  std::vector<IneffectiveSetting> none;
  // Light selection, triangle and environment sampling and the MIS heuristic only act on NEE's
  // shadow rays and on the weights of the light hits NEE competes with.
  constexpr std::string_view kWithoutNee = "without next event estimation";
  if (!s.nee)
    for (std::string_view name :
         {"mis", "light_select", "light_visibility", "triangle_sampling", "env_sampling"})
      none.push_back({name, kWithoutNee});
  const std::string& selector = s.lightSelect == kRisLightSelect ? s.risSource : s.lightSelect;
  if (s.nee && selector == "uniform")
    none.push_back({"light_visibility", "with uniform light selection (it weighs no power)"});
  if (!s.nee || s.lightSelect != kRisLightSelect)
    for (std::string_view name : {"ris_source", "ris_candidates", "ris_weight"})
      none.push_back({name, "without --light-select ris (and next event estimation)"});
  // Roulette starts at the third vertex (PathIntegrator::kRouletteDepth), which max_depth ≤ 2
  // never reaches.
  if (s.russianRoulette && s.maxDepth <= 2)
    none.push_back({"rr", "at max_depth 2 or less (roulette starts at the third vertex)"});
  // Guiding mixes into the continuation, which max_depth 0 never samples.
  if (s.guiding && s.maxDepth == 0)
    none.push_back({"guiding", "at max_depth 0 (no path continues)"});
  if (!s.guiding || s.maxDepth == 0)
    none.push_back({"guide_selection", "without --guiding (or at max_depth 0)"});
  return none;
}

}  // namespace strata
