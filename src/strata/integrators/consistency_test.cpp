// Every technique is unbiased: each preset × light selection × MIS heuristic × triangle sampling
// converges to the reference. On four small scenes each configuration's image is compared with a
// reference render (independent seed) block by block: z = (mean_t − mean_r) / √(Var_t + Var_r)
// with both variances measured from the samples, against a Šidák-corrected threshold over every
// comparison in this file. A deliberately biased variant (MIS weights scaled by 1.02) must fail
// the same test, so the test is shown to catch a 2 % bias.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "strata/integrators/presets.h"
#include "strata/scene/loader.h"
#include "tests/support/render.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

constexpr double kAlpha = 0.01;
constexpr int kBlock = 6;      // pixels per block side
constexpr int kFilmSide = 12;  // so 2 × 2 blocks
constexpr int kComparisonsPerImage = (kFilmSide / kBlock) * (kFilmSide / kBlock) * 3;

struct TestScene {
  const char* name;
  Scene scene;
  int referenceSpp;
  int testSpp;
};

Scene shrink(Scene scene, int maxDepth) {
  scene.settings.width = scene.settings.height = kFilmSide;
  scene.settings.maxDepth = maxDepth;
  return scene;
}

std::vector<TestScene> testScenes() {
  std::vector<TestScene> scenes;
  scenes.push_back({"furnace", shrink(loadSceneByPathOrName("furnace"), 6), 8192, 2048});
  scenes.push_back({"cornell-box", shrink(loadSceneByPathOrName("cornell-box"), 6), 16384, 1024});
  // A glossy plate under two lights of very different size.
  Scene glossy = shrink(loadSceneByPathOrName("two-lights"), 4);
  for (Material& m : glossy.materials)
    if (m.name == "floor") {
      m.type = MaterialType::Glossy;
      m.reflectance = Color(0.8f);
      m.roughness = 0.25f;
    }
  glossy.camera.lookAt = Vec3(1.5f, 0, 0);
  scenes.push_back({"glossy-two-lights", glossy, 8192, 1024});
  scenes.push_back(
      {"mirror-and-glass", shrink(loadSceneByPathOrName("cornell-spheres"), 8), 16384, 1024});
  return scenes;
}

struct Config {
  std::string name;
  IntegratorSettings settings;
};

std::vector<Config> configs() {
  std::vector<Config> out;
  for (const char* preset : {"bsdf", "nee", "mis"})
    for (LightSelection selection : {LightSelection::Uniform, LightSelection::Power})
      for (MisMode mis : {MisMode::Balance, MisMode::Power}) {
        IntegratorSettings s = findPreset(preset)->settings;
        if (std::string(preset) == "bsdf" &&
            (selection != LightSelection::Power || mis != MisMode::Balance))
          continue;  // light selection and heuristic do not matter without NEE
        if (std::string(preset) == "nee" && mis != MisMode::Balance) continue;
        if (std::string(preset) == "mis") s.mis = mis;
        s.lightSelection = selection;
        out.push_back(
            {std::string(preset) +
                 (s.nextEventEstimation ? selection == LightSelection::Power ? "-power" : "-uniform"
                                        : "") +
                 (std::string(preset) == "mis"
                      ? mis == MisMode::Power ? "-powerheuristic" : "-balance"
                      : ""),
             s});
      }
  IntegratorSettings spherical = findPreset("mis")->settings;
  spherical.triangleSampling = TriangleSampling::SphericalTriangle;
  out.push_back({"mis-spherical-triangles", spherical});
  IntegratorSettings uniformWithMis = findPreset("mis")->settings;
  uniformWithMis.directions = DirectionSampling::UniformHemisphere;
  out.push_back({"uniform-directions-mis", uniformWithMis});
  IntegratorSettings referenceWithRoulette = findPreset("reference")->settings;
  referenceWithRoulette.russianRoulette = true;
  out.push_back({"reference-rr", referenceWithRoulette});
  return out;
}

// The largest |z| over blocks and channels.
double maxBlockZ(const Film& test, const Film& reference, std::string* where) {
  double worst = 0;
  for (int by = 0; by < kFilmSide; by += kBlock)
    for (int bx = 0; bx < kFilmSide; bx += kBlock)
      for (int c = 0; c < 3; ++c) {
        double mt = 0, vt = 0, mr = 0, vr = 0;
        for (int y = by; y < by + kBlock; ++y)
          for (int x = bx; x < bx + kBlock; ++x) {
            mt += test.at(x, y).mean[c];
            vt += test.at(x, y).varianceOfMean(c);
            mr += reference.at(x, y).mean[c];
            vr += reference.at(x, y).varianceOfMean(c);
          }
        const double n = kBlock * kBlock;
        const double sigma = std::sqrt(vt + vr) / n;
        const double diff = (mt - mr) / n;
        // Two zero-variance images (e.g. a block that sees only black) must agree exactly.
        const double z = sigma > 0 ? diff / sigma : (std::fabs(diff) > 1e-9 ? INFINITY : 0.0);
        if (std::fabs(z) > std::fabs(worst)) {
          worst = z;
          *where = "block (" + std::to_string(bx) + ", " + std::to_string(by) + ") channel " +
                   std::to_string(c) + ": test " + std::to_string(mt / n) + " vs reference " +
                   std::to_string(mr / n);
        }
      }
  return std::fabs(worst);
}

TEST(Consistency, EveryConfigurationConvergesToTheReference) {
  const std::vector<TestScene> scenes = testScenes();
  const std::vector<Config> cfgs = configs();
  const double z =
      test::zThreshold(kAlpha, int(scenes.size() * cfgs.size()) * kComparisonsPerImage);
  for (const TestScene& ts : scenes) {
    IntegratorSettings reference = findPreset("reference")->settings;
    reference.maxDepth = ts.scene.settings.maxDepth;
    const auto ref = test::renderScene(ts.scene, reference, ts.referenceSpp, 0, 1000);
    for (const Config& cfg : cfgs) {
      IntegratorSettings s = cfg.settings;
      s.maxDepth = ts.scene.settings.maxDepth;
      const auto img = test::renderScene(ts.scene, s, ts.testSpp, 0, 1);
      std::string where;
      const double worst = maxBlockZ(img.film, ref.film, &where);
      EXPECT_LT(worst, z) << ts.name << " / " << cfg.name << ": |z| = " << worst << " at " << where;
    }
  }
}

// The same test, on the scenes where the reference is precise enough, must reject MIS weights
// that sum to 1.02 instead of 1.
TEST(Consistency, BiasedMisWeightsAreCaught) {
  const std::vector<TestScene> scenes = testScenes();
  const double z =
      test::zThreshold(kAlpha, int(scenes.size() * configs().size()) * kComparisonsPerImage);
  const TestScene& furnace = scenes[0];
  IntegratorSettings reference = findPreset("reference")->settings;
  reference.maxDepth = furnace.scene.settings.maxDepth;
  const auto ref = test::renderScene(furnace.scene, reference, furnace.referenceSpp, 0, 1000);
  IntegratorSettings biased = findPreset("mis")->settings;
  biased.maxDepth = furnace.scene.settings.maxDepth;
  biased.misWeightScaleForTests = 1.02f;
  const auto img = test::renderScene(furnace.scene, biased, furnace.testSpp, 0, 1);
  std::string where;
  EXPECT_GT(maxBlockZ(img.film, ref.film, &where), z) << "a 2 % bias went unnoticed";
}

}  // namespace
}  // namespace strata
