// stb_image_write behind one file: 8-bit sRGB PNG for looking at, clamped to [0, 1].
#include <stb/stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "strata/core/atomic_file.h"
#include "strata/core/error.h"
#include "strata/image/image.h"

namespace strata {

namespace {
// The sRGB transfer function (IEC 61966-2-1).
float linearToSrgb(float v) {
  v = std::clamp(std::isfinite(v) ? v : 0.0f, 0.0f, 1.0f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}
}  // namespace

void writePng(const Image& image, const std::string& path) {
  std::vector<uint8_t> bytes(image.rgb.size());
  for (size_t i = 0; i < bytes.size(); ++i)
    bytes[i] = static_cast<uint8_t>(std::lround(255.0f * linearToSrgb(image.rgb[i])));
  writeAtomically(path, [&](const std::string& temp) {
    if (!stbi_write_png(temp.c_str(), image.width, image.height, 3, bytes.data(), image.width * 3))
      throw InputError(path, "", "cannot write PNG");
  });
}

}  // namespace strata
