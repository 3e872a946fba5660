// An image file a scene's material refers to (glTF's images, MTL's texture maps), decoded and
// checked once for every loader: the texels a material multiplies by must be finite and
// non-negative.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "strata/textures/texture.h"

namespace strata {

// All textures of one model file together: 2^28 texels = 4 GiB of float RGBA.
inline constexpr int64_t kMaxSceneTexels = int64_t(1) << 28;

// Decodes `bytes` (decodeTexture; `srgb` for colour maps) and adds its texels to `texelsSoFar`,
// the model file's running count, refusing beyond kMaxSceneTexels. `bounded`: the texture scales
// a reflectance or a factor in [0, 1] (everything but emission), so its texels are clamped to 1
// (HDR or EXR data could hold more). Errors name `name`.
TextureImage decodeSceneTexture(std::span<const unsigned char> bytes, const std::string& name,
                                bool srgb, bool bounded, int64_t& texelsSoFar);

}  // namespace strata
