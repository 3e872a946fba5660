// OBJ/MTL texture maps (issue 21): read with the texture code glTF uses, relative to the MTL, with
// OBJ's vt origin at the image's bottom-left.
#include "strata/scene/obj_mesh.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <limits>
#include <string>

#include "strata/geometry/accel.h"
#include "strata/geometry/interaction.h"
#include "strata/image/image.h"
#include "strata/scene/loader.h"
#include "tests/support/render.h"

namespace strata {
namespace {

// A 3 × 2 quad in z = 0 facing +z, vt = (x / 3, y / 2): vt (0, 0) at its corner (0, 0), the
// bottom-left of the film of a camera at z = 2 whose 12 × 8 pixels cover it exactly; under a
// constant white sky. Its MTL (in a sub-folder, so that image paths are seen to be relative to
// the MTL, not the OBJ) adds `maps` to a white diffuse material.
std::string writeQuadScene(const std::string& dir, const std::string& maps) {
  std::filesystem::create_directories(dir + "/mtl");
  test::writeFile(dir + "/scene.json", R"({
    "camera": {"type": "perspective", "position": [1.5, 1, 2], "look_at": [1.5, 1, 0],
               "up": [0, 1, 0], "fov_y": 53.13010235415598},
    "film": {"width": 12, "height": 8}, "render": {"spp": 4, "max_depth": 2},
    "environment": {"radiance": [1, 1, 1]},
    "shapes": [{"type": "obj", "file": "quad.obj"}]})");
  test::writeFile(dir + "/quad.obj",
                  "mtllib mtl/quad.mtl\nv 0 0 0\nv 3 0 0\nv 3 2 0\nv 0 2 0\n"
                  "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl white\nf 1/1 2/2 3/3 4/4\n");
  test::writeFile(dir + "/mtl/quad.mtl", "newmtl white\nKd 1 1 1\n" + maps);
  return dir + "/scene.json";
}

// 3 × 2 blocks of 4 × 4 texels, channels 0 or 1 (exact through sRGB); block (bx, by) counts from
// the image's top-left.
const Color kBlocks[6] = {Color(1, 0, 0), Color(0, 1, 0), Color(0, 0, 1),
                          Color(1, 1, 0), Color(0, 1, 1), Color(1, 0, 1)};
void writeBlocksPng(const std::string& path, const std::function<Color(int block)>& colour) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  Image image{12, 8, std::vector<float>(12 * 8 * 3), {}, {}, {}};
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 12; ++x)
      for (int c = 0; c < 3; ++c)
        image.rgb[size_t(3 * (y * 12 + x) + c)] = colour((y / 4) * 3 + x / 4)[c];
  writePng(image, path);
}

// Renders direct view: bsdf directions (cosine) without NEE or roulette, so every sample of a
// diffuse point under the white sky is its albedo, A/π · cos ÷ (cos/π), and a cut-out point shows
// the sky, 1. Checks the pixels whose footprint bilinear filtering gives one block's texels alone
// (the middle two of each block's four columns and rows) against `expected(block)`, to the few
// float roundings of that quotient and the film's mean.
void expectBlocks(const std::string& scenePath, const std::function<Color(int block)>& expected) {
  const Scene scene = loadSceneByPathOrName(scenePath);
  Settings settings = test::presetSettings(scene, "bsdf");
  settings.russianRoulette = false;
  const Film film = test::renderScene(scene, settings, 4).film;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 12; ++x) {
      if (x % 4 == 0 || x % 4 == 3 || y % 4 == 0 || y % 4 == 3) continue;
      const Color e = expected((y / 4) * 3 + x / 4);
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(film.at(x, y).mean[c], e[c], 8 * std::numeric_limits<float>::epsilon())
            << x << ", " << y << ", channel " << c;
    }
}

// map_Kd: the texel the image has at its top-left lands at vt (0, 1), the quad's top-left (a
// reader that did not flip v would show the blocks upside down).
TEST(ObjMtl, MapKdTexelsLandWhereVtSays) {
  const std::string dir = test::makeTempDir();
  writeBlocksPng(dir + "/mtl/blocks.png", [](int b) { return kBlocks[b]; });
  expectBlocks(writeQuadScene(dir, "map_Kd blocks.png\n"), [](int b) { return kBlocks[b]; });
}

// map_d: a grey coverage map cuts out where it is below ½ (the sky shows there), also flipped.
TEST(ObjMtl, MapDCutsOutWhereTheCoverageIsBelowOneHalf) {
  const std::string dir = test::makeTempDir();
  writeBlocksPng(dir + "/mtl/blocks.png", [](int b) { return kBlocks[b]; });
  writeBlocksPng(dir + "/mtl/cover.png", [](int b) { return Color(b == 1 || b == 5 ? 0.f : 1.f); });
  expectBlocks(writeQuadScene(dir, "map_Kd blocks.png\nmap_d cover.png\n"),
               [](int b) { return b == 1 || b == 5 ? Color(1.0f) : kBlocks[b]; });
}

// A coloured bump image is a tangent-space normal map (scaled by -bm); a grey one is a height
// map (ObjMtl.GreyBumpIsAHeightMapAndTiltsTheNormalByItsSlope); map_Kd on a glossy material and
// statements strata does not read warn (once per keyword, naming the MTL and the first line).
TEST(ObjMtl, BumpMapsAndUnreadStatementsWarn) {
  const std::string dir = test::makeTempDir();
  writeBlocksPng(dir + "/mtl/normal.png", [](int) { return Color(0.5f, 0.5f, 1.0f); });
  writeBlocksPng(dir + "/mtl/height.png", [](int b) { return Color(b / 5.0f); });
  Scene scene = loadSceneByPathOrName(writeQuadScene(dir, "map_Bump -bm 0.5 normal.png\n"));
  ASSERT_EQ(scene.materials.size(), 1u);
  EXPECT_NE(scene.materials[0].textures.normal, MaterialTextures::kNone);
  EXPECT_EQ(scene.materials[0].textures.normalScale, 0.5f);
  EXPECT_TRUE(scene.warnings.empty());

  scene = loadSceneByPathOrName(writeQuadScene(
      dir,
      "Ka 0 0 0\nbump height.png\nKa 1 1 1\nTf 1 1 1\nKs 0.5 0.5 0.5\nmap_Kd normal.png\n"
      "newmtl other\nmap_Kd normal.png\n"));
  EXPECT_EQ(scene.materials[0].textures.normal, MaterialTextures::kNone);
  EXPECT_NE(scene.materials[0].textures.bump, MaterialTextures::kNone);
  std::string all;
  for (const std::string& w : scene.warnings) all += w + "\n";
  EXPECT_EQ(scene.warnings.size(), 3u) << all;
  const std::string mtl = dir + "/mtl/quad.mtl";
  EXPECT_NE(all.find(mtl + ": line 3: 'Ka' is not read"), std::string::npos) << all;
  EXPECT_NE(all.find(mtl + ": line 6: 'Tf' is not read"), std::string::npos) << all;
  EXPECT_EQ(all.find("bump"), std::string::npos) << all;
  EXPECT_NE(all.find(mtl + ": newmtl white, line 8: map_Kd is ignored (only diffuse materials"),
            std::string::npos)
      << all;
}

// A grey bump map is a height map: a linear ramp h = u (texel x holds its centre's u,
// (x + ½) / 12, which bilinear filtering interpolates exactly between the first and last centres)
// with -bm 0.5 displaces the quad by d = u / 2 along +z. The quad has ∂p/∂u = (3, 0, 0) and
// ∂p/∂v = (0, 2, 0), so ∂p'/∂u = (3, 0, ½) and the bumped normal is (3, 0, ½) × (0, 2, 0)
// normalised, (−1, 0, 6) / √37, wherever the ramp is linear; a flat height leaves +z.
TEST(ObjMtl, GreyBumpIsAHeightMapAndTiltsTheNormalByItsSlope) {
  const std::string dir = test::makeTempDir();
  std::filesystem::create_directories(dir + "/mtl");
  Image ramp{12, 8, std::vector<float>(12 * 8 * 3), {}, {}, {}};
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 12; ++x)
      for (int c = 0; c < 3; ++c) ramp.rgb[size_t(3 * (y * 12 + x) + c)] = (x + 0.5f) / 12;
  writeExr(ramp, dir + "/mtl/ramp.exr");
  const Scene scene = loadSceneByPathOrName(writeQuadScene(dir, "bump -bm 0.5 ramp.exr\n"));
  EXPECT_TRUE(scene.warnings.empty());
  ASSERT_NE(scene.materials[0].textures.bump, MaterialTextures::kNone);
  const Accel accel(scene);
  const Vec3 expected = normalize(Vec3(-1, 0, 6));
  for (const Vec3 at : {Vec3(0.4f, 0.3f, 0), Vec3(1.5f, 1, 0), Vec3(2.6f, 1.9f, 0)}) {
    const Ray down{at + Vec3(0, 0, 1), Vec3(0, 0, -1)};
    Hit hit;
    ASSERT_TRUE(accel.intersect(down, hit));
    const SurfaceInteraction s = makeSurfaceInteraction(scene, down, hit);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.ns[k], expected[k], 1e-5f) << at.x << " " << k;
  }
  // A flat height (every texel ½) has slope 0: the normal stays the geometric one.
  for (float& v : ramp.rgb) v = 0.5f;
  writeExr(ramp, dir + "/mtl/flat.exr");
  const Scene flat = loadSceneByPathOrName(writeQuadScene(dir, "bump -bm 0.5 flat.exr\n"));
  const Accel flatAccel(flat);
  const Ray down{Vec3(1.5f, 1, 1), Vec3(0, 0, -1)};
  Hit hit;
  ASSERT_TRUE(flatAccel.intersect(down, hit));
  EXPECT_EQ(makeSurfaceInteraction(flat, down, hit).ns, Vec3(0, 0, 1));
}

}  // namespace
}  // namespace strata
