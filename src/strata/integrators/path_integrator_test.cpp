// The furnace: the camera inside a closed box whose walls all have albedo a and emit Le inward.
// Every path vertex sees the same emission, so with at most D bounces the radiance is the
// geometric series L = Le · Σ_{k=0..D} a^k, exactly. The reference's uniform hemisphere sampling
// still has variance (the weight 2 cos θ fluctuates), so the check is a z-test against the
// measured standard error.
#include "strata/integrators/path_integrator.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <memory>

#include "strata/geometry/accel.h"
#include "strata/geometry/interaction.h"
#include "strata/lights/light_samplers.h"
#include "strata/scene/loader.h"
#include "tests/support/render.h"
#include "tests/support/sky.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

constexpr double kAlpha = 1e-5;  // ≈ 4.4 standard errors: a false alarm once in 100 000 runs

double furnaceRadiance(double albedo, double emission, int maxDepth) {
  double sum = 0, term = emission;
  for (int k = 0; k <= maxDepth; ++k, term *= albedo) sum += term;
  return sum;
}

Scene furnaceScene() {
  Scene scene = loadSceneByPathOrName("furnace");
  EXPECT_EQ(scene.materials.size(), 1u);
  EXPECT_FLOAT_EQ(scene.materials[0].as<DiffuseMaterial>()->albedo.x, 0.5f);
  EXPECT_FLOAT_EQ(scene.materials[0].emission.x, 1.0f);
  return scene;
}

struct FurnaceCase {
  int maxDepth;
  bool russianRoulette;
};

void PrintTo(const FurnaceCase& c, std::ostream* os) {
  *os << "max_depth " << c.maxDepth << (c.russianRoulette ? " with roulette" : "");
}

class Furnace : public testing::TestWithParam<FurnaceCase> {};

TEST_P(Furnace, MatchesTheGeometricSeries) {
  const Scene scene = furnaceScene();
  Settings settings = test::presetSettings(scene, "reference");
  settings.maxDepth = GetParam().maxDepth;
  settings.russianRoulette = GetParam().russianRoulette;
  const auto r = test::renderScene(scene, settings, 64);
  const double expected = furnaceRadiance(0.5, 1.0, settings.maxDepth);
  const double z = test::zThreshold(kAlpha);
  for (int c = 0; c < 3; ++c) {
    const test::Estimate e = test::imageMean(r.film, c);
    const double sigma = std::sqrt(e.variance);
    if (settings.maxDepth > 0) {
      EXPECT_GT(sigma, 0.0) << "uniform sampling must show variance";
    }
    EXPECT_NEAR(e.mean, expected, z * sigma + 1e-6) << "channel " << c;
    // The same test must reject the series truncated one bounce early: it can fail. (Past ~6
    // bounces a^D drops below the standard error of 64 spp, so the check would be meaningless.)
    if (settings.maxDepth > 0 && settings.maxDepth <= 5) {
      const double wrong = furnaceRadiance(0.5, 1.0, settings.maxDepth - 1);
      EXPECT_GT(std::fabs(e.mean - wrong), z * sigma) << "the test cannot tell depth D from D−1";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Depths, Furnace,
                         testing::Values(FurnaceCase{0, false}, FurnaceCase{1, false},
                                         FurnaceCase{2, false}, FurnaceCase{5, false},
                                         FurnaceCase{5, true}, FurnaceCase{12, true}),
                         [](const auto& info) {
                           return "depth" + std::to_string(info.param.maxDepth) +
                                  (info.param.russianRoulette ? "_rr" : "");
                         });

}  // namespace
}  // namespace strata

namespace strata {
namespace {

// Russian roulette must not mistake refraction's 1/η² radiance compression for lost energy
// (pbrt-v4's etaScale): inside a clear glass sphere nothing is absorbed, so a path that refracted
// in and reflected inside survives roulette with probability 1, though its throughput is 1/η².
TEST(RussianRoulette, RefractionIsNotAnEnergyLoss) {
  Scene scene;
  scene.name = "glass";
  Material glass;
  glass.name = "glass";
  glass.kind = DielectricMaterial{1.5f};
  scene.materials.push_back(glass);
  scene.spheres.push_back({{0, 0, 0}, 1, 0});
  scene.lights = {EnvironmentDesc{Color(1.0f)}};
  scene.camera = {{0, 0, -3}, {0, 0, 0}, {0, 1, 0}, 30};
  scene.settings.width = scene.settings.height = 9;
  Settings settings = test::presetSettings(scene, "mis");
  settings.maxDepth = 8;
  const RenderScene rs(scene, settings);
  const PathIntegrator integrator(rs);
  const AnySampler sampler = makeSampler(settings.sampler, {0, 1});
  int inside = 0;
  for (uint64_t i = 0; i < 40000; ++i) {
    std::vector<TraceVertex> trace;
    integrator.replaySample(sampler, {4, 4}, i, trace);
    // Vertices 0 (entering) and 1 (inside) are glass; roulette starts at vertex 2.
    for (const TraceVertex& v : trace) {
      if (v.depth < PathIntegrator::kRouletteDepth - 1 || v.material != "glass") continue;
      if (v.frontFace || v.throughput.x > 0.5f) continue;  // outside, or not compressed
      ++inside;
      EXPECT_EQ(v.survival, 1.0f) << "sample " << i << " vertex " << v.depth;
      // The throughput alone would have given q = 1/η² = 0.44: the test tells the rules apart.
      EXPECT_NEAR(v.throughput.x, 1 / (1.5f * 1.5f), 1e-5f);
    }
  }
  EXPECT_GT(inside, 20);  // internal reflections were reached often enough to matter
}

}  // namespace
}  // namespace strata

namespace strata {
namespace {

// Beer–Lambert inside a closed dielectric (KHR_materials_volume): a glass slab of thickness d
// absorbing σ_a per unit length, seen at normal incidence against an emitter of radiance 1 behind
// it, under a black sky. A path refracts in (probability 1 − F), crosses (τ = exp(−σ_a d)), and
// either refracts out to the emitter or reflects back (F) for another round trip, so with at most
// D bounces L = Σ_{k=0..(D−2)/2} (1 − F)² F^{2k} τ^{2k+1} exactly (the 1/η² of entering and the η²
// of leaving cancel). Every sample is one term, so the z-test uses the measured standard error.
struct SlabCase {
  Scene scene;
  Settings settings;
  static constexpr float kIor = 1.5f, kThickness = 1.0f;
  static constexpr int kMaxDepth = 12;
};

SlabCase absorbingSlab(const Color& absorption) {
  SlabCase c;
  Scene& scene = c.scene;
  scene.name = "absorbing-slab";
  Material glass, emitter;
  glass.name = "glass";
  glass.kind = DielectricMaterial{SlabCase::kIor};
  glass.absorption = absorption;
  emitter.name = "emitter";
  emitter.kind = DiffuseMaterial{Color(0.0f)};
  emitter.emission = Color(1.0f);
  scene.materials = {glass, emitter};
  TriangleMesh& mesh = scene.mesh;
  auto quad = [&](Vec3 a, Vec3 b, Vec3 c2, Vec3 d, uint32_t material) {
    const uint32_t first = uint32_t(mesh.positions.size());
    for (const Vec3& p : {a, b, c2, d}) mesh.positions.push_back(p);
    EXPECT_TRUE(mesh.addTriangle({first, first + 1, first + 2}, material, {}));
    EXPECT_TRUE(mesh.addTriangle({first, first + 2, first + 3}, material, {}));
  };
  // The slab: a closed box, counter-clockwise seen from outside (front faces outward).
  const float h = SlabCase::kThickness / 2, w = 2;
  quad({-w, -w, h}, {w, -w, h}, {w, w, h}, {-w, w, h}, 0);      // +z
  quad({-w, -w, -h}, {-w, w, -h}, {w, w, -h}, {w, -w, -h}, 0);  // −z
  quad({w, -w, -h}, {w, w, -h}, {w, w, h}, {w, -w, h}, 0);      // +x
  quad({-w, -w, -h}, {-w, -w, h}, {-w, w, h}, {-w, w, -h}, 0);  // −x
  quad({-w, w, -h}, {-w, w, h}, {w, w, h}, {w, w, -h}, 0);      // +y
  quad({-w, -w, -h}, {w, -w, -h}, {w, -w, h}, {-w, -w, h}, 0);  // −y
  // The emitter below, facing the slab (+z).
  quad({-4, -4, -3}, {4, -4, -3}, {4, 4, -3}, {-4, 4, -3}, 1);
  // Looking straight down at a spot 1e-3 wide: the rays' angles (< 1e-4 rad) change F and the
  // path length by parts in 1e-8, far below the test's resolution.
  scene.camera = {{0, 0, 10}, {0, 0, 0}, {0, 1, 0}, 0.005f};
  scene.settings.width = scene.settings.height = 4;
  c.settings = test::presetSettings(scene, "mis");
  c.settings.maxDepth = SlabCase::kMaxDepth;
  return c;
}

// The closed form above; `exitDistance` > 0 models a renderer that forgets to leave the medium on
// the way out and also absorbs over the gap to the emitter.
double slabRadiance(double sigma, double exitDistance = 0) {
  const double f = fresnelDielectric(1.0f, SlabCase::kIor),
               tau = std::exp(-sigma * SlabCase::kThickness);
  double sum = 0;
  for (int k = 0; 2 + 2 * k <= SlabCase::kMaxDepth; ++k)
    sum += (1 - f) * (1 - f) * std::pow(f, 2 * k) * std::pow(tau, 2 * k + 1);
  return sum * std::exp(-sigma * exitDistance);
}

TEST(Volume, AbsorbingSlabMatchesBeerLambertWithItsInternalReflections) {
  const Color sigma(0.5f, 1.0f, 2.0f);
  const SlabCase c = absorbingSlab(sigma);
  const test::Rendered r = test::renderScene(c.scene, c.settings, 20000);
  const double z = test::zThreshold(kAlpha, 2 * 3);
  for (int channel = 0; channel < 3; ++channel) {
    const test::Estimate e = test::imageMean(r.film, channel);
    const double se = std::sqrt(e.variance), expected = slabRadiance(sigma[channel]);
    EXPECT_GT(se, 0.0);
    EXPECT_NEAR(e.mean, expected, z * se) << "channel " << channel;
    // The test tells the rule apart from a medium that is never left: over the 2.5 to the
    // emitter it would absorb too.
    EXPECT_GT(std::fabs(e.mean - slabRadiance(sigma[channel], 2.5)), z * se) << channel;
  }
}

// Black rims (geometry/interaction.h): a white mirror plane whose normal map tilts the shading
// normal 60° sideways, seen at 1°–11° above the surface under a white sky of radiance 1. The mirror
// reflection about the mapped normal lies below the plane (its height is cos 120° · sin e < 0), so
// the leak rule used to drop every sample and the plane rendered black; with the bent normal every
// pixel is the sky's radiance times the reflectance, exactly 1 (no variance: one delta bounce).
TEST(PathIntegrator, GrazingNormalMappedMirrorReflectsTheSky) {
  Scene scene = test::skyPlaneScene(EnvironmentDesc(Color(1.0f)), 1);
  scene.materials[0].kind = MirrorMaterial{Color(1.0f)};
  // uv along x and z: T = +x, B = ns × T = −z; the map's (0, −0.866, 0.5) is ns' = (0, 0.5, 0.866).
  TriangleMesh& mesh = scene.mesh;
  mesh.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  mesh.uvIndices = mesh.triangles;
  scene.materials[0].textures.normal = 0;
  scene.textures.push_back(std::make_shared<const Texture>(
      Texture::constant({Color(0.5f, (1 - std::sqrt(3.0f) / 2) / 2, 0.75f), 1})));
  // Seen along ns' (whose mirror reflection of that view is the view: no bend), the mapped normal
  // is ns'; it reflects the view from the camera below the plane.
  const Vec3 nsMapped(0, 0.5f, std::sqrt(3.0f) / 2);
  const Accel accel(scene);
  Hit hit;
  const Ray alongNormal{Vec3(1, 0, 1) + nsMapped * 5, -nsMapped};
  ASSERT_TRUE(accel.intersect(alongNormal, hit));
  EXPECT_NEAR(length(makeSurfaceInteraction(scene, alongNormal, hit).ns - nsMapped), 0, 1e-3f);
  scene.camera = {{-9, 1, 0}, {0, 0, 0}, {0, 1, 0}, 10};
  const Vec3 wo = normalize(Vec3(-9, 1, 0));
  EXPECT_LT((nsMapped * (2 * dot(nsMapped, wo)) - wo).y, 0);
  scene.settings.width = scene.settings.height = 16;
  for (const char* preset : {"bsdf", "mis"}) {
    SCOPED_TRACE(preset);
    const Film film = test::renderScene(scene, test::presetSettings(scene, preset), 4).film;
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x)
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(film.at(x, y).mean[c], 1.0, 1e-5) << x << ", " << y;
  }
}

// The light BVH, counting its picks (atomically: the renders run on every thread).
class CountingLightSampler : public LightSampler {
 public:
  CountingLightSampler(LightList lights, std::atomic<uint64_t>& picks)
      : inner_(findLightSampler("bvh")->make(lights)), picks_(picks) {}
  std::optional<SampledLight> sample(const LightSampleContext& ctx, uint64_t u) const override {
    ++picks_;
    return inner_->sample(ctx, u);
  }
  float pmf(const LightSampleContext& ctx, const Light& light) const override {
    return inner_->pmf(ctx, light);
  }

 private:
  std::unique_ptr<LightSampler> inner_;
  std::atomic<uint64_t>& picks_;
};

// NEE skips the light pick where the BSDF is 0 in every direction (a black diffuse:
// reflectsNothing), and the image stays the same to the bit. The twin that keeps the pick is a
// black glossy material (reflectance 0: eval 0 everywhere too, but no reflectsNothing), so the
// two renders differ only in whether NEE ran at the black vertices: the picks must fall and the
// images must not change. many-lights' emitter quads are black diffuse, as in a real render;
// then every material black: no pick at all, against > 0 for the black glossy twin.
TEST(PathIntegrator, NeeMakesNoLightPickWhereTheBsdfIsBlackAndTheImageStaysTheSame) {
  Scene lit = loadSceneByPathOrName("many-lights:16");
  lit.settings.width = 32;
  lit.settings.height = 24;
  auto blackGlossy = [](Scene scene, bool emittersOnly) {
    for (Material& m : scene.materials)
      if (!emittersOnly || m.isEmissive()) m.kind = GlossyMaterial{Color(0.0f), 0.3f};
    return scene;
  };
  auto blackDiffuse = [](Scene scene) {
    for (Material& m : scene.materials) m.kind = DiffuseMaterial{Color(0.0f)};
    return scene;
  };
  auto render = [](const Scene& scene, uint64_t& picks) {
    std::atomic<uint64_t> count{0};
    const auto r = test::renderScene(scene, test::presetSettings(scene, "mis"), 4, 0, 3,
                                     [&](LightList lights) -> std::unique_ptr<LightSampler> {
                                       return std::make_unique<CountingLightSampler>(lights, count);
                                     });
    picks = count;
    return r.film;
  };
  size_t emitters = 0;
  for (const Material& m : lit.materials)
    if (m.isEmissive())
      emitters += m.as<DiffuseMaterial>() && isBlack(m.as<DiffuseMaterial>()->albedo);
  ASSERT_GT(emitters, 0u);  // the premise: black diffuse emitter quads

  uint64_t picksDiffuse = 0, picksGlossy = 0;
  const Film diffuse = render(lit, picksDiffuse),
             glossy = render(blackGlossy(lit, true), picksGlossy);
  EXPECT_LT(picksDiffuse, picksGlossy);
  EXPECT_GT(picksDiffuse, 0u);
  size_t differing = 0, lightPixels = 0;
  for (size_t i = 0; i < diffuse.pixels().size(); ++i) {
    const PixelStats &a = diffuse.pixels()[i], &b = glossy.pixels()[i];
    differing += std::memcmp(a.mean, b.mean, sizeof a.mean) != 0 ||
                 std::memcmp(a.m2, b.m2, sizeof a.m2) != 0;
    lightPixels += a.mean[0] > 0;
  }
  EXPECT_EQ(differing, 0u);
  EXPECT_GT(lightPixels, diffuse.pixels().size() / 2);  // a lit image, not an empty one

  uint64_t picksAllDiffuse = 0, picksAllGlossy = 0;
  render(blackDiffuse(lit), picksAllDiffuse);
  render(blackGlossy(lit, false), picksAllGlossy);
  EXPECT_EQ(picksAllDiffuse, 0u);
  EXPECT_GT(picksAllGlossy, 0u);
}

}  // namespace
}  // namespace strata
