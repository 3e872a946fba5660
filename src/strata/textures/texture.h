// Image textures: linear RGBA float texels, bilinearly filtered, with glTF's wrap modes.
//
// Coordinates follow glTF: (0, 0) is the top-left corner of the image (row 0), u to the right,
// v down; texel (x, y) has its centre at ((x + ½)/w, (y + ½)/h). Bilinear filtering blends the
// four texel centres around uv; each axis wraps by its own mode (repeat, mirrored repeat, clamp
// to edge). Memory: 16 bytes per texel (four floats), whatever the file's format — the simple
// layout, chosen over 8-bit storage so HDR maps and sRGB-decoded colours share one path.
//
// Decoding (decodeTexture): PNG and JPEG (8 or 16 bit) and Radiance .hdr through stb_image
// (image/stb_codecs.cpp), OpenEXR through image/exr.cpp. `srgb` converts the colour channels of
// 8/16-bit images from sRGB to linear (colour textures: base colour, emission); data textures
// (metallic-roughness, normals, alpha) and float formats are taken as they are.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "strata/core/vec.h"

namespace strata {

struct Rgba {
  Color rgb{0.0f};
  float a = 1;
};

enum class TextureWrap { Repeat, MirroredRepeat, ClampToEdge };

// Decoded texels, row 0 at the top. Limits are checked before allocation (kMaxTextureTexels).
struct TextureImage {
  int width = 0, height = 0;
  std::vector<Rgba> texels;
};
inline constexpr int64_t kMaxTextureTexels = 1LL << 28;  // 4 GiB of float RGBA

// Throws InputError(name, "", why) for a format it cannot read, a broken file or an absurd size.
TextureImage decodeTexture(std::span<const unsigned char> bytes, const std::string& name,
                           bool srgb);
// The decoders behind it (one file per library).
TextureImage decodeStbImage(std::span<const unsigned char> bytes, const std::string& name,
                            bool srgb);
TextureImage decodeExrImage(std::span<const unsigned char> bytes, const std::string& name);

class Texture {
 public:
  Texture() = default;
  Texture(TextureImage image, TextureWrap wrapU, TextureWrap wrapV);
  // A 1×1 texture of one value (constant maps, tests).
  static Texture constant(const Rgba& value);

  int width() const { return image_.width; }
  int height() const { return image_.height; }
  const Rgba& texel(int x, int y) const { return image_.texels[size_t(y) * image_.width + x]; }
  Rgba lookup(Point2 uv) const;  // bilinear
  size_t memoryBytes() const { return image_.texels.size() * sizeof(Rgba); }

 private:
  TextureImage image_;
  TextureWrap wrapU_ = TextureWrap::Repeat, wrapV_ = TextureWrap::Repeat;
};

// A triangle's corner texture coordinates; without the mesh's own, pbrt's default.
using CornerUvs = std::array<Point2, 3>;
inline constexpr CornerUvs kDefaultCornerUvs = {Point2{0, 0}, Point2{1, 0}, Point2{1, 1}};
// The uv at barycentrics (b1, b2) of corners 1 and 2: what SurfaceInteraction, the alpha test and
// textured lights all evaluate, so they agree to the bit.
inline Point2 interpolateUv(const CornerUvs& c, float b1, float b2) {
  const float b0 = 1.0f - b1 - b2;
  return {c[0].x * b0 + c[1].x * b1 + c[2].x * b2, c[0].y * b0 + c[1].y * b1 + c[2].y * b2};
}

// A surface point's texture coordinate sets, glTF's TEXCOORD_0 and TEXCOORD_1: each texture
// reference names the set it reads (UvTransform::texCoord). A surface with one set (OBJ, spheres,
// glTF primitives without TEXCOORD_1) gives it as both, so a texture on set 1 there reads set 0.
struct TexCoords {
  std::array<Point2, 2> set;
  TexCoords(Point2 uv0 = {0, 0}) : set{uv0, uv0} {}
  TexCoords(Point2 uv0, Point2 uv1) : set{uv0, uv1} {}
};
// A triangle's corner uvs of both sets (set 1 = set 0 without a second set), as TexCoords.
struct CornerTexCoords {
  std::array<CornerUvs, 2> set;
  bool twoSets = false;  // set 1 differs from set 0 (else only set 0 is interpolated)
  CornerTexCoords(const CornerUvs& uv0 = kDefaultCornerUvs) : set{uv0, uv0} {}
  CornerTexCoords(const CornerUvs& uv0, const CornerUvs& uv1) : set{uv0, uv1}, twoSets(true) {}
};
inline TexCoords interpolateTexCoords(const CornerTexCoords& c, float b1, float b2) {
  const Point2 uv0 = interpolateUv(c.set[0], b1, b2);
  return c.twoSets ? TexCoords(uv0, interpolateUv(c.set[1], b1, b2)) : TexCoords(uv0);
}

// The sRGB transfer function and its inverse (IEC 61966-2-1).
float srgbToLinear(float v);
float linearToSrgb(float v);

}  // namespace strata
