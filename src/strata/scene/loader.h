// Scene loading (format v1, docs/scene-format.md). Every problem in the input is an InputError
// naming the file and the place: a JSON path such as shapes[0].file, an OBJ line, a line:column.
#pragma once

#include <string>

#include "strata/scene/file_source.h"
#include "strata/scene/scene.h"

namespace strata {

// Loads a scene file through `files` (disk or embedded).
Scene loadScene(const FileSource& files, const std::string& path);

// A path to a scene file on disk, or the name of a built-in scene ("cornell-box").
Scene loadSceneByPathOrName(const std::string& pathOrName);

// Limits checked before anything is allocated (issue: absurd film sizes must not crash).
inline constexpr int kMaxFilmSide = 16384;
inline constexpr long long kMaxFilmPixels = 8192LL * 8192LL;
inline constexpr int kMaxSpp = 1 << 24;
inline constexpr int kMaxDepth = 1024;

}  // namespace strata
