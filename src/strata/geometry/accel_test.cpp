// Robust ray spawning: a ray leaving a surface must never hit that same surface again (for a flat
// triangle, or a sphere left on its outer side, that is impossible geometrically, so any such hit
// is floating-point self-intersection). Checked on the Cornell box with two spheres at scene
// scales from micrometres to hundreds of kilometres.
#include "strata/geometry/accel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "strata/core/random.h"
#include "strata/geometry/interaction.h"
#include "strata/render/render_scene.h"
#include "strata/sampling/warps.h"
#include "strata/scene/camera.h"
#include "strata/scene/loader.h"

namespace strata {
namespace {

class SelfIntersection : public testing::TestWithParam<float> {};

TEST_P(SelfIntersection, SpawnedRaysNeverHitTheirOwnTriangle) {
  const float scale = GetParam();
  Scene scene = loadSceneByPathOrName("cornell-spheres");
  for (Vec3& p : scene.mesh.positions) p = p * scale;
  for (Sphere& sphere : scene.spheres) {
    sphere.center = sphere.center * scale;
    sphere.radius *= scale;
  }
  scene.camera.position = scene.camera.position * scale;
  scene.camera.lookAt = scene.camera.lookAt * scale;
  const Accel accel(scene);
  const Camera camera(scene.camera, 64, 64);

  int hits = 0, sphereHits = 0, selfHits = 0, shadowSelfHits = 0;
  for (int k = 0; k < 64 * 64 * 8; ++k) {
    RandomStream sampler(11, k, 0);
    const Ray primary =
        camera.generateRay({k % 64, (k / 64) % 64}, CameraSample{sampler.get2D(), {}, 0});
    Hit hit;
    if (!accel.intersect(primary, hit)) continue;
    const SurfaceInteraction s = makeSurfaceInteraction(scene, primary, hit);
    // Grazing directions are the hard case: sample the whole hemisphere uniformly.
    const Vec3 w =
        Frame(s.frontFace ? s.ng : -s.ng).toWorld(sampleUniformHemisphere(sampler.get2D()));
    Hit next;
    ++hits;
    sphereHits += hit.shape == Shape::Sphere;
    if (accel.intersect(Ray{s.spawnOrigin(w), w}, next) && next.shape == hit.shape &&
        next.index == hit.index)
      ++selfHits;
    // A shadow ray from the surface point to the camera must not be blocked by the surface.
    const Vec3 origin = s.spawnOrigin(-primary.direction);
    const Vec3 toEye = scene.camera.position - origin;
    if (accel.occluded(Ray{origin, normalize(toEye), length(toEye) * (1 - 1e-4f)}))
      ++shadowSelfHits;
  }
  EXPECT_GT(hits, 64 * 64 * 7);
  EXPECT_GT(sphereHits, 1000);  // the spheres cover about a tenth of the image: they are exercised
  EXPECT_EQ(selfHits, 0);
  EXPECT_EQ(shadowSelfHits, 0);
}

INSTANTIATE_TEST_SUITE_P(Scales, SelfIntersection, testing::Values(1e-3f, 1.0f, 1e3f, 1e5f),
                         [](const auto& info) {
                           return "scale" +
                                  std::to_string(static_cast<int>(std::log10(info.param)) + 3);
                         });

// A packet of rays answers as each ray alone: rays from points on the Cornell box's surfaces in
// every direction, unbounded and very short (so that some are blocked and some not), also towards
// the spheres, and packets not full.
TEST(Accel, OccludedMaskOfAPacketIsEachRaysOccluded) {
  const Scene scene = loadSceneByPathOrName("cornell-spheres");
  const Accel accel(scene);
  const Camera camera(scene.camera, 32, 32);
  int blocked = 0, open = 0;
  for (int packet = 0; packet < 256; ++packet) {
    std::vector<Ray> rays;
    RandomStream r(17, uint64_t(packet), 0);
    const size_t n = 1 + packet % Accel::kPacket;
    for (size_t i = 0; i < n; ++i) {
      const Ray primary = camera.generateRay({packet % 32, (packet / 32 + int(i)) % 32},
                                             CameraSample{r.get2D(), {}, 0});
      Hit hit;
      if (!accel.intersect(primary, hit)) continue;
      const SurfaceInteraction s = makeSurfaceInteraction(scene, primary, hit);
      const Vec3 w = Frame(s.frontFace ? s.ng : -s.ng).toWorld(sampleUniformHemisphere(r.get2D()));
      // Unbounded (blocked unless it leaves by the open front) or a hair long (open).
      rays.push_back({s.spawnOrigin(w), w, i % 2 ? std::numeric_limits<float>::infinity() : 1e-3f});
    }
    const uint32_t mask = accel.occludedMask(rays);
    for (size_t i = 0; i < rays.size(); ++i) {
      const bool alone = accel.occluded(rays[i]);
      EXPECT_EQ(bool(mask >> i & 1), alone) << "packet " << packet << ", ray " << i;
      (alone ? blocked : open) += 1;
    }
    EXPECT_EQ(mask >> rays.size(), 0u);
  }
  EXPECT_GT(blocked, 200);  // both answers are exercised
  EXPECT_GT(open, 200);
}

// Embree reads the scene's vertices and triangles where they lie, so the accel keeps them alive:
// it outlives the scene it was built from, and a render scene made from another (the techniques
// of a study share one accel) outlives that one. A read of freed memory here is what ASan finds.
TEST(Accel, OutlivesTheSceneItWasBuiltFrom) {
  const Ray ahead{Vec3(278, 273, -800), Vec3(0, 0, 1)};  // from the Cornell box's camera
  Hit expected;
  ASSERT_TRUE(Accel(loadSceneByPathOrName("cornell-box")).intersect(ahead, expected));

  std::unique_ptr<Accel> accel;
  {
    const Scene scene = loadSceneByPathOrName("cornell-box");
    accel = std::make_unique<Accel>(scene);
  }
  Hit hit;
  ASSERT_TRUE(accel->intersect(ahead, hit));
  EXPECT_EQ(hit.index, expected.index);
  EXPECT_EQ(hit.t, expected.t);

  const Settings settings;
  auto base = std::make_unique<RenderScene>(loadSceneByPathOrName("cornell-box"), settings);
  const RenderScene derived(*base, settings);
  base.reset();
  SurfaceInteraction s;
  ASSERT_TRUE(derived.intersect(ahead, s));
  EXPECT_LT(length(s.p - (ahead.origin + ahead.direction * expected.t)), 1e-2f);
}

// A mesh of 2^18 triangles and more gets Embree's indexed leaves (accel.cpp): rays straight down
// onto a grid of unit quads, each cut into (a, b, c) and (a, c, d), hit the triangle under them.
TEST(Accel, LargeMeshWithIndexedLeavesHitsTheTriangleUnderTheRay) {
  const uint32_t n = 363;  // 2 * 363^2 = 263538 triangles
  auto scene = std::make_shared<Scene>();
  scene->materials.push_back(Material{});
  TriangleMesh& mesh = scene->mesh;
  for (uint32_t j = 0; j <= n; ++j)
    for (uint32_t i = 0; i <= n; ++i) mesh.positions.push_back(Vec3(float(i), float(j), 0));
  for (uint32_t j = 0; j < n; ++j)
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
      mesh.triangles.push_back({a, b, c});
      mesh.triangles.push_back({a, c, d});
    }
  mesh.materialIds.assign(mesh.triangles.size(), 0);
  ASSERT_GE(mesh.size(), size_t(1) << 18);
  const Accel accel{std::shared_ptr<const Scene>(scene)};
  int wrong = 0;
  for (int k = 0; k < 4096; ++k) {
    RandomStream random(5, k, 0);
    const Point2 at = random.get2D(), in = random.get2D();
    const uint32_t i = std::min(uint32_t(at.x * n), n - 1), j = std::min(uint32_t(at.y * n), n - 1);
    const bool upper = in.y > in.x;  // above the quad's diagonal: triangle (a, c, d)
    Hit hit;
    const Ray down{Vec3(i + in.x, j + in.y, 1), Vec3(0, 0, -1)};
    wrong += !accel.intersect(down, hit) || hit.index != 2 * (j * n + i) + upper ||
             std::abs(hit.t - 1) > 1e-6f;
  }
  EXPECT_EQ(wrong, 0);
}

}  // namespace
}  // namespace strata
