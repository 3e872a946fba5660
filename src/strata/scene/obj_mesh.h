// OBJ/MTL meshes, read with tinyobjloader (the only file that includes it: obj_mesh.cpp).
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "strata/scene/file_source.h"
#include "strata/scene/scene.h"

namespace strata {

// Maps an OBJ material name (usemtl) to a scene material index: scene materials first, then the
// OBJ's own MTL definitions (which the callback may add to the scene). nullopt: unknown.
struct ObjMaterialResolver {
  std::function<std::optional<uint32_t>(const std::string& name)> fromScene;
  std::function<uint32_t(const Material& fromMtl)> addMtlMaterial;
};

// Appends the triangles of the OBJ text `content` (read from `path`; MTL files are read through
// `files` relative to it) to scene.mesh. `overrideMaterial`, when set,
// is used for every face. Quads and n-gons are fan-triangulated. Zero-area faces and faces with a
// non-finite vertex or one beyond kMaxCoordinate (scene.h) are
// skipped and counted in scene.skippedDegenerateTriangles.
void appendObjMesh(const FileSource& files, const std::string& path, const std::string& content,
                   std::optional<uint32_t> overrideMaterial, const ObjMaterialResolver& resolver,
                   Scene& scene);

}  // namespace strata
