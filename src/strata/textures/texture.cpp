#include "strata/textures/texture.h"

#include <algorithm>
#include <cmath>

#include "strata/core/error.h"

namespace strata {

namespace {
// The texel index an integer coordinate maps to under a wrap mode (i may be −1 or n at the
// borders of the bilinear footprint, or anywhere for repeating uv).
int wrapIndex(int64_t i, int n, TextureWrap wrap) {
  switch (wrap) {
    case TextureWrap::ClampToEdge:
      return int(std::clamp<int64_t>(i, 0, n - 1));
    case TextureWrap::MirroredRepeat: {
      const int64_t period = 2 * int64_t(n);
      int64_t m = i % period;
      if (m < 0) m += period;
      return int(m < n ? m : period - 1 - m);
    }
    case TextureWrap::Repeat:
      break;
  }
  int64_t m = i % n;
  return int(m < 0 ? m + n : m);
}

// Non-finite or huge uv would overflow the integer texel coordinates: such a lookup reads the
// texel at the origin (a broken mesh must not crash the renderer).
bool usable(float x) { return std::isfinite(x) && std::fabs(x) < 1e9f; }
}  // namespace

Texture::Texture(TextureImage image, TextureWrap wrapU, TextureWrap wrapV)
    : image_(std::move(image)), wrapU_(wrapU), wrapV_(wrapV) {}

Texture Texture::constant(const Rgba& value) {
  return Texture(TextureImage{1, 1, {value}}, TextureWrap::Repeat, TextureWrap::Repeat);
}

Rgba Texture::lookup(Point2 uv) const {
  if (!usable(uv.x) || !usable(uv.y)) return texel(0, 0);
  const double x = double(uv.x) * image_.width - 0.5, y = double(uv.y) * image_.height - 0.5;
  const double x0 = std::floor(x), y0 = std::floor(y);
  const float fx = float(x - x0), fy = float(y - y0);
  const int xa = wrapIndex(int64_t(x0), image_.width, wrapU_);
  const int xb = wrapIndex(int64_t(x0) + 1, image_.width, wrapU_);
  const int ya = wrapIndex(int64_t(y0), image_.height, wrapV_);
  const int yb = wrapIndex(int64_t(y0) + 1, image_.height, wrapV_);
  auto blend = [](const Rgba& a, const Rgba& b, float t) {
    return Rgba{a.rgb * (1 - t) + b.rgb * t, a.a * (1 - t) + b.a * t};
  };
  return blend(blend(texel(xa, ya), texel(xb, ya), fx), blend(texel(xa, yb), texel(xb, yb), fx),
               fy);
}

TextureImage decodeTexture(std::span<const unsigned char> bytes, const std::string& name,
                           bool srgb) {
  constexpr unsigned char kExrMagic[4] = {0x76, 0x2f, 0x31, 0x01};
  if (bytes.size() >= 4 && std::equal(kExrMagic, kExrMagic + 4, bytes.begin()))
    return decodeExrImage(bytes, name);
  return decodeStbImage(bytes, name, srgb);
}

float srgbToLinear(float v) {
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

float linearToSrgb(float v) {
  v = std::clamp(std::isfinite(v) ? v : 0.0f, 0.0f, 1.0f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

}  // namespace strata
