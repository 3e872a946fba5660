#include "strata/driver/renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "strata/integrators/path_integrator.h"
#include "strata/scene/loader.h"
#include "tests/support/render.h"

namespace strata {
namespace {

TEST(Renderer, PassesDoubleUpToTheCapAndHitTheTarget) {
  std::vector<int> passes;
  for (int done = 0, k = 0; done < 200; ++k) {
    passes.push_back(samplesInPass(k, done, 200, 64));
    done += passes.back();
  }
  EXPECT_EQ(passes, (std::vector<int>{1, 2, 4, 8, 16, 32, 64, 64, 9}));
}

// A budget is a promise (issue 23: --time-budget 4 took 8 s): at a steady rate, the planned
// passes end within one spp's time of the budget, where doubling alone overran it by a whole pass.
TEST(Renderer, PlannedPassesFitTheBudgetAtTheMeasuredRate) {
  const double secondsPerSpp = 0.13, budget = 4;  // 512² of the Cornell box on two cores
  double now = 0;
  int done = 0;
  std::vector<int> passes;
  for (int k = 0;; ++k) {
    const int n =
        plannedSamplesInPass(k, done, kMaxSpp, 64, budget - now, k == 0 ? 0 : secondsPerSpp);
    if (n == 0) break;
    passes.push_back(n);
    // The renderer's tile check ends the last pass at the deadline.
    now = std::min(budget, now + n * secondsPerSpp);
    done += n;
  }
  // 1 + 2 + 4 + 8 spp end at 1.95 s; 15 more fit in the 2.05 s left (doubling: 16, to 4.03 s,
  // or at a slightly faster rate 32, to twice the budget); one spp is cut at the deadline.
  EXPECT_EQ(passes, (std::vector<int>{1, 2, 4, 8, 15, 1}));
  int full = 0;
  for (size_t i = 0; i + 1 < passes.size(); ++i) full += passes[i];
  EXPECT_LE(full * secondsPerSpp, budget) << "every pass but the last fits whole";
  EXPECT_EQ(plannedSamplesInPass(5, 31, kMaxSpp, 64, 0.5, secondsPerSpp), 3);
  EXPECT_EQ(plannedSamplesInPass(5, 31, kMaxSpp, 64, 0.05, secondsPerSpp), 1);
  EXPECT_EQ(plannedSamplesInPass(5, 31, kMaxSpp, 64, 0, secondsPerSpp), 0);
  EXPECT_EQ(plannedSamplesInPass(5, 31, 40, 64, 100, secondsPerSpp), 9) << "the spp target";
}

// The budget ends a pass between tiles: a budget shorter than the first pass leaves pixels
// without samples rather than running the pass to its end.
TEST(Renderer, TheBudgetStopsAPassBetweenTiles) {
  Scene scene = loadSceneByPathOrName("cornell-box");
  scene.settings.width = 256;
  scene.settings.height = 256;
  Settings settings = test::presetSettings(scene, "mis");
  settings.spp = 64;
  const RenderScene rs(std::move(scene), settings);
  Film film(256, 256);
  RenderControl control;
  control.timeBudgetSeconds = 1e-6;  // shorter than any tile of 256 paths
  const RenderStats stats = render(rs, film, control);
  EXPECT_TRUE(stats.budgetExhausted);
  EXPECT_EQ(film.minSamples(), 0u);
  EXPECT_LT(stats.samples, uint64_t(256) * 256);
}

// Same seed, different thread counts: every pixel's statistics must be identical to the bit.
TEST(Renderer, ImageIsBitIdenticalForAnyThreadCount) {
  Scene scene = loadSceneByPathOrName("cornell-box");
  scene.settings.width = 48;
  scene.settings.height = 40;
  Settings settings = test::presetSettings(scene, "reference");
  settings.maxDepth = 8;
  const auto one = test::renderScene(scene, settings, 6, 1, 7);
  const auto two = test::renderScene(scene, settings, 6, 2, 7);
  const auto three = test::renderScene(scene, settings, 6, 3, 7);
  EXPECT_EQ(one.stats.rays, two.stats.rays);
  size_t differing = 0;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 48; ++x) {
      const PixelStats &a = one.film.at(x, y), &b = two.film.at(x, y), &c = three.film.at(x, y);
      differing += std::memcmp(a.mean, b.mean, sizeof a.mean) != 0 ||
                   std::memcmp(a.m2, b.m2, sizeof a.m2) != 0 ||
                   std::memcmp(a.mean, c.mean, sizeof a.mean) != 0;
    }
  EXPECT_EQ(differing, 0u);
  // …and a different seed gives a different image (the seed is really used).
  const auto other = test::renderScene(scene, settings, 6, 2, 8);
  EXPECT_NE(other.film.meanRgb(), one.film.meanRgb());
}

TEST(Renderer, CountsSamplesAndRays) {
  Scene scene = loadSceneByPathOrName("furnace");
  Settings settings = test::presetSettings(scene, "reference");
  settings.maxDepth = 3;
  const auto r = test::renderScene(scene, settings, 5);
  EXPECT_EQ(r.stats.spp, 5);
  EXPECT_EQ(r.stats.samples, 32u * 32u * 5u);
  // In a closed box every path takes exactly max_depth + 1 ray queries, none of them shadow rays.
  EXPECT_EQ(r.stats.rays, r.stats.samples * 4);
  EXPECT_EQ(r.stats.shadowRays, 0u);
  EXPECT_EQ(r.film.at(3, 4).count, 5u);

  // With NEE (and no roulette) the same paths plus one shadow ray at most per vertex below
  // max_depth: the count the bench splits its ray mix by.
  settings = test::presetSettings(scene, "nee");
  settings.maxDepth = 3;
  settings.russianRoulette = false;
  const auto nee = test::renderScene(scene, settings, 5);
  EXPECT_GT(nee.stats.shadowRays, 0u);
  EXPECT_LE(nee.stats.shadowRays, nee.stats.samples * 3);
  EXPECT_EQ(nee.stats.rays, nee.stats.samples * 4 + nee.stats.shadowRays);
}

}  // namespace
}  // namespace strata

namespace strata {
namespace {

// Any single sample can be replayed, with every sampler: sample i of pixel p, traced on its own,
// is exactly the value the render added (with 1 spp, the pixel's mean).
class Replay : public testing::TestWithParam<std::string> {};

TEST_P(Replay, AnySampleCanBeReplayed) {
  Scene scene = loadSceneByPathOrName("cornell-spheres");
  scene.settings.width = 24;
  scene.settings.height = 20;
  Settings settings = test::presetSettings(scene, "mis");
  settings.maxDepth = 10;
  settings.sampler = GetParam();
  const auto rendered = test::renderScene(scene, settings, 1, 2, 3);
  settings.seed = 3;
  settings.spp = 1;
  const RenderScene renderScene(scene, settings);
  const PathIntegrator integrator(renderScene);
  const AnySampler sampler = makeSampler(settings);
  int nonBlack = 0;
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 24; ++x) {
      std::vector<TraceVertex> trace;
      const Color L = integrator.replaySample(sampler, {x, y}, 0, trace);
      ASSERT_EQ(double(L.x), rendered.film.at(x, y).mean[0]) << x << " " << y;
      ASSERT_EQ(double(L.z), rendered.film.at(x, y).mean[2]) << x << " " << y;
      if (!isBlack(L)) {
        ASSERT_FALSE(trace.empty());
      }
      nonBlack += !isBlack(L);
    }
  EXPECT_GT(nonBlack, 24 * 20 / 2);
}

std::vector<std::string> samplerNames() {
  std::vector<std::string> names;
  for (const SamplerInfo& info : samplerInfos()) names.emplace_back(info.name);
  return names;
}

INSTANTIATE_TEST_SUITE_P(Samplers, Replay, testing::ValuesIn(samplerNames()), [](const auto& info) {
  std::string name = info.param;
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
});

// Every sampler gives a bit-identical image for any thread count.
TEST(Renderer, EverySamplerIsBitIdenticalForAnyThreadCount) {
  Scene scene = loadSceneByPathOrName("cornell-spheres");
  scene.settings.width = 20;
  scene.settings.height = 16;
  for (const std::string& name : samplerNames()) {
    Settings settings = test::presetSettings(scene, "mis");
    settings.sampler = name;
    settings.maxDepth = 8;
    const auto one = test::renderScene(scene, settings, 4, 1, 3);
    const auto two = test::renderScene(scene, settings, 4, 2, 3);
    EXPECT_EQ(one.film.meanRgb(), two.film.meanRgb()) << name;
    EXPECT_EQ(one.film.varianceOfMeanRgb(), two.film.varianceOfMeanRgb()) << name;
  }
}

// Path guiding's trees are integer sums (guiding/sd_tree.h): a guided render past its training is
// bit-identical for any thread count too — and differs from the unguided one (guiding acts).
TEST(Renderer, GuidedImageIsBitIdenticalForAnyThreadCount) {
  Scene scene = loadSceneByPathOrName("cornell-box");
  scene.settings.width = 24;
  scene.settings.height = 20;
  Settings settings = test::presetSettings(scene, "mis");
  settings.maxDepth = 8;
  settings.guiding = true;
  const auto one = test::renderScene(scene, settings, 40, 1, 3);
  const auto two = test::renderScene(scene, settings, 40, 2, 3);
  const auto three = test::renderScene(scene, settings, 40, 3, 3);
  EXPECT_EQ(one.film.meanRgb(), two.film.meanRgb());
  EXPECT_EQ(one.film.meanRgb(), three.film.meanRgb());
  EXPECT_EQ(one.film.varianceOfMeanRgb(), three.film.varianceOfMeanRgb());
  EXPECT_GT(one.stats.guideBytes, 0u);
  settings.guiding = false;
  EXPECT_NE(test::renderScene(scene, settings, 40, 2, 3).film.meanRgb(), one.film.meanRgb());
}

}  // namespace
}  // namespace strata
