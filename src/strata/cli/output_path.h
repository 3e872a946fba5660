// Output paths are checked before any work, so a typo in a path never costs a render or a study.
#pragma once

#include <string>
#include <vector>

namespace strata {

// Throws InputError naming the path unless its directory exists, a file can be created in it, it
// is not itself a directory, and its extension is one of `extensions` (when any are given).
void checkOutputPath(const std::string& path, const std::vector<std::string>& extensions = {});

// The image formats strata writes: .exr, .png, .pfm.
inline const std::vector<std::string> kImageExtensions = {".exr", ".png", ".pfm"};

}  // namespace strata
