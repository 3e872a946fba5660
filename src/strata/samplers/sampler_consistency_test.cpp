// Correlated samplers converge to the independent image. A stratified or QMC pixel's samples are
// not independent, so the film's s²/n is no error bar for them; independent replicates are: K
// renders with independent seeds (independent scrambles and permutations), whose block means
// vary as the estimator does. z = (mean of replicates − reference) / √(s²_K/K + Var_ref), the
// reference an `independent` render (whose s²/n is valid), Šidák over every comparison here.
// The lecture's warning must show as a failure: `stratified-unpadded` is biased where dimensions
// couple. And the wrong light samplers must fail under `sobol` and `zsobol` too.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "strata/scene/loader.h"
#include "tests/support/render.h"
#include "tests/support/stats.h"
#include "tests/support/wrong_light_samplers.h"

namespace strata {
namespace {

constexpr double kAlpha = 0.01;
constexpr int kFilm = 12, kBlock = 6, kReplicates = 16, kSpp = 256;
constexpr int kBlocks = (kFilm / kBlock) * (kFilm / kBlock) * 3;

Scene smallScene(const char* name) {
  Scene scene = loadSceneByPathOrName(name);
  scene.settings.width = scene.settings.height = kFilm;
  scene.settings.maxDepth = 6;
  return scene;
}

// Per block and channel: the mean over replicates and the variance of that mean.
struct BlockEstimate {
  std::vector<double> mean, variance;
};

double blockMean(const Film& film, int bx, int by, int c) {
  double sum = 0;
  for (int y = by; y < by + kBlock; ++y)
    for (int x = bx; x < bx + kBlock; ++x) sum += film.at(x, y).mean[c];
  return sum / (kBlock * kBlock);
}

BlockEstimate replicates(const Scene& scene, const Settings& settings,
                         const RenderScene::LightSamplerFactory& lightSampler = {}) {
  std::vector<std::vector<double>> values(kBlocks);
  for (int k = 0; k < kReplicates; ++k) {
    const auto r = test::renderScene(scene, settings, kSpp, 0, 100 + k, lightSampler);
    int b = 0;
    for (int by = 0; by < kFilm; by += kBlock)
      for (int bx = 0; bx < kFilm; bx += kBlock)
        for (int c = 0; c < 3; ++c) values[b++].push_back(blockMean(r.film, bx, by, c));
  }
  BlockEstimate e;
  for (const std::vector<double>& v : values) {
    double m = 0, s2 = 0;
    for (double x : v) m += x / kReplicates;
    for (double x : v) s2 += (x - m) * (x - m) / (kReplicates - 1);
    e.mean.push_back(m);
    e.variance.push_back(s2 / kReplicates);
  }
  return e;
}

BlockEstimate independentReference(const Scene& scene) {
  const auto r = test::renderScene(scene, test::presetSettings(scene, "mis"), 8192, 0, 7);
  BlockEstimate e;
  for (int by = 0; by < kFilm; by += kBlock)
    for (int bx = 0; bx < kFilm; bx += kBlock)
      for (int c = 0; c < 3; ++c) {
        double v = 0;
        for (int y = by; y < by + kBlock; ++y)
          for (int x = bx; x < bx + kBlock; ++x) v += r.film.at(x, y).varianceOfMean(c);
        e.mean.push_back(blockMean(r.film, bx, by, c));
        e.variance.push_back(v / double(kBlock * kBlock * kBlock * kBlock));
      }
  return e;
}

double worstZ(const BlockEstimate& t, const BlockEstimate& r) {
  double worst = 0;
  for (size_t b = 0; b < t.mean.size(); ++b)
    worst = std::max(worst,
                     std::fabs(t.mean[b] - r.mean[b]) / std::sqrt(t.variance[b] + r.variance[b]));
  return worst;
}

const char* const kScenes[] = {"cornell-box", "veach-mis", "dof", "motion"};
// Every registered sampler but the first (independent, the reference) and those biased on
// purpose (stratified-unpadded, rejected below).
const std::vector<std::string> kSamplers = [] {
  std::vector<std::string> names;
  for (const SamplerInfo& info : samplerInfos())
    if (&info != &samplerInfos().front() && !info.biased) names.emplace_back(info.name);
  return names;
}();

// The deliberately wrong twins, each rejected under each QMC sampler.
struct Twin {
  const char* name;
  RenderScene::LightSamplerFactory make;
};
const Twin kTwins[] = {
    // MIS weights that sum to (p_l + p_b) / (1.02 p_l + p_b) instead of 1: up to 2 % low.
    {"pmf_overstated_2_percent", test::make<test::OverstatedLightArray>()},
    {"mis_forgets_the_pmf", test::make<test::ForgottenPmfLightArray>()},
};
const char* const kTwinSamplers[] = {"sobol", "zsobol"};

// Honest comparisons (scenes × samplers), the twins, the unpadded Cornell box and the three
// samplers of the soft-shadow demonstration share one false-alarm budget.
const double kZ = test::zThreshold(kAlpha, int(std::size(kScenes) * std::size(kSamplers) +
                                               std::size(kTwins) * std::size(kTwinSamplers) + 4) *
                                               kBlocks);

TEST(SamplerConsistency, CorrelatedSamplersConvergeToTheIndependentImage) {
  for (const char* name : kScenes) {
    const Scene scene = smallScene(name);
    const BlockEstimate reference = independentReference(scene);
    for (const std::string& sampler : kSamplers) {
      Settings settings = test::presetSettings(scene, "mis");
      settings.sampler = sampler;
      const double z = worstZ(replicates(scene, settings), reference);
      EXPECT_LT(z, kZ) << name << " / " << sampler;
      RecordProperty(std::string(name) + "_" + sampler, std::to_string(z));
    }
  }
}

// The lecture's problem with stratifying several dimensions: without padding, light, lens and
// direction strata move together, and the replicate test rejects the result.
TEST(SamplerConsistency, UnpaddedStratificationIsBiased) {
  const Scene scene = smallScene("cornell-box");
  Settings settings = test::presetSettings(scene, "mis");
  settings.sampler = "stratified-unpadded";
  const double z = worstZ(replicates(scene, settings), independentReference(scene));
  EXPECT_GT(z, kZ);
  RecordProperty("unpadded", std::to_string(z));
}

// The lecture's demonstration, on the effect it names: a soft shadow (an area light behind a
// sphere) seen through a thin lens, direct light only. Without padding, a sample's film, lens and
// light-point strata are one and the same, so where the shading point (film × lens) and the point
// on the light decide the shadow together, their coupling biases the image — smoothly, so the
// error has structure: neighbouring pixels err alike. Padded strata remove both (as does the
// control, `independent`). Measured: the
// replicate z-test, and the correlation of horizontally and vertically adjacent pixels' errors
// (independent errors: ≈ 0 with standard error 1/√pairs).
// The built-in scene soft-shadow-lens (its max depth is 1).
Scene softShadowThroughALens() {
  Scene scene = loadSceneByPathOrName("soft-shadow-lens");
  scene.settings.width = scene.settings.height = kFilm;
  return scene;
}

double neighbourErrorCorrelation(const Film& test, const Film& reference) {
  std::vector<double> a, b;
  auto error = [&](int x, int y) { return test.at(x, y).mean[0] - reference.at(x, y).mean[0]; };
  for (int y = 0; y < kFilm; ++y)
    for (int x = 0; x < kFilm; ++x) {
      if (x + 1 < kFilm) a.push_back(error(x, y)), b.push_back(error(x + 1, y));
      if (y + 1 < kFilm) a.push_back(error(x, y)), b.push_back(error(x, y + 1));
    }
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i] / a.size(), mb += b[i] / b.size();
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

TEST(SamplerConsistency, UnpaddedStrataCoupleLensAndLightPaddedDoNot) {
  const Scene scene = softShadowThroughALens();
  const BlockEstimate reference = independentReference(scene);
  const Film referenceFilm =
      test::renderScene(scene, test::presetSettings(scene, "mis"), 8192, 0, 7).film;
  constexpr int kCorrelationRenders = 4;
  const int pairs = kCorrelationRenders * 2 * kFilm * (kFilm - 1);
  const double zCorrelation = test::zThreshold(kAlpha, 2);
  for (const char* sampler : {"independent", "stratified", "stratified-unpadded"}) {
    Settings settings = test::presetSettings(scene, "mis");
    settings.sampler = sampler;
    const double z = worstZ(replicates(scene, settings), reference);
    // Averaged over 4 independent renders: standard error 1/√(4 · pairs) when errors are
    // independent.
    double correlation = 0;
    for (int seed = 0; seed < kCorrelationRenders; ++seed)
      correlation +=
          neighbourErrorCorrelation(test::renderScene(scene, settings, kSpp, 0, 100 + seed).film,
                                    referenceFilm) /
          kCorrelationRenders;
    RecordProperty(std::string(sampler) + "_z", std::to_string(z));
    RecordProperty(std::string(sampler) + "_error_correlation", std::to_string(correlation));
    if (std::string(sampler) != "stratified-unpadded") {  // and `independent`, the control
      EXPECT_LT(z, kZ);
      EXPECT_LT(std::fabs(correlation) * std::sqrt(pairs), zCorrelation) << correlation;
    } else {
      EXPECT_GT(z, kZ);
      EXPECT_GT(correlation * std::sqrt(pairs), zCorrelation) << correlation;
    }
  }
}

// Replicates keep the test's power under QMC: the twins are rejected with `sobol` and `zsobol` as
// they are with `independent` (on the furnace, whose every wall is a light, as in
// consistency_test.cpp).
TEST(SamplerConsistency, WrongTwinsAreCaughtUnderQmc) {
  const Scene scene = smallScene("furnace");
  const BlockEstimate reference = independentReference(scene);
  for (const Twin& twin : kTwins)
    for (const char* sampler : kTwinSamplers) {
      Settings settings = test::presetSettings(scene, "mis");
      settings.sampler = sampler;
      const double z = worstZ(replicates(scene, settings, twin.make), reference);
      EXPECT_GT(z, kZ) << twin.name << " / " << sampler;
      RecordProperty(std::string(twin.name) + "_" + sampler, std::to_string(z));
    }
}

}  // namespace
}  // namespace strata
