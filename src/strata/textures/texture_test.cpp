// Textures: bilinear filtering between texel centres, glTF's three wrap modes, sRGB decoding of
// colour (not alpha, not data), and decoding from PNG and EXR bytes.
#include "strata/textures/texture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "strata/core/error.h"
#include "strata/image/image.h"
#include "tests/support/render.h"

namespace strata {
namespace {

// A 4 × 1 ramp of values 0, 1, 2, 3 (texel centres at u = 1/8, 3/8, 5/8, 7/8).
Texture ramp(TextureWrap wrap) {
  TextureImage image{4, 1, {}};
  for (int x = 0; x < 4; ++x) image.texels.push_back({Color(float(x)), 1});
  return Texture(std::move(image), wrap, TextureWrap::ClampToEdge);
}

TEST(Texture, BilinearBlendsTexelCentres) {
  const Texture t = ramp(TextureWrap::ClampToEdge);
  EXPECT_FLOAT_EQ(t.lookup({1.0f / 8, 0.5f}).rgb.x, 0.0f);
  EXPECT_FLOAT_EQ(t.lookup({2.0f / 8, 0.5f}).rgb.x, 0.5f);
  EXPECT_FLOAT_EQ(t.lookup({5.0f / 8, 0.5f}).rgb.x, 2.0f);
  EXPECT_FLOAT_EQ(t.lookup({0.0f, 0.5f}).rgb.x, 0.0f);  // clamped at the edge
  EXPECT_FLOAT_EQ(t.lookup({1.0f, 0.5f}).rgb.x, 3.0f);
}

TEST(Texture, WrapModesFollowGltf) {
  // Repeat: u = 1 + 1/8 is texel 0 again; at u = 0 it blends texel 3 and texel 0.
  const Texture repeat = ramp(TextureWrap::Repeat);
  EXPECT_FLOAT_EQ(repeat.lookup({1.0f + 1.0f / 8, 0.5f}).rgb.x, 0.0f);
  EXPECT_FLOAT_EQ(repeat.lookup({0.0f, 0.5f}).rgb.x, 1.5f);
  EXPECT_FLOAT_EQ(repeat.lookup({-1.0f + 5.0f / 8, 0.5f}).rgb.x, 2.0f);
  // Mirrored repeat: [1, 2) reads the ramp backwards, so u = 1 + 1/8 is texel 3.
  const Texture mirrored = ramp(TextureWrap::MirroredRepeat);
  EXPECT_FLOAT_EQ(mirrored.lookup({1.0f + 1.0f / 8, 0.5f}).rgb.x, 3.0f);
  EXPECT_FLOAT_EQ(mirrored.lookup({1.0f, 0.5f}).rgb.x, 3.0f);
  EXPECT_FLOAT_EQ(mirrored.lookup({-1.0f / 8, 0.5f}).rgb.x, 0.0f);
  // Non-finite uv reads texel (0, 0) instead of overflowing.
  EXPECT_FLOAT_EQ(repeat.lookup({NAN, 0.5f}).rgb.x, 0.0f);
}

TEST(Texture, SrgbDecodesColourButNotAlphaOrData) {
  EXPECT_FLOAT_EQ(srgbToLinear(0.0f), 0.0f);
  EXPECT_FLOAT_EQ(srgbToLinear(1.0f), 1.0f);
  EXPECT_NEAR(srgbToLinear(0.5f), 0.21404f, 1e-5f);  // IEC 61966-2-1
  EXPECT_NEAR(linearToSrgb(srgbToLinear(0.3f)), 0.3f, 1e-6f);
  // The textured room's checker texture (scripts/make-gltf-scenes.py) holds 8-bit sRGB colours.
  const std::string dir = std::string(STRATA_SOURCE_DIR) + "/scenes/textured-room/";
  std::ifstream in(dir + "checker.png", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  ASSERT_FALSE(bytes.empty());
  const std::span<const unsigned char> span(reinterpret_cast<const unsigned char*>(bytes.data()),
                                            bytes.size());
  const TextureImage colour = decodeTexture(span, "checker.png", true);
  const TextureImage data = decodeTexture(span, "checker.png", false);
  ASSERT_EQ(colour.width, 64);
  // Texel (0, 0) is the dark tile (40, 45, 60).
  EXPECT_NEAR(data.texels[0].rgb.x, 40 / 255.0f, 1e-6f);
  EXPECT_NEAR(colour.texels[0].rgb.x, srgbToLinear(40 / 255.0f), 1e-6f);
  EXPECT_FLOAT_EQ(colour.texels[0].a, 1.0f);
}

TEST(Texture, DecodesExrFromMemory) {
  Image image;
  image.width = 2;
  image.height = 1;
  image.rgb = {0.25f, 2.0f, 1e4f, 0.0f, 0.5f, 1.0f};
  const std::string path = test::makeTempDir() + "/t.exr";
  writeExr(image, path);
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  const TextureImage t = decodeTexture(
      {reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()}, path, true);
  ASSERT_EQ(t.width, 2);
  EXPECT_EQ(t.texels[0].rgb, Color(0.25f, 2.0f, 1e4f));  // float data: never sRGB-decoded
  EXPECT_EQ(t.texels[1].rgb, Color(0.0f, 0.5f, 1.0f));
  EXPECT_EQ(t.texels[1].a, 1.0f);
  // Cut short, it is an error naming the file, not a crash.
  EXPECT_THROW(
      decodeTexture({reinterpret_cast<const unsigned char*>(bytes.data()), 40}, path, true),
      InputError);
}

}  // namespace
}  // namespace strata
