// Closed forms for the constant environment light and for smooth shading normals.
//
// A convex diffuse object under a uniform sky Le, with nothing else in the scene, reflects
// L = albedo · Le at every point and for every max_depth ≥ 1: its upper hemisphere sees only sky
// (irradiance π Le), and no scattered ray meets the object again. A pixel that misses it sees Le.
// With vertex normals tilted by β from a plane's geometric normal, only the part of the shading
// hemisphere above the plane is lit (the light-leak rule, geometry/interaction.h), and the
// cosine-weighted sky over that lune is the isotropic-sky formula of tilted surfaces:
// ∫ cos θ_s dω = π (1 + cos β) / 2, so L = albedo · Le · (1 + cos β) / 2.
// Every preset must agree (z-test on the measured variances); on the untilted plane and the sphere
// cosine-weighted sky sampling of a diffuse surface has no variance at all, so nee and mis hit the
// value to float rounding there.
#include <gtest/gtest.h>

#include <cmath>

#include "strata/integrators/path_integrator.h"
#include "strata/settings/presets.h"
#include "strata/scene/loader.h"
#include "tests/support/render.h"
#include "tests/support/sky.h"

namespace strata {
namespace {

constexpr double kAlpha = 0.01;
const Color kSky(0.5f, 1.0f, 2.0f);
constexpr float kAlbedo = 0.6f;
const EnvironmentDesc kConstantSky(kSky);

Scene planeScene(std::optional<float> tilt) {
  return test::skyPlaneScene(kConstantSky, kAlbedo, tilt);
}
Scene sphereScene() { return test::skySphereScene(kConstantSky, kAlbedo); }

struct Case {
  const char* preset;
  int maxDepth;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.preset << " at max depth " << c.maxDepth; }

class ConstantSky : public testing::TestWithParam<Case> {};

// Checks every pixel (and channel) of a render against factor · sky, and that the test resolves a
// 1 % error in the image mean.
void expectEverywhere(const Scene& scene, double factor, const Case& c) {
  Settings settings = test::presetSettings(scene, c.preset);
  settings.maxDepth = c.maxDepth;
  const auto r = test::renderScene(scene, settings, 4096, 0, 3);
  const Color expected = kSky * float(factor);
  EXPECT_EQ(test::disagreementWithConstant(r.film, expected, kAlpha), "") << c.preset;
  EXPECT_TRUE(test::resolvesRelativeError(r.film, expected, 0.01, kAlpha))
      << "a 1 % error in the image mean would go unnoticed";
}

TEST_P(ConstantSky, DiffusePlaneReflectsAlbedoTimesSky) {
  expectEverywhere(planeScene(std::nullopt), kAlbedo, GetParam());
}

TEST_P(ConstantSky, DiffuseSphereReflectsAlbedoTimesSky) {
  expectEverywhere(sphereScene(), kAlbedo, GetParam());
}

TEST_P(ConstantSky, TiltedShadingNormalsSeeTheSkyAboveThePlaneOnly) {
  const float tilt = float(M_PI / 3);  // (1 + cos 60°) / 2 = 3/4
  expectEverywhere(planeScene(tilt), kAlbedo * (1 + std::cos(tilt)) / 2, GetParam());
}

// The same through the files a user writes: an OBJ with tilted `vn`, a scene with a sky.
TEST_P(ConstantSky, SmoothNormalsFromAnObjFile) {
  const std::string dir = test::makeTempDir();
  test::writeFile(dir + "/plane.obj",
                  "v -10 0 -10\nv 10 0 -10\nv 10 0 10\nv -10 0 10\n"
                  "vn 0.8660254 0.5 0\nf 1//1 3//1 2//1\nf 1//1 4//1 3//1\n");
  test::writeFile(dir + "/scene.json", R"({
    "camera": {"type": "perspective", "position": [0, 5, 0], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov_y": 30},
    "film": {"width": 8, "height": 8}, "render": {"spp": 1, "max_depth": 1},
    "environment": {"radiance": [0.5, 1, 2]},
    "materials": {"white": {"type": "diffuse", "albedo": [0.6, 0.6, 0.6]}},
    "shapes": [{"type": "obj", "file": "plane.obj", "material": "white"}]})");
  const Scene scene = loadSceneByPathOrName(dir + "/scene.json");
  ASSERT_TRUE(scene.mesh.hasNormals(0) && scene.mesh.hasNormals(1));
  expectEverywhere(scene, kAlbedo * 0.75, GetParam());  // (1 + cos 60°) / 2
}

INSTANTIATE_TEST_SUITE_P(Presets, ConstantSky,
                         testing::Values(Case{"reference", 1}, Case{"reference", 4},
                                         Case{"bsdf", 4}, Case{"nee", 1}, Case{"nee", 4},
                                         Case{"mis", 1}, Case{"mis", 4}),
                         [](const auto& info) {
                           return std::string(info.param.preset) + "_depth" +
                                  std::to_string(info.param.maxDepth);
                         });

// A camera ray that misses everything sees the sky itself.
TEST(ConstantSky, EscapedCameraRaysSeeTheSky) {
  Scene scene = test::skyScene(kConstantSky, kAlbedo);
  scene.camera = {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}, 40};
  const auto r = test::renderScene(scene, test::presetSettings(scene, "mis"), 4);
  for (int ch = 0; ch < 3; ++ch) EXPECT_EQ(r.film.at(3, 3).mean[ch], kSky[ch]);
}

// Vertex normals equal to the geometric normal change nothing, to the bit.
TEST(SmoothShading, NormalsEqualToTheFaceNormalChangeNothing) {
  const Settings settings = test::presetSettings(planeScene(std::nullopt), "reference");
  const auto flat = test::renderScene(planeScene(std::nullopt), settings, 16, 0, 5);
  const auto smooth = test::renderScene(planeScene(0.0f), settings, 16, 0, 5);
  EXPECT_EQ(flat.film.meanRgb(), smooth.film.meanRgb());
  const auto tilted = test::renderScene(planeScene(0.3f), settings, 16, 0, 5);
  EXPECT_NE(flat.film.meanRgb(), tilted.film.meanRgb());
}

}  // namespace
}  // namespace strata
