#include "strata/scene/builtin_scenes.h"

#include <algorithm>

namespace strata {

std::vector<std::string> builtinSceneNames() {
  std::vector<std::string> names;
  constexpr std::string_view kSceneFile = "/scene.json";
  for (const EmbeddedFile& file : embeddedSceneFiles()) {
    const std::string_view p = file.path;
    if (p.size() > kSceneFile.size() && p.ends_with(kSceneFile) &&
        p.find('/') == p.size() - kSceneFile.size())
      names.emplace_back(p.substr(0, p.size() - kSceneFile.size()));
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string builtinScenePath(const std::string& name) { return name + "/scene.json"; }

}  // namespace strata
