// The render scene's lights (render/render_scene.h): one per emissive primitive, triangles first,
// then spheres, then the environment, each with its geometry, emission and power; the hits know
// their light; thousands of Ke triangles from an OBJ are thousands of lights.
#include "strata/render/render_scene.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <optional>
#include <string>

#include "strata/core/random.h"
#include "strata/lights/environment_light.h"
#include "strata/lights/light_bvh.h"
#include "strata/lights/sphere_light.h"
#include "strata/lights/triangle_light.h"
#include "strata/scene/loader.h"
#include "tests/support/analytic_lights.h"
#include "tests/support/render.h"

namespace strata {
namespace {

using test::at;
using test::LightDesc;
using test::solidAngle;
using test::sphereLight;
using test::sphereOneMinusCos;
using test::toD3;

TEST(RenderSceneLights, OneLightPerEmissivePrimitiveTrianglesFirstThenTheEnvironment) {
  Scene scene;
  scene.materials.resize(3);
  scene.materials[1].emission = {1, 2, 3};
  scene.materials[2].emission = {0, 0, 0.5f};
  scene.mesh.positions = {{0, 0, 0}, {2, 0, 0}, {0, 3, 0}, {0, 0, 1}};
  scene.mesh.triangles = {{0, 1, 2}, {0, 1, 2}, {0, 2, 3}, {1, 2, 3}};
  scene.mesh.materialIds = {0, 1, 0, 2};
  scene.spheres = {{{5, 5, 5}, 0.5f, 2}, {{1, 1, 1}, 1.0f, 0}, {{-1, 0, 0}, 2.0f, 1}};
  scene.lights = {EnvironmentDesc{{0.1f, 0.2f, 0.3f}}};
  Settings settings;
  settings.width = settings.height = 8;
  const RenderScene rs(scene, settings);
  const LightList lights = rs.lights();
  ASSERT_EQ(lights.size(), 5u);
  for (uint32_t i = 0; i < lights.size(); ++i) EXPECT_EQ(lights[i]->index(), i);

  // Triangles 1 and 3, the emissive ones, in mesh order. The light has no accessor for its
  // corners: the solid angle it subtends (computed here independently, from the expected corners)
  // pins them down, and sampling from either side of it their order, i.e. the emitting side.
  struct Triangle {
    Vec3 p0, p1, p2;
    Color emission;
  };
  const Triangle triangles[] = {{{0, 0, 0}, {2, 0, 0}, {0, 3, 0}, {1, 2, 3}},
                                {{2, 0, 0}, {0, 3, 0}, {0, 0, 1}, {0, 0, 0.5f}}};
  for (int i = 0; i < 2; ++i) {
    const auto* light = dynamic_cast<const TriangleLight*>(lights[i]);
    ASSERT_NE(light, nullptr) << i;
    const Triangle& t = triangles[i];
    EXPECT_EQ(light->emission(), t.emission) << i;
    // Φ = π A Le: the power carries the area.
    EXPECT_FLOAT_EQ(light->power().z,
                    t.emission.z * kPi * 0.5f * length(cross(t.p1 - t.p0, t.p2 - t.p0)))
        << i;
    const Vec3 n = normalize(cross(t.p1 - t.p0, t.p2 - t.p0)), c = (t.p0 + t.p1 + t.p2) / 3.0f;
    for (const Vec3& ref : {c + n, c - 2.0f * n, Vec3(3, -1, 0.7f)}) {
      // Both in double from the same float corners: they differ by double rounding only.
      const double omega = solidAngle(toD3(t.p0), toD3(t.p1), toD3(t.p2), ref);
      EXPECT_NEAR(light->solidAngle(ref), omega, 1e-12 * omega) << i;
    }
    EXPECT_TRUE(light->sampleLi(at(c + n), {0.3f, 0.6f}).has_value()) << i;
    EXPECT_FALSE(light->sampleLi(at(c - n), {0.3f, 0.6f}).has_value()) << i;
  }

  // Spheres 0 and 2 (sphere 1 is not emissive): centre and radius through the samples, which lie
  // on the sphere, and their density, the cone's of that centre and radius.
  LightDesc spheres[] = {sphereLight({5, 5, 5}, 0.5f), sphereLight({-1, 0, 0}, 2.0f)};
  spheres[0].material.emission = {0, 0, 0.5f};
  spheres[1].material.emission = {1, 2, 3};
  for (int i = 0; i < 2; ++i) {
    const auto* light = dynamic_cast<const SphereLight*>(lights[2 + i]);
    ASSERT_NE(light, nullptr) << i;
    const LightDesc& s = spheres[i];
    EXPECT_EQ(light->emission(), s.emission()) << i;
    const Vec3 ref = s.center + Vec3(0, 0, 3 * s.radius);
    const double pdf = 1.0 / (2 * M_PI * sphereOneMinusCos(s, ref));
    for (int k = 0; k < 100; ++k) {
      RandomStream rng(28, i, k);
      const std::optional<LightLiSample> sample = light->sampleLi(at(ref), rng.get2D());
      ASSERT_TRUE(sample.has_value());
      EXPECT_NEAR(length(sample->pLight - s.center), s.radius,
                  1e-5f * (length(s.center) + s.radius));
      EXPECT_NEAR(sample->pdf, pdf, 1e-5 * pdf);
    }
  }
  // Φ = π · A · Le with A = 4πr²: π for sphere 0, 16π for sphere 2.
  EXPECT_FLOAT_EQ(lights[2]->power().z, 0.5f * kPi * kPi);
  EXPECT_FLOAT_EQ(lights[3]->power().y, 2 * kPi * 16 * kPi);

  // The hits know their light: a ray straight down onto the top of each sphere.
  const struct {
    Vec3 top;
    const Light* light;
  } rays[] = {{{5, 5, 5.5f}, lights[2]}, {{1, 1, 2}, nullptr}, {{-1, 0, 2}, lights[3]}};
  for (const auto& r : rays) {
    SurfaceInteraction hit;
    ASSERT_TRUE(rs.intersect(Ray{r.top + Vec3(0, 0, 5), Vec3(0, 0, -1)}, hit));
    EXPECT_NEAR(hit.p.z, r.top.z, 1e-5f * length(r.top)) << "not the top of the sphere";
    EXPECT_EQ(hit.areaLight, r.light);
  }

  // Last, the environment, the one infinite light. Its power is that of the scene's bounding
  // sphere bathed in Le, R being half the diagonal of the scene's box (render_scene.cpp):
  // [−3, 5.5] × [−2, 5.5] × [−2, 5.5], spheres included.
  const auto* env = dynamic_cast<const EnvironmentLight*>(lights[4]);
  ASSERT_NE(env, nullptr);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(lights[i]->type(), Light::Type::Area) << i;
  EXPECT_EQ(env->type(), Light::Type::Infinite);
  ASSERT_EQ(rs.infiniteLights().size(), 1u);
  EXPECT_EQ(rs.infiniteLights()[0], lights[4]);
  const float bound = 0.5f * length(Vec3(8.5f, 7.5f, 7.5f));
  EXPECT_FLOAT_EQ(env->power().z, 4 * kPi * kPi * bound * bound * 0.3f);
}

// An OBJ/MTL with thousands of Ke triangles: every emissive triangle is its own light, with its
// material's Ke, and the BVH over them has one leaf per light.
TEST(RenderSceneLights, ThousandsOfKeTrianglesFromAnObjAreThousandsOfLights) {
  constexpr int kTriangles = 3000;
  const std::string dir = test::makeTempDir();
  std::string obj = "mtllib lights.mtl\n", mtl;
  for (int i = 0; i < kTriangles; ++i) {
    const float x = float(i % 100), z = float(i / 100);
    obj += fmt::format("v {} 2 {}\nv {} 2 {}\nv {} 2 {}\n", x, z, x, z + 0.5f, x + 0.5f, z);
    if (i % 1000 == 0)
      mtl += fmt::format("newmtl ke{}\nKd 0 0 0\nKe {} 1 1\n", i / 1000, 1 + i / 1000);
    if (i % 1000 == 0) obj += fmt::format("usemtl ke{}\n", i / 1000);
    obj += fmt::format("f {} {} {}\n", 3 * i + 1, 3 * i + 2, 3 * i + 3);
  }
  test::writeFile(dir + "/lights.obj", obj);
  test::writeFile(dir + "/lights.mtl", mtl);
  test::writeFile(dir + "/scene.json", R"({"camera": {"type": "perspective", "position": [0, 0, 5],
    "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_y": 40}, "film": {"width": 4, "height": 4},
    "render": {"spp": 1, "max_depth": 1}, "shapes": [{"type": "obj", "file": "lights.obj"}]})");
  const Scene scene = loadSceneByPathOrName(dir + "/scene.json");
  Settings settings;
  settings.lightSelect = "bvh";
  const RenderScene rs(scene, settings);
  ASSERT_EQ(rs.lights().size(), size_t(kTriangles));
  for (int i = 0; i < kTriangles; ++i) {
    const auto* light = dynamic_cast<const TriangleLight*>(rs.lights()[i]);
    ASSERT_NE(light, nullptr);
    EXPECT_EQ(light->emission(), Color(float(1 + i / 1000), 1, 1)) << i;
  }
  const LightBvh bvh(rs.lights());
  EXPECT_EQ(bvh.leafCount(), size_t(kTriangles));
}

}  // namespace
}  // namespace strata
