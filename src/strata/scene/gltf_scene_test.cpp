// glTF loading: the Cornell box as glTF renders to the OBJ's image (block z-test), .glb and .gltf
// give the same scene, transforms, cameras and punctual lights land where glTF says, and the
// features textures drive — alpha masks, normal maps, emission textures — do what glTF means.
#include "strata/scene/gltf_scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <iterator>
#include <variant>

#include "strata/geometry/accel.h"
#include "strata/geometry/interaction.h"
#include "strata/image/image.h"
#include "strata/lab/statistics.h"
#include "strata/lights/triangle_light.h"
#include "strata/materials/textured.h"
#include "strata/scene/loader.h"
#include "tests/support/render.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

void expectNear(const Vec3& a, const Vec3& b) {
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], b[k], 1e-5f) << k;
}

// Both Cornell boxes under `mis` (independent samples, other seeds), 16 × 16 pixels in 4 × 4
// blocks: every block mean must agree within the Šidák threshold of α = 0.01 over all blocks,
// and a glTF whose light is 2 % dimmer must be rejected by the same test.
TEST(Gltf, TheCornellBoxAsGltfRendersTheObjImage) {
  Scene obj = loadSceneByPathOrName("cornell-box");
  Scene gltf = loadSceneByPathOrName("cornell-box-gltf");
  ASSERT_EQ(obj.mesh.size(), gltf.mesh.size());
  for (size_t i = 0; i < obj.mesh.size(); ++i)
    for (int k = 0; k < 3; ++k) ASSERT_EQ(obj.mesh.vertex(i, k), gltf.mesh.vertex(i, k)) << i;
  for (Scene* s : {&obj, &gltf}) {
    s->settings.width = s->settings.height = 16;
    s->settings.maxDepth = 6;
  }
  const int spp = 2048, block = 4;
  const Film reference = test::renderScene(obj, test::presetSettings(obj, "mis"), spp, 0, 1).film;
  auto worst = [&](const Scene& scene) {
    const Film film = test::renderScene(scene, test::presetSettings(scene, "mis"), spp, 0, 2).film;
    const BlockZTest z = blockZTest(film, reference, block);
    return std::pair{std::fabs(z.worstZ), z.comparisons};
  };
  const auto [honest, comparisons] = worst(gltf);
  const double threshold = test::zThreshold(0.01, 2 * comparisons);
  EXPECT_LT(honest, threshold);
  Scene dimmer = gltf;
  for (Material& m : dimmer.materials) m.emission = m.emission * 0.98f;
  EXPECT_GT(worst(dimmer).first, threshold);
}

// The same room as .gltf (external .bin and PNGs) and as one .glb renders bit for bit alike.
TEST(Gltf, GlbAndGltfGiveTheSameScene) {
  Scene a = loadSceneByPathOrName("textured-room");
  Scene b = loadSceneByPathOrName("textured-room-glb");
  ASSERT_EQ(a.mesh.size(), b.mesh.size());
  ASSERT_EQ(a.textures.size(), b.textures.size());
  ASSERT_EQ(a.materials.size(), b.materials.size());
  EXPECT_GE(a.textures.size(), 5u);
  for (size_t t = 0; t < a.textures.size(); ++t)
    for (int y = 0; y < a.textures[t]->height(); ++y)
      for (int x = 0; x < a.textures[t]->width(); ++x)
        ASSERT_EQ(a.textures[t]->texel(x, y).rgb, b.textures[t]->texel(x, y).rgb);
  for (Scene* s : {&a, &b}) s->settings.width = s->settings.height = 8;
  const Film fa = test::renderScene(a, test::presetSettings(a, "mis"), 4).film;
  const Film fb = test::renderScene(b, test::presetSettings(b, "mis"), 4).film;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(fa.at(x, y).mean[c], fb.at(x, y).mean[c]);
}

// A .glb given as the scene: its own camera, a film 512 wide at its aspect ratio, and — with no
// punctual light — the white sky with its warning, although its emissive panel lights the room.
TEST(Gltf, AGlbFileIsAScene) {
  const Scene scene = loadSceneByPathOrName(std::string(STRATA_SOURCE_DIR) +
                                            "/scenes/textured-room-glb/textured-room.glb");
  EXPECT_EQ(scene.settings.width, 512);
  EXPECT_EQ(scene.settings.height, 512);
  ASSERT_TRUE(scene.environment());
  EXPECT_EQ(scene.environment()->radiance, Color(1.0f));
  ASSERT_EQ(scene.warnings.size(), 1u);
  EXPECT_NE(scene.warnings[0].find("no punctual lights and no environment"), std::string::npos);
  expectNear(scene.camera.position, {0.0f, 1.1f, 4.2f});
  const test::CliResult r = test::runStrata(
      {"render", std::string(STRATA_SOURCE_DIR) + "/scenes/textured-room-glb/textured-room.glb",
       "--spp", "1", "--width", "8", "--height", "8", "--quiet", "-o",
       test::makeTempDir() + "/room.exr"});
  EXPECT_EQ(r.code, 0) << r.err;
}

// A minimal glTF written by the test: one triangle under a node with translation, rotation and
// scale; a camera node; a point and a spot light (KHR_lights_punctual) under rotated nodes.
std::string writeTinyGltf(const std::string& extraNodeFields = "") {
  const std::string dir = test::makeTempDir();
  const float tri[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  std::string bin(reinterpret_cast<const char*>(tri), sizeof tri);
  test::writeFile(dir + "/tri.bin", bin);
  // Rotation: 90° about +y, quaternion (0, sin 45°, 0, cos 45°).
  const std::string q = "[0, 0.70710678, 0, 0.70710678]";
  test::writeFile(dir + "/tiny.gltf",
                  R"({
 "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1, 2, 3]}],
 "extensionsUsed": ["KHR_lights_punctual"],
 "extensions": {"KHR_lights_punctual": {"lights": [
   {"type": "point", "color": [1, 0.5, 0.25], "intensity": 8},
   {"type": "spot", "intensity": 3, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}}]}},
 "nodes": [
   {"mesh": 0, "translation": [10, 0, 0], "rotation": )" +
                      q + R"(, "scale": [2, 2, 2])" + extraNodeFields + R"(},
   {"camera": 0, "translation": [0, 1, 5]},
   {"translation": [0, 3, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
   {"translation": [1, 2, 3], "rotation": )" +
                      q + R"(, "extensions": {"KHR_lights_punctual": {"light": 1}}}],
 "cameras": [{"type": "perspective", "perspective": {"yfov": 0.5, "aspectRatio": 2, "znear": 0.1}}],
 "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
 "buffers": [{"uri": "tri.bin", "byteLength": 36}],
 "bufferViews": [{"buffer": 0, "byteLength": 36}],
 "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}]
})");
  return dir + "/tiny.gltf";
}

TEST(Gltf, TransformsCamerasAndPunctualLightsLandWhereGltfSays) {
  const Scene scene = loadSceneByPathOrName(writeTinyGltf());
  ASSERT_EQ(scene.mesh.size(), 1u);
  // T · R · S: (1, 0, 0) scaled to (2, 0, 0), turned about +y to (0, 0, −2), moved by +10 x.
  expectNear(scene.mesh.vertex(0, 0), {10, 0, 0});
  expectNear(scene.mesh.vertex(0, 1), {10, 0, -2});
  expectNear(scene.mesh.vertex(0, 2), {10, 2, 0});
  // The camera looks down its −z from (0, 1, 5); the film takes its aspect ratio.
  expectNear(scene.camera.position, {0, 1, 5});
  expectNear(normalize(scene.camera.lookAt - scene.camera.position), {0, 0, -1});
  EXPECT_NEAR(scene.camera.fovYDegrees, 0.5 * 180 / M_PI, 1e-4);
  EXPECT_EQ(scene.settings.width, 2 * scene.settings.height);
  ASSERT_EQ(scene.lights.size(), 2u);
  ASSERT_TRUE(std::holds_alternative<PointLightDesc>(scene.lights[0]));
  const PunctualEmitter& point = std::get<PointLightDesc>(scene.lights[0]).emitter;
  expectNear(point.position, {0, 3, 0});
  expectNear(point.intensity, {8, 4, 2});
  ASSERT_TRUE(std::holds_alternative<SpotLightDesc>(scene.lights[1]));
  const PunctualEmitter& spot = std::get<SpotLightDesc>(scene.lights[1]).emitter;
  expectNear(spot.position, {1, 2, 3});
  expectNear(spot.direction, {-1, 0, 0});  // −z turned 90° about +y
  EXPECT_FLOAT_EQ(spot.innerConeRadians, 0.2f);
  EXPECT_FLOAT_EQ(spot.outerConeRadians, 0.5f);
  EXPECT_TRUE(scene.warnings.empty());
}

TEST(Gltf, AMirroringTransformKeepsTheFrontFaceWhereTheFileMeantIt) {
  // Without the flip, the triangle's normal is +z (counter-clockwise in the file); mirrored in x
  // by the node it must still face +z, so glTF reverses the winding (§3.7.4).
  const Scene plain = loadSceneByPathOrName(writeTinyGltf());
  const Scene mirrored =
      loadSceneByPathOrName(writeTinyGltf(R"(, "matrix": [-1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1])"));
  auto normalOf = [](const Scene& s) {
    return normalize(cross(s.mesh.vertex(0, 1) - s.mesh.vertex(0, 0),
                           s.mesh.vertex(0, 2) - s.mesh.vertex(0, 0)));
  };
  EXPECT_GT(normalOf(plain).x, 0.99f);  // the TRS node turns +z to +x
  // The matrix replaces TRS (glTF allows one or the other; strata takes the matrix).
  EXPECT_GT(normalOf(mirrored).z, 0.99f);
}

// One quad, its material's base colour alpha 0 on the left half of a 2 × 1 texture and 1 on the
// right, cut at 0.5: a ray at the left half passes, at the right half it stops — for both
// queries. A normal map of one texel tilts the shading normal towards +tangent.
Scene maskedQuad(float alphaCutoff, Color normalTexel) {
  Scene scene;
  Material m;
  m.name = "masked";
  m.kind = DiffuseMaterial{Color(0.5f)};
  m.textures.alphaCutoff = alphaCutoff;
  m.textures.baseColor = 0;
  m.textures.normal = 1;
  scene.textures.push_back(std::make_shared<const Texture>(
      TextureImage{2, 1, {Rgba{Color(1.0f), 0.0f}, Rgba{Color(1.0f), 1.0f}}},
      TextureWrap::ClampToEdge, TextureWrap::ClampToEdge));
  scene.textures.push_back(std::make_shared<const Texture>(Texture::constant({normalTexel, 1})));
  scene.materials.push_back(m);
  scene.mesh.positions = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}};
  scene.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  scene.mesh.materialIds = {0, 0};
  scene.mesh.uvs = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};  // glTF: v runs down the image
  scene.mesh.uvIndices = {{0, 1, 2}, {0, 2, 3}};
  return scene;
}

TEST(Gltf, AlphaMaskCutsOutWhereAlphaIsBelowTheCutoff) {
  const Scene scene = maskedQuad(0.5f, Color(0.5f, 0.5f, 1.0f));
  const Accel accel(scene);
  auto ray = [](float x) { return Ray{Vec3(x, 1.0f, 1.0f), Vec3(0, 0, -1)}; };
  Hit hit;
  EXPECT_FALSE(accel.intersect(ray(0.3f), hit));  // u ≈ 0.15: alpha 0
  EXPECT_FALSE(accel.occluded(ray(0.3f)));
  EXPECT_TRUE(accel.intersect(ray(1.7f), hit));  // u ≈ 0.85: alpha 1
  EXPECT_TRUE(accel.occluded(ray(1.7f)));
  // Opaque (no cutoff): both halves stop the ray.
  const Scene opaque = maskedQuad(-1, Color(0.5f, 0.5f, 1.0f));
  EXPECT_TRUE(Accel(opaque).intersect(ray(0.3f), hit));
}

TEST(Gltf, NormalMapTiltsTheShadingNormalInTheTangentFrame) {
  // Texel (1, 0.5, 0.5) encodes (1, 0, 0): the normal lies along +T = ∂p/∂u = +x; a flat texel
  // (0.5, 0.5, 1) leaves it at +z. (0.5, 1, 0.5) is +B, which glTF puts towards −∂p/∂v: v runs
  // down the image here (uv (0, 0) at the top), so −∂p/∂v is +y.
  const Ray ray{Vec3(1.5f, 1.0f, 1.0f), Vec3(0, 0, -1)};
  for (auto [texel, expected] :
       {std::pair{Color(0.5f, 0.5f, 1.0f), Vec3(0, 0, 1)},
        {Color(0.5f + 0.5f * 0.6f, 0.5f, 0.5f + 0.5f * 0.8f), Vec3(0.6f, 0, 0.8f)},
        {Color(0.5f, 0.5f + 0.5f * 0.6f, 0.5f + 0.5f * 0.8f), Vec3(0, 0.6f, 0.8f)}}) {
    const Scene scene = maskedQuad(-1, texel);
    const Accel accel(scene);
    Hit hit;
    ASSERT_TRUE(accel.intersect(ray, hit));
    const SurfaceInteraction s = makeSurfaceInteraction(scene, ray, hit);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.ns[k], expected[k], 1e-2f) << k;
  }
}

// Each texture scales its own parameters and nothing else: a material with only a base colour
// texture keeps its metallic and roughness factors (a missing texture multiplies by 1).
TEST(Gltf, TexturesScaleOnlyTheirOwnParameters) {
  Material m;
  m.kind = MetallicRoughnessMaterial{Color(0.5f), 0.25f, 0.8f};
  m.textures.baseColor = 0;
  const std::vector<std::shared_ptr<const Texture>> textures = {
      std::make_shared<const Texture>(Texture::constant({Color(0.5f, 1.0f, 0.0f), 1}))};
  const auto base =
      std::get<MetallicRoughnessMaterial>(scatteringAt(m, textures, Point2{0.3f, 0.7f}));
  EXPECT_EQ(base.baseColor, Color(0.25f, 0.5f, 0.0f));
  EXPECT_EQ(base.metallic, 0.25f);
  EXPECT_EQ(base.roughness, 0.8f);
  m.textures.baseColor = MaterialTextures::kNone;
  m.textures.metallicRoughness = 0;  // B × metallic, G × roughness
  const auto mr =
      std::get<MetallicRoughnessMaterial>(scatteringAt(m, textures, Point2{0.3f, 0.7f}));
  EXPECT_EQ(mr.baseColor, Color(0.5f));
  EXPECT_EQ(mr.metallic, 0.0f);
  EXPECT_EQ(mr.roughness, 0.8f);
  EXPECT_EQ(emissionAt(m, textures, Point2{0, 0}), m.emission);  // no emission texture: the factor
  // A vertex colour multiplies the base colour, textured or not, and nothing else.
  const auto tinted = std::get<MetallicRoughnessMaterial>(
      scatteringAt(m, textures, Point2{0.3f, 0.7f}, Color(0.5f, 0.25f, 1.0f)));
  EXPECT_EQ(tinted.baseColor, Color(0.25f, 0.125f, 0.5f));
  EXPECT_EQ(tinted.roughness, 0.8f);
  Material plain;
  plain.kind = DiffuseMaterial{Color(0.5f)};
  EXPECT_EQ(
      std::get<DiffuseMaterial>(scatteringAt(plain, {}, Point2{0, 0}, Color(0.5f, 1, 0))).albedo,
      Color(0.25f, 0.5f, 0.0f));
  // KHR_materials_specular: the specular texture's alpha × specular, the specular colour
  // texture's RGB × specular colour; F0 = min(specular colour, 1) × specular.
  const std::vector<std::shared_ptr<const Texture>> specularTextures = {
      std::make_shared<const Texture>(Texture::constant({Color(0.1f), 0.5f})),
      std::make_shared<const Texture>(Texture::constant({Color(2.0f, 0.5f, 0.25f), 1}))};
  Material glint;
  glint.kind = MetallicRoughnessMaterial{Color(0.5f), 0, 0.8f, Color(0.04f), 1};
  glint.textures.specular = 0;
  const auto halved =
      std::get<MetallicRoughnessMaterial>(scatteringAt(glint, specularTextures, {}));
  EXPECT_EQ(halved.specular, 0.5f);
  EXPECT_EQ(halved.specularColor, Color(0.04f));
  glint.textures.specular = MaterialTextures::kNone;
  glint.textures.specularColor = 1;
  const auto coloured =
      std::get<MetallicRoughnessMaterial>(scatteringAt(glint, specularTextures, {}));
  EXPECT_EQ(coloured.specular, 1.0f);
  EXPECT_EQ(coloured.specularColor, Color(0.08f, 0.02f, 0.01f));
  EXPECT_EQ(coloured.baseColor, Color(0.5f));
}

// An emission texture: the light's radiance is looked up at each sample's uv, and its power is
// π · A · (the texture's mean over the triangle) — for a 2 × 1 texture of 0 and 4 split at u = ½
// on a right triangle with uv = its corner positions, the mean is the area-weighted split.
TEST(Gltf, EmissionTexturesAreLookedUpPerSampleAndWeighPowerByTheirMean) {
  Material m;
  m.emission = Color(1.0f);
  m.textures.emission = 0;
  std::vector<std::shared_ptr<const Texture>> textures = {std::make_shared<const Texture>(
      TextureImage{2, 1, {Rgba{Color(0.0f), 1}, Rgba{Color(4.0f), 1}}}, TextureWrap::ClampToEdge,
      TextureWrap::ClampToEdge)};
  const TriangleLight::Uvs uvs = CornerUvs{Point2{0, 0}, Point2{1, 0}, Point2{0, 1}};
  const TriangleLight light({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, m, TriangleSampling::Area, 0, textures,
                            uvs);
  // Bilinear between texel centres u = ¼ (0) and ¾ (4): 0 for u ≤ ¼, 4 for u ≥ ¾, linear between.
  // Over the triangle (density 2(1 − u) in u), the mean is ∫ t(u) 2(1 − u) du.
  double mean = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double u = (i + 0.5) / n;
    const double t = std::clamp((u - 0.25) / 0.5, 0.0, 1.0) * 4;
    mean += t * 2 * (1 - u) / n;
  }
  // The 16 × 16 centroid rule integrates a piecewise-linear t with an error of order h² = 1/256
  // of its second differences; against a quarter of that and the float rounding it must agree.
  EXPECT_NEAR(light.power().x / (kPi * 0.5), mean, 4.0 / 256);
  const LightSampleContext ctx{Vec3(0.8f, 0.1f, 1.0f), Vec3(0, 0, -1)};
  for (float u : {0.05f, 0.5f, 0.95f}) {
    const auto s = light.sampleLi(ctx, {u, 0.3f});
    ASSERT_TRUE(s);
    const Point2 uv{s->pLight.x, s->pLight.y};
    EXPECT_NEAR(s->L.x, textures[0]->lookup(uv).rgb.x, 1e-4f);
  }
}

// KHR_texture_transform's matrix is T · R · S (the extension's README): rotation r = π/2, scale
// (2, 3), offset (0.5, 0.25) take (1, 0) to (0.5, −1.75) and (0, 1) to (3.5, 0.25).
TEST(Gltf, TextureTransformIsTranslationRotationScale) {
  const UvTransform t = UvTransform::of({0.5f, 0.25f}, kPi / 2, {2, 3});
  EXPECT_NEAR(t.apply({1, 0}).x, 0.5f, 1e-6f);
  EXPECT_NEAR(t.apply({1, 0}).y, -1.75f, 1e-6f);
  EXPECT_NEAR(t.apply({0, 1}).x, 3.5f, 1e-6f);
  EXPECT_NEAR(t.apply({0, 1}).y, 0.25f, 1e-6f);
  EXPECT_EQ(UvTransform{}.apply({0.3f, 0.7f}).x, 0.3f);
}

// What strata does not render is said: skins (meshes in their bind pose), animations (the static
// transforms) and orthographic cameras each warn, and the perspective camera is still found.
TEST(Gltf, SkinsAnimationsAndOrthographicCamerasWarn) {
  const std::string path = writeTinyGltf();
  std::string json = [&] {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }();
  auto replace = [&](const std::string& from, const std::string& to) {
    ASSERT_NE(json.find(from), std::string::npos) << from;
    json.replace(json.find(from), from.size(), to);
  };
  replace(R"("cameras": [)", R"("skins": [{"joints": [0]}],
 "animations": [{"channels": [], "samplers": []}],
 "cameras": [{"type": "orthographic",
              "orthographic": {"xmag": 1, "ymag": 1, "znear": 0.1, "zfar": 10}}, )");
  replace(R"({"camera": 0,)", R"({"camera": 1,)");
  replace(R"("nodes": [0, 1, 2, 3])", R"("nodes": [4, 0, 1, 2, 3])");
  replace(R"({"light": 1}}}])", R"({"light": 1}}}, {"camera": 0}])");
  test::writeFile(path, json);
  const Scene scene = loadSceneByPathOrName(path);
  std::string all;
  for (const std::string& w : scene.warnings) all += w + "\n";
  EXPECT_NE(all.find("1 skin(s) ignored: skinned meshes are rendered in their bind pose"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("1 animation(s) ignored"), std::string::npos) << all;
  EXPECT_NE(all.find("cameras[0]: its orthographic projection is ignored"), std::string::npos)
      << all;
  EXPECT_EQ(all.find("no camera"), std::string::npos) << all;
  expectNear(scene.camera.position, {0, 1, 5});
}

// ---- A single-primitive model, as .gltf and as .glb -------------------------------------------

// One mesh of one primitive, as real models are: a 3 × 2 quad in z = 0 facing +z with NORMAL
// (0, 0.6, 0.8), TANGENT (0, 0.8, −0.6, +1) and TEXCOORD_0 u = x / 3, v = 1 − y / 2 (glTF's v
// runs down the image: uv (0, 0) is the image's first texel, top-left, at the quad's corner
// (0, 2)); COLOR_0 as normalised RGBA bytes, red, green, blue and white at the corners (0, 0),
// (3, 0), (3, 2), (0, 2); an emissive texture of 3 × 2 blocks of 4 × 4 texels, each block one
// colour with channels 0 or 1 (exact through sRGB); a 1 × 1 normal map; a black, purely diffuse
// base; a camera at z = 2 whose 12 × 8 film covers the quad exactly, so pixel (i, j) sees texel (i,
// j).
struct QuadModel {
  std::string gltf, glb;
};

const Color kBlockColours[6] = {Color(1, 0, 0), Color(0, 1, 0), Color(0, 0, 1),
                                Color(1, 1, 0), Color(0, 1, 1), Color(1, 0, 1)};
// The normal map's texel as bytes: (204, 128, 230) / 255 decodes to ≈ (0.6, 0, 0.8).
constexpr int kNormalBytes[3] = {204, 128, 230};

std::string pngBytes(const Image& image, const std::string& dir, const std::string& name) {
  writePng(image, dir + "/" + name);
  std::ifstream in(dir + "/" + name, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// `emissiveExtensions`: the emissive texture reference's "extensions" object, if any.
// `emissiveTexCoord`: the emissive texture reference's texCoord (none when empty);
// `withTexCoord1`: the quad also has a TEXCOORD_1, set 0 mirrored in u (u1 = 1 − u0).
QuadModel writeQuadModel(const std::string& emissiveExtensions = "",
                         const std::string& emissiveTexCoord = "", bool withTexCoord1 = false) {
  const std::string dir = test::makeTempDir();
  Image emissive{12, 8, std::vector<float>(12 * 8 * 3), {}, {}, {}};
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 12; ++x)
      for (int c = 0; c < 3; ++c)
        emissive.rgb[size_t(3 * (y * 12 + x) + c)] = kBlockColours[(y / 4) * 3 + x / 4][c];
  Image normal{1, 1, std::vector<float>(3), {}, {}, {}};
  for (int c = 0; c < 3; ++c) normal.rgb[size_t(c)] = srgbToLinear(kNormalBytes[c] / 255.0f);
  const std::string emissivePng = pngBytes(emissive, dir, "e.png");
  const std::string normalPng = pngBytes(normal, dir, "n.png");

  std::string bin;
  auto floats = [&](std::initializer_list<float> v) {
    for (float f : v) bin.append(reinterpret_cast<const char*>(&f), 4);
  };
  floats({0, 0, 0, 3, 0, 0, 3, 2, 0, 0, 2, 0});                  // 0: POSITION, 48 bytes
  floats({0, .6f, .8f, 0, .6f, .8f, 0, .6f, .8f, 0, .6f, .8f});  // 48: NORMAL
  floats({0, 1, 1, 1, 1, 0, 0, 0});                              // 96: TEXCOORD_0, 32
  for (int v = 0; v < 4; ++v) floats({0, .8f, -.6f, 1});         // 128: TANGENT, 64
  for (uint16_t i : {0, 1, 2, 0, 2, 3}) bin.append(reinterpret_cast<const char*>(&i), 2);  // 192
  for (uint8_t c : {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255})
    bin.push_back(char(c));              // 204: COLOR_0, 16
  const size_t emissiveAt = bin.size();  // 220
  bin += emissivePng;
  bin.append((4 - bin.size() % 4) % 4, '\0');
  const size_t normalAt = bin.size();
  bin += normalPng;
  bin.append((4 - bin.size() % 4) % 4, '\0');
  const size_t uv1At = bin.size();
  floats({1, 1, 0, 1, 0, 0, 1, 0});  // TEXCOORD_1, 32
  auto n = [](size_t v) { return std::to_string(v); };
  const std::string json =
      R"({
 "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1]}],
 "extensionsUsed": ["KHR_materials_specular"],
 "nodes": [{"mesh": 0}, {"camera": 0, "translation": [1.5, 1, 2]}],
 "cameras": [{"type": "perspective",
              "perspective": {"yfov": 0.9272952180016122, "aspectRatio": 1.5, "znear": 0.1}}],
 "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2,
                                            "TANGENT": 3, "COLOR_0": 5)" +
      std::string(withTexCoord1 ? R"(, "TEXCOORD_1": 6)" : "") + R"(}, "indices": 4,
                 "material": 0}]}],
 "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0},
                "extensions": {"KHR_materials_specular": {"specularFactor": 0}},
                "emissiveFactor": [1, 1, 1], "emissiveTexture": {"index": 0)" +
      (emissiveTexCoord.empty() ? "" : ", \"texCoord\": " + emissiveTexCoord) +
      (emissiveExtensions.empty() ? "" : ", \"extensions\": " + emissiveExtensions) +
      R"(},
                "normalTexture": {"index": 1}}],
 "textures": [{"source": 0, "sampler": 0}, {"source": 1, "sampler": 0}],
 "samplers": [{"wrapS": 33071, "wrapT": 33071}],
 "images": [{"bufferView": 5, "mimeType": "image/png"}, {"bufferView": 6, "mimeType": "image/png"}],
 "buffers": [{BUFFER"byteLength": )" +
      n(bin.size()) + R"(}],
 "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                 {"buffer": 0, "byteOffset": 48, "byteLength": 48},
                 {"buffer": 0, "byteOffset": 96, "byteLength": 32},
                 {"buffer": 0, "byteOffset": 128, "byteLength": 64},
                 {"buffer": 0, "byteOffset": 192, "byteLength": 12},
                 {"buffer": 0, "byteOffset": )" +
      n(emissiveAt) + R"(, "byteLength": )" + n(emissivePng.size()) + R"(},
                 {"buffer": 0, "byteOffset": )" +
      n(normalAt) + R"(, "byteLength": )" + n(normalPng.size()) + R"(},
                 {"buffer": 0, "byteOffset": 204, "byteLength": 16},
                 {"buffer": 0, "byteOffset": )" +
      n(uv1At) + R"(, "byteLength": 32}],
 "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                "min": [0, 0, 0], "max": [3, 2, 0]},
               {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
               {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
               {"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC4"},
               {"bufferView": 4, "componentType": 5123, "count": 6, "type": "SCALAR"},
               {"bufferView": 7, "componentType": 5121, "normalized": true, "count": 4,
                "type": "VEC4"},
               {"bufferView": 8, "componentType": 5126, "count": 4, "type": "VEC2"}]
})";
  auto withBuffer = [&](const std::string& buffer) {
    std::string j = json;
    j.replace(j.find("BUFFER"), 6, buffer);
    return j;
  };
  QuadModel model{dir + "/quad.gltf", dir + "/quad.glb"};
  test::writeFile(dir + "/quad.bin", bin);
  test::writeFile(model.gltf, withBuffer(R"("uri": "quad.bin", )"));
  // GLB (glTF §4.4): a 12-byte header, a JSON chunk padded with spaces, a BIN chunk.
  std::string chunk = withBuffer("");
  chunk.append((4 - chunk.size() % 4) % 4, ' ');
  std::string glb;
  auto u32 = [&](uint32_t v) { glb.append(reinterpret_cast<const char*>(&v), 4); };
  glb = "glTF";
  u32(2);
  u32(uint32_t(12 + 8 + chunk.size() + 8 + bin.size()));
  u32(uint32_t(chunk.size()));
  u32(0x4E4F534A);  // "JSON"
  glb += chunk;
  u32(uint32_t(bin.size()));
  u32(0x004E4942);  // "BIN\0"
  glb += bin;
  test::writeFile(model.glb, glb);
  return model;
}

// Renders the quad model's 12 × 8 film and checks every pixel whose footprint lies where bilinear
// filtering gives its block's colour alone (the middle two of each block's four columns and rows)
// against `block(bx, by)`, the colour of the texture block glTF puts there, exactly.
void expectBlocks(Scene scene, const std::function<Color(int bx, int by)>& block) {
  scene.settings.width = 12;
  scene.settings.height = 8;
  const Film film = test::renderScene(scene, test::presetSettings(scene, "mis"), 4).film;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 12; ++x) {
      if (x % 4 == 0 || x % 4 == 3 || y % 4 == 0 || y % 4 == 3) continue;
      const Color expected = block(x / 4, y / 4);
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(film.at(x, y).mean[c], expected[c]) << x << ", " << y << ", channel " << c;
    }
}

// The first (and only) primitive keeps its uvs, normals and tangents: each texel of the emissive
// texture lands on the pixel glTF puts it at, as .gltf and as .glb, and the shading normal is the
// file's, turned by the normal map in the frame of the file's tangent; the vertex colour is
// interpolated like them.
TEST(Gltf, TheFirstPrimitivesTexelsNormalsAndTangentsLandWhereGltfSays) {
  const QuadModel model = writeQuadModel();
  for (const std::string& path : {model.gltf, model.glb}) {
    SCOPED_TRACE(path);
    Scene scene = loadSceneByPathOrName(path);
    ASSERT_EQ(scene.mesh.size(), 2u);
    for (size_t t = 0; t < 2; ++t) {
      EXPECT_TRUE(scene.mesh.hasNormals(t));
      EXPECT_TRUE(scene.mesh.hasUvs(t));
      EXPECT_TRUE(scene.mesh.hasTangents(t));
    }
    expectBlocks(scene, [](int bx, int by) { return kBlockColours[by * 3 + bx]; });
    // Normal map (0.6, 0, 0.8) in the frame T = (0, 0.8, −0.6), B = ns × T = (−1, 0, 0),
    // ns = (0, 0.6, 0.8): 0.6 T + 0.8 ns = (0, 0.96, 0.28). (With ∂p/∂u = +x as the tangent,
    // it would be (0.6, 0.48, 0.64).) Seen along that normal, whose mirror reflection of the view
    // is the view itself, so no bend applies (geometry/interaction.h).
    const Accel accel(scene);
    const Ray ray{Vec3(1.2f, 0.7f + 0.96f, 0.28f), Vec3(0, -0.96f, -0.28f)};
    Hit hit;
    ASSERT_TRUE(accel.intersect(ray, hit));
    const SurfaceInteraction s = makeSurfaceInteraction(scene, ray, hit);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.ns[k], Vec3(0, 0.96f, 0.28f)[k], 1e-2f) << k;
    EXPECT_NEAR(s.uv.set[0].x, 0.4f, 1e-6f);
    EXPECT_NEAR(s.uv.set[0].y, 0.65f, 1e-6f);
    // (1.2, 0.7) lies in the triangle (0, 0), (3, 0), (3, 2) at barycentrics (0.6, 0.05, 0.35).
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.vertexColor[k], Color(0.6f, 0.05f, 0.35f)[k], 1e-6f);
    EXPECT_EQ(scene.warnings.size(), 2u);  // the white sky, COLOR_0's alpha
  }
}

// The quad with an offset of 1/3 in u on its emissive texture (clamped to the edge): pixel column
// i shows texel column i + 4, so each block shows the next block's colour, and the last shows the
// clamped edge texel — the last block's own colour.
TEST(Gltf, TextureTransformOffsetsWhereTheTexelsLand) {
  const QuadModel model =
      writeQuadModel(R"({"KHR_texture_transform": {"offset": [0.33333334, 0]}})");
  expectBlocks(loadSceneByPathOrName(model.glb),
               [](int bx, int by) { return kBlockColours[by * 3 + std::min(bx + 1, 2)]; });
}

// TEXCOORD_1 (set 0 mirrored in u): a texture whose reference reads texCoord 1 shows each block
// mirrored, block (bx, by) the file's block (2 − bx, by), exactly; so does one whose
// KHR_texture_transform overrides texCoord 0 by 1, and an override back to 0 undoes texCoord 1.
TEST(Gltf, TexCoord1PutsItsTexelsWhereGltfSays) {
  const auto mirrored = [](int bx, int by) { return kBlockColours[by * 3 + 2 - bx]; };
  const auto unmirrored = [](int bx, int by) { return kBlockColours[by * 3 + bx]; };
  const QuadModel model = writeQuadModel("", "1", true);
  for (const std::string& path : {model.gltf, model.glb}) {
    SCOPED_TRACE(path);
    const Scene scene = loadSceneByPathOrName(path);
    for (size_t t = 0; t < 2; ++t) EXPECT_TRUE(scene.mesh.hasUvs1(t));
    expectBlocks(scene, mirrored);
    const Accel accel(scene);
    const Ray ray{Vec3(1.2f, 0.7f, 1.0f), Vec3(0, 0, -1)};
    Hit hit;
    ASSERT_TRUE(accel.intersect(ray, hit));
    const SurfaceInteraction s = makeSurfaceInteraction(scene, ray, hit);
    EXPECT_NEAR(s.uv.set[0].x, 0.4f, 1e-6f);
    EXPECT_NEAR(s.uv.set[1].x, 0.6f, 1e-6f);
    EXPECT_NEAR(s.uv.set[1].y, 0.65f, 1e-6f);
    for (const std::string& w : scene.warnings)
      EXPECT_EQ(w.find("texCoord"), std::string::npos) << w;
  }
  expectBlocks(loadSceneByPathOrName(
                   writeQuadModel(R"({"KHR_texture_transform": {"texCoord": 1}})", "", true).glb),
               mirrored);
  expectBlocks(loadSceneByPathOrName(
                   writeQuadModel(R"({"KHR_texture_transform": {"texCoord": 0}})", "1", true).glb),
               unmirrored);
  // A mesh without TEXCOORD_1 stores no second set, and a texture on set 1 reads set 0 there.
  const Scene single = loadSceneByPathOrName(writeQuadModel("", "1", false).glb);
  EXPECT_TRUE(single.mesh.uvs1.empty());
  EXPECT_TRUE(single.mesh.uv1Indices.empty());
  expectBlocks(single, unmirrored);
}

// The triangle light's emission (NEE's lookup and the power it is weighed by) reads the emissive
// texture's set too: from a point in front of the quad, every light sample whose uv lies inside a
// block's bilinear-pure interior (half a texel from its edges) carries that block of set 1's
// colour exactly (reading set 0 would give the mirrored block).
TEST(Gltf, TexCoord1EmissionIsWhatNeeSeesOnTheLight) {
  const Scene scene = loadSceneByPathOrName(writeQuadModel("", "1", true).glb);
  const Material& m = scene.materials[scene.mesh.materialIds[0]];
  const TriangleLight light(scene.mesh.vertex(0, 0), scene.mesh.vertex(0, 1),
                            scene.mesh.vertex(0, 2), m, TriangleSampling::Area, 0, scene.textures,
                            scene.mesh.cornerTexCoords(0));
  LightSampleContext ctx;
  ctx.p = Vec3(1.5f, 1, 2);
  int checked = 0;
  for (int i = 0; i < 64; ++i)
    for (int j = 0; j < 64; ++j) {
      const auto ls = light.sampleLi(ctx, {(i + 0.5f) / 64, (j + 0.5f) / 64});
      ASSERT_TRUE(ls);
      // The quad maps (x, y) to uv0 = (x / 3, 1 − y / 2) and uv1 = (1 − x / 3, 1 − y / 2).
      const float tx = (1 - ls->pLight.x / 3) * 12 - 0.5f, ty = (1 - ls->pLight.y / 2) * 8 - 0.5f;
      const int bx = int(std::floor(tx)) / 4, by = int(std::floor(ty)) / 4;
      const bool interior = tx >= 0 && ty >= 0 && std::floor(tx) + 1 <= bx * 4 + 3 &&
                            std::floor(ty) + 1 <= by * 4 + 3 && bx < 3 && by < 2;
      if (!interior) continue;
      ++checked;
      for (int c = 0; c < 3; ++c)
        ASSERT_EQ(ls->L[c], kBlockColours[by * 3 + bx][c]) << ls->pLight.x << ", " << ls->pLight.y;
    }
  EXPECT_GT(checked, 500);  // about a quarter of the 4096 samples
}

}  // namespace
}  // namespace strata

namespace strata {
namespace {

// ---- Transmission, ior, volume, specular ------------------------------------------------------

// One triangle drawn four times, each with a material of its own (scene materials follow the
// order primitives first use them).
std::string writeMaterialsGltf(const std::string& materials) {
  const std::string dir = test::makeTempDir();
  const float tri[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  test::writeFile(dir + "/tri.bin", std::string(reinterpret_cast<const char*>(tri), sizeof tri));
  std::string primitives;
  for (int m = 0; m < 4; ++m)
    primitives += std::string(m ? ", " : "") + R"({"attributes": {"POSITION": 0}, "material": )" +
                  std::to_string(m) + "}";
  test::writeFile(dir + "/m.gltf", R"({
 "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
 "extensionsUsed": ["KHR_materials_transmission", "KHR_materials_ior", "KHR_materials_volume",
                    "KHR_materials_specular"],
 "nodes": [{"mesh": 0}],
 "meshes": [{"primitives": [)" + primitives +
                                       R"(]}],
 "materials": [)" + materials + R"(],
 "buffers": [{"uri": "tri.bin", "byteLength": 36}],
 "bufferViews": [{"buffer": 0, "byteLength": 36}],
 "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}]
})");
  return dir + "/m.gltf";
}

TEST(Gltf, TransmissionIorVolumeAndSpecularBecomeTheirMaterials) {
  const Scene scene = loadSceneByPathOrName(writeMaterialsGltf(R"(
  {"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.6, 0.4, 1], "metallicFactor": 0,
                            "roughnessFactor": 0.5},
   "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1},
                  "KHR_materials_ior": {"ior": 1.4},
                  "KHR_materials_volume": {"thicknessFactor": 1, "attenuationDistance": 2,
                                           "attenuationColor": [0.5, 0.25, 1]}}},
  {"pbrMetallicRoughness": {"baseColorFactor": [0.5, 1, 1, 1], "metallicFactor": 0,
                            "roughnessFactor": 0},
   "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1}}},
  {"pbrMetallicRoughness": {"metallicFactor": 0.25},
   "extensions": {"KHR_materials_ior": {"ior": 2},
                  "KHR_materials_specular": {"specularFactor": 0.5,
                                             "specularColorFactor": [20, 1, 0.5]}}},
  {"pbrMetallicRoughness": {"metallicFactor": 0, "roughnessFactor": 0.3},
   "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1},
                  "KHR_materials_volume": {"thicknessFactor": 0, "attenuationDistance": 1}}})"));
  ASSERT_EQ(scene.materials.size(), 4u);
  // Rough glass: α = roughness², tinted by the base colour; σ_a = −ln(colour) / distance.
  const auto* frosted = scene.materials[0].as<RoughDielectricMaterial>();
  ASSERT_TRUE(frosted);
  EXPECT_FLOAT_EQ(frosted->roughness, 0.25f);
  EXPECT_FLOAT_EQ(frosted->ior, 1.4f);
  expectNear(frosted->tint, {0.8f, 0.6f, 0.4f});
  expectNear(scene.materials[0].absorption,
             {float(std::log(2.0) / 2), float(std::log(4.0) / 2), 0});
  // Roughness 0: the smooth dielectric, tinted, at glTF's default ior.
  const auto* clear = scene.materials[1].as<DielectricMaterial>();
  ASSERT_TRUE(clear);
  EXPECT_FLOAT_EQ(clear->ior, 1.5f);
  expectNear(clear->tint, {0.5f, 1, 1});
  // F0 = min(((ior − 1)/(ior + 1))² colour, 1) · factor = min(colour / 9, 1) / 2; F90 = factor.
  const auto* specular = scene.materials[2].as<MetallicRoughnessMaterial>();
  ASSERT_TRUE(specular);
  expectNear(specular->dielectricF0(), {0.5f, 1 / 18.0f, 1 / 36.0f});
  EXPECT_FLOAT_EQ(specular->specular, 0.5f);
  // thicknessFactor 0 is the thin-walled case: no medium.
  ASSERT_TRUE(scene.materials[3].as<RoughDielectricMaterial>());
  EXPECT_TRUE(isBlack(scene.materials[3].absorption));
}

}  // namespace
}  // namespace strata
