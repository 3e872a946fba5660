// pbrt-v4 scene files (.pbrt): `strata render scene.pbrt` renders one with its camera, film and
// sample count. What is read, approximated and refused is docs/scene-format.md's "pbrt-v4" table;
// in short:
// - the whole syntax (scene/pbrt_tokenizer.h), Include and Import (relative to the main file's
//   directory, as pbrt-v4 resolves every relative path), every transform directive and
//   TransformBegin/End, AttributeBegin/End, Attribute, CoordinateSystem/CoordSysTransform,
//   ReverseOrientation, named materials and textures, ObjectBegin/End/ObjectInstance (flattened:
//   each instance's triangles are copied into the one mesh);
// - pbrt's left-handed camera space: a file without pbrt-v4's `Scale -1 1 1` idiom renders
//   mirrored, as pbrt renders it (CameraDesc::mirrored); fov applies to the shorter image axis;
// - shapes, materials, textures and lights mapped onto strata's kinds, each approximation and
//   each parameter not read warned once (FILE: line L, column C: …), refusals as InputError.
#pragma once

#include <string>

#include "strata/scene/file_source.h"
#include "strata/scene/scene.h"

namespace strata {

bool isPbrtPath(const std::string& path);

// Reads the pbrt-v4 file at `path` (and the files it includes) through `files`.
Scene loadPbrtScene(const FileSource& files, const std::string& path);

}  // namespace strata
