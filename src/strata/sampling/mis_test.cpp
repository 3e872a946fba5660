// The MIS heuristics at ordinary and at extreme densities: the weights of two strategies sum to
// one, and no pdf is large or small enough to turn a weight into NaN (a NaN sample is dropped by
// the renderer, which would bias the image).
#include "strata/sampling/mis.h"

#include <gtest/gtest.h>

#include <cmath>

namespace strata {
namespace {

TEST(Mis, HeuristicsMatchTheirDefinitions) {
  EXPECT_FLOAT_EQ(balanceHeuristic(1, 3), 0.25f);
  EXPECT_FLOAT_EQ(powerHeuristic(1, 3), 0.1f);  // 1 / (1 + 9)
  EXPECT_FLOAT_EQ(powerHeuristic(3, 1), 0.9f);
  EXPECT_EQ(balanceHeuristic(0, 1), 0.0f);  // a strategy that cannot produce the sample
  EXPECT_EQ(powerHeuristic(0, 1), 0.0f);
  EXPECT_EQ(powerHeuristic(2, 0), 1.0f);
}

// Pairs of pdfs whose squares overflow (1e20² = inf in float) or underflow (1e-30² = 0): the
// naive p²/(p² + q²) gives inf/inf or 0/0 = NaN there.
TEST(Mis, WeightsStayFiniteAndSumToOneAtExtremePdfs) {
  const float pdfs[] = {1e-30f, 1e-20f, 1e-3f, 1.0f, 1e3f, 1e19f, 1e20f, 1e30f};
  for (float a : pdfs)
    for (float b : pdfs) {
      for (auto heuristic : {balanceHeuristic, powerHeuristic}) {
        const float wa = heuristic(a, b), wb = heuristic(b, a);
        ASSERT_TRUE(std::isfinite(wa)) << a << " " << b;
        EXPECT_GE(wa, 0.0f);
        EXPECT_LE(wa, 1.0f);
        EXPECT_NEAR(wa + wb, 1.0f, 1e-6f) << a << " " << b;
      }
      if (a == b) {
        EXPECT_EQ(powerHeuristic(a, b), 0.5f) << a;
      }
    }
  // The naive form fails exactly where the guarded one is needed: the test can tell them apart.
  const float naive = (1e20f * 1e20f) / (1e20f * 1e20f + 1e20f * 1e20f);
  EXPECT_TRUE(std::isnan(naive));
  EXPECT_EQ(powerHeuristic(1e20f, 1e20f), 0.5f);
  EXPECT_EQ(powerHeuristic(1e-30f, 1e-30f), 0.5f);
  EXPECT_FLOAT_EQ(powerHeuristic(1e20f, 1e-30f), 1.0f);
  EXPECT_FLOAT_EQ(powerHeuristic(1e-30f, 1e20f), 0.0f);
}

}  // namespace
}  // namespace strata
