// The furnace: the camera inside a closed box whose walls all have albedo a and emit Le inward.
// Every path vertex sees the same emission, so with at most D bounces the radiance is the
// geometric series L = Le · Σ_{k=0..D} a^k, exactly. The reference's uniform hemisphere sampling
// still has variance (the weight 2 cos θ fluctuates), so the check is a z-test against the
// measured standard error.
#include "strata/integrators/path_integrator.h"

#include <gtest/gtest.h>

#include <cmath>

#include "strata/scene/loader.h"
#include "tests/support/render.h"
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
