// glTF 2.0 scenes (.gltf with its .bin and images, or binary .glb), read with tinygltf (the only
// file that includes it: gltf_scene.cpp). What is read (docs/scene-format.md, "glTF"):
// - the default scene's node hierarchy, with matrix or TRS transforms; triangle primitives
//   (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN; indexed or not) with POSITION, NORMAL, TEXCOORD_0,
//   TANGENT and COLOR_0 (× base colour); other primitive modes are skipped with a warning;
// - skins and animations are ignored with a warning (skinned meshes in their bind pose);
// - materials: metallic-roughness (materials/metallic_roughness.h) with its base colour,
//   metallic-roughness, normal and emissive textures, KHR_materials_emissive_strength, alpha mode
//   MASK (and BLEND, as MASK at 0.5, with a warning), KHR_materials_transmission +
//   KHR_materials_ior as the smooth dielectric;
// - KHR_lights_punctual point, spot and directional lights (lights/punctual_light.h);
// - the first perspective camera in node order, when the caller wants one (orthographic ones
//   warn).
// Every problem is an InputError naming the file and the place (nodes[2].matrix,
// accessors[5], meshes[0].primitives[1].indices); nothing unchecked reaches the renderer.
#pragma once

#include <optional>
#include <string>

#include "strata/scene/file_source.h"
#include "strata/scene/scene.h"

namespace strata {

struct GltfCamera {
  CameraDesc camera;
  float aspect = 0;  // width / height, when the file gives one
};

// Appends the glTF `content` of the file at `path` to `scene`: its triangles, materials, textures
// and punctual lights; buffers and images it names are read through `files`. Returns the first
// perspective camera, if any.
std::optional<GltfCamera> appendGltf(const FileSource& files, const std::string& path,
                                     const std::string& content, Scene& scene);

}  // namespace strata
