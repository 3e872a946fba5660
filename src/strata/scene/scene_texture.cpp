#include "strata/scene/scene_texture.h"

#include <algorithm>
#include <cmath>

#include "strata/core/error.h"
#include "strata/core/parameter_reader.h"

namespace strata {

TextureImage decodeSceneTexture(std::span<const unsigned char> bytes, const std::string& name,
                                bool srgb, bool bounded, int64_t& texelsSoFar) {
  TextureImage decoded = decodeTexture(bytes, name, srgb);
  texelsSoFar += int64_t(decoded.width) * decoded.height;
  if (texelsSoFar > kMaxSceneTexels)
    throw InputError(
        name, "",
        "the model's textures exceed " + std::to_string(kMaxSceneTexels) + " texels together");
  for (size_t i = 0; i < decoded.texels.size(); ++i) {
    Rgba& t = decoded.texels[i];
    if (!(isFinite(t.rgb) && std::isfinite(t.a) && minComponent(t.rgb) >= 0 && t.a >= 0 &&
          maxComponent(t.rgb) <= kMaxSceneValue))
      throw InputError(name, "",
                       "texel (" + std::to_string(i % size_t(decoded.width)) + ", " +
                           std::to_string(i / size_t(decoded.width)) +
                           ") is negative, not finite or beyond 1e30");
    if (bounded) t.rgb = min(t.rgb, Color(1.0f));
    t.a = std::min(t.a, 1.0f);
  }
  return decoded;
}

}  // namespace strata
