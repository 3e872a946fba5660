// PLY meshes (Greg Turk's polygon file format, as pbrt-v4's plymesh reads it): ASCII, binary
// little- and big-endian, gzip-compressed or not (zlib, this file's only user). Read: the vertex
// element's x y z, nx ny nz and u v (or s t, texture_u texture_v, texture_s texture_t), the face
// element's vertex_indices (or vertex_index) lists; every other element and property is read
// past. Faces of three corners are triangles, of four quads (pbrt-v4 makes them bilinear
// patches); others are skipped and counted, as pbrt-v4 skips them. Checked: the header, every
// count against the bytes there are (no allocation beyond the file's size), every index against
// the vertex count; an error is an InputError naming the file and "header line N", "line N"
// (ASCII data) or "byte N" (binary data).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "strata/core/vec.h"

namespace strata {

struct PlyMesh {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;  // empty, or one per position
  std::vector<Point2> uvs;    // empty, or one per position
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<std::array<uint32_t, 4>> quads;  // corners in the file's (cyclic) order
  size_t skippedFaces = 0;                     // faces of fewer than 3 or more than 4 corners
};

// `bytes`: the file as read (gzip'd when it starts with gzip's magic bytes 1f 8b); `path` names
// it in errors.
PlyMesh readPly(std::string_view bytes, const std::string& path);

}  // namespace strata
