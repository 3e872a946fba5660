// Replicates: the combined film is exactly the mean of the replicates and the spread of their
// means; replicate 0 is the plain render; and the reason they exist, measured — the film's s²/n
// matches the true variance of a pixel's mean for independent samples and overstates it for
// Owen-scrambled Sobol, while the spread over independent replicates is that true variance.
#include "strata/driver/replicates.h"

#include <gtest/gtest.h>

#include <cmath>

#include "strata/scene/loader.h"
#include "tests/support/render.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

constexpr double kAlpha = 0.01;

Scene smallCornell(int side) {
  Scene scene = loadSceneByPathOrName("cornell-box");
  scene.settings.width = scene.settings.height = side;
  return scene;
}

TEST(Replicates, TheFilmHoldsTheReplicatesMeanAndSpread) {
  const Scene scene = smallCornell(8);
  Settings settings = test::presetSettings(scene, "mis");
  settings.spp = 8;
  settings.sampler = "sobol";
  const RenderScene rs(scene, settings);
  constexpr int kK = 3;
  const ReplicatedRender combined = renderReplicates(rs, kK, {});
  EXPECT_EQ(combined.replicates, kK);
  EXPECT_EQ(combined.stats.spp, 8);
  EXPECT_EQ(combined.stats.samples, uint64_t(kK) * 8 * 8 * 8);
  std::vector<Film> each;
  for (int k = 0; k < kK; ++k) {
    each.emplace_back(8, 8);
    render(rs, each.back(), {}, nullptr, uint32_t(k));
  }
  Film plain(8, 8);
  render(rs, plain, {});
  EXPECT_EQ(plain.meanRgb(), each[0].meanRgb()) << "replicate 0 is the plain render";
  EXPECT_NE(each[1].meanRgb(), each[0].meanRgb()) << "replicates are re-randomised";
  for (size_t i = 0; i < plain.pixels().size(); ++i)
    for (int c = 0; c < 3; ++c) {
      double m = 0, s2 = 0;
      for (const Film& f : each) m += f.pixels()[i].mean[c] / kK;
      for (const Film& f : each) s2 += std::pow(f.pixels()[i].mean[c] - m, 2) / (kK - 1);
      const PixelStats& p = combined.film.pixels()[i];
      EXPECT_EQ(p.count, uint64_t(kK));
      EXPECT_NEAR(p.mean[c], m, 1e-12 * (1 + m));
      EXPECT_NEAR(p.varianceOfMean(c), s2 / kK, 1e-9 * (1e-12 + s2));
    }
}

// Over R replicates of an 8 × 8 Cornell box at max-depth 1 (direct light, where QMC gains most):
// per pixel and channel the true variance of the pixel mean is estimated by the spread over the
// replicates, s²_R; the film's claim by the mean over replicates of its s²/n. Their sums over the
// image are compared by a z-test whose variance comes from the same data: Var(s²_R) ≈ 2 s⁴ / (R −
// 1) (a χ²_{R−1} spread) plus the spread of the film's claims / R.
struct VarianceClaim {
  double claimed, actual, z;
};

VarianceClaim filmClaimAgainstTruth(const std::string& sampler) {
  constexpr int kR = 48, kSide = 8;
  Scene scene = smallCornell(kSide);
  Settings settings = test::presetSettings(scene, "mis");
  settings.maxDepth = 1;
  settings.spp = 64;
  settings.sampler = sampler;
  const RenderScene rs(scene, settings);
  const size_t n = size_t(kSide) * kSide * 3;
  std::vector<double> sum(n, 0), sumSq(n, 0), claim(n, 0), claimSq(n, 0);
  for (int r = 0; r < kR; ++r) {
    Film film(kSide, kSide);
    render(rs, film, {}, nullptr, uint32_t(r));
    for (size_t i = 0; i < n; ++i) {
      const PixelStats& p = film.pixels()[i / 3];
      sum[i] += p.mean[i % 3];
      sumSq[i] += p.mean[i % 3] * p.mean[i % 3];
      claim[i] += p.varianceOfMean(int(i % 3));
      claimSq[i] += std::pow(p.varianceOfMean(int(i % 3)), 2);
    }
  }
  VarianceClaim v{0, 0, 0};
  double var = 0;
  for (size_t i = 0; i < n; ++i) {
    const double s2 = (sumSq[i] - sum[i] * sum[i] / kR) / (kR - 1);
    const double c = claim[i] / kR, cVar = (claimSq[i] / kR - c * c) / (kR - 1);
    v.actual += s2;
    v.claimed += c;
    var += 2 * s2 * s2 / (kR - 1) + cVar;
  }
  v.z = (v.claimed - v.actual) / std::sqrt(var);
  return v;
}

TEST(Replicates, FilmVarianceIsHonestForIndependentAndOverstatedForSobol) {
  const double z = test::zThreshold(kAlpha, 2);
  const VarianceClaim independent = filmClaimAgainstTruth("independent");
  const VarianceClaim sobol = filmClaimAgainstTruth("sobol");
  RecordProperty("independent_claim_over_truth",
                 std::to_string(independent.claimed / independent.actual));
  RecordProperty("sobol_claim_over_truth", std::to_string(sobol.claimed / sobol.actual));
  EXPECT_LT(std::fabs(independent.z), z) << independent.claimed / independent.actual;
  EXPECT_GT(sobol.z, z) << sobol.claimed / sobol.actual;
}

}  // namespace
}  // namespace strata
