// techniqueFlags is parseTechniqueFlags' inverse: the viewer's title and `strata view`'s
// "reached" line name a technique by flags that render it offline.
#include "strata/cli/technique_options.h"

#include <gtest/gtest.h>

#include "strata/scene/loader.h"

namespace strata {
namespace {

std::vector<std::pair<std::string, std::string>> described(const Settings& s) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const SettingValue& v : describeSettings(s))
    out.emplace_back(std::string(v.name),
                     std::visit(
                         [](const auto& x) {
                           if constexpr (std::is_same_v<std::decay_t<decltype(x)>, std::string>)
                             return x;
                           else
                             return std::to_string(x);
                         },
                         v.value));
  return out;
}

TEST(TechniqueOptions, FlagsParseBackIntoTheSameTechnique) {
  const Scene scene = loadSceneByPathOrName("cornell-box");
  // Every switch away from the mis preset's value, then the flags of the other polarity.
  TechniqueArgs all;
  all.integrator = "nee";
  all.sampler = "independent";
  all.lightSelect = "ris";
  all.risSource = "power";
  all.maxDepth = 3;
  all.risCandidates = 5;
  all.risWeight = RisWeight::SlideNormalized;
  all.noRussianRoulette = true;
  all.nee = true;
  all.mis = MisMode::Power;
  all.directions = DirectionSampling::Uniform;
  all.triangleSampling = TriangleSampling::Spherical;
  all.envSampling = EnvironmentSampling::Uniform;
  all.guiding = true;
  all.guideSelection = GuideSelection::Half;
  TechniqueArgs other;
  other.noNee = true;
  other.russianRoulette = true;
  other.noGuiding = true;
  for (const TechniqueArgs& t : {all, other, TechniqueArgs{}}) {
    const std::vector<std::string> flags = techniqueFlags(t);
    TechniqueArgs parsed;
    parseTechniqueFlags(flags, parsed, "test");
    EXPECT_EQ(techniqueFlags(parsed), flags) << flagsLabel(flags);
    EXPECT_EQ(described(withTechnique(scene, parsed)), described(withTechnique(scene, t)))
        << flagsLabel(flags);
  }
  // The comparison resolves: the two techniques above are not the same.
  EXPECT_NE(described(withTechnique(scene, all)), described(withTechnique(scene, other)));
}

}  // namespace
}  // namespace strata
