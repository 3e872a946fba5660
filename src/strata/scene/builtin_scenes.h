// The scenes compiled into the binary: every file under scenes/, embedded at build time by
// cmake/EmbedScenes.cmake. A built-in scene NAME is the folder scenes/NAME/ with its scene.json.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace strata {

struct EmbeddedFile {
  std::string_view path;  // relative to scenes/, e.g. "cornell-box/scene.json"
  std::string_view content;
};

std::span<const EmbeddedFile> embeddedSceneFiles();

// Names of the built-in scenes, sorted.
std::vector<std::string> builtinSceneNames();
// "NAME/scene.json" for a built-in NAME.
std::string builtinScenePath(const std::string& name);

}  // namespace strata
