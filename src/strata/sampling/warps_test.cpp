#include "strata/sampling/warps.h"

#include <gtest/gtest.h>

#include <cmath>

#include "strata/core/random.h"
#include "tests/support/chi2.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

using test::Chi2Options;
using test::chi2TestDirections;

constexpr double kAlpha = 0.01;
// Šidák over the χ² cases of this file, so the file as a whole has a 1 % false-alarm rate.
constexpr int kChi2Cases = 4;
const double kCaseAlpha = test::sidakAlpha(kAlpha, kChi2Cases);

TEST(Warps, UniformHemisphereMatchesItsPdf) {
  const auto r =
      chi2TestDirections([](Point2 u) { return std::optional(sampleUniformHemisphere(u)); },
                         [](const Vec3& w) { return pdfUniformHemisphere(w); });
  EXPECT_TRUE(r.passes(kCaseAlpha)) << r.describe();
  EXPECT_NEAR(r.pdfIntegral, 1.0, 1e-3) << r.describe();
}

TEST(Warps, CosineHemisphereMatchesItsPdf) {
  const auto r =
      chi2TestDirections([](Point2 u) { return std::optional(sampleCosineHemisphere(u)); },
                         [](const Vec3& w) { return pdfCosineHemisphere(w); });
  EXPECT_TRUE(r.passes(kCaseAlpha)) << r.describe();
  EXPECT_NEAR(r.pdfIntegral, 1.0, 1e-3) << r.describe();
}

TEST(Warps, UniformSphereMatchesItsPdf) {
  const auto r = chi2TestDirections([](Point2 u) { return std::optional(sampleUniformSphere(u)); },
                                    [](const Vec3& w) { return pdfUniformSphere(w); });
  EXPECT_TRUE(r.passes(kCaseAlpha)) << r.describe();
  EXPECT_NEAR(r.pdfIntegral, 1.0, 1e-3) << r.describe();
}

TEST(Warps, UniformConeMatchesItsPdf) {
  const float cosThetaMax = 0.8f;  // a bin edge of the 20 cos θ bins
  const auto r = chi2TestDirections(
      [&](Point2 u) { return std::optional(sampleUniformCone(u, cosThetaMax)); },
      [&](const Vec3& w) { return w.z >= cosThetaMax ? pdfUniformCone(cosThetaMax) : 0.0; });
  EXPECT_TRUE(r.passes(kCaseAlpha)) << r.describe();
  EXPECT_NEAR(r.pdfIntegral, 1.0, 1e-3) << r.describe();
}

// The χ² test must be able to fail: uniform samples against the cosine pdf are rejected.
TEST(Warps, Chi2RejectsAWrongPdf) {
  Chi2Options o;
  o.sampleCount = 100'000;
  const auto r =
      chi2TestDirections([](Point2 u) { return std::optional(sampleUniformHemisphere(u)); },
                         [](const Vec3& w) { return pdfCosineHemisphere(w); }, o);
  EXPECT_FALSE(r.passes(kCaseAlpha)) << r.describe();
}

TEST(Warps, UniformTriangleIsUniformAndInside) {
  // Barycentrics must stay inside, and the sub-triangle b0 > 1/2 must get a quarter of the mass.
  constexpr int n = 200'000;
  int corner = 0;
  for (int k = 0; k < n; ++k) {
    RandomStream s(3, 0, k);
    const Point2 b = sampleUniformTriangle(s.get2D());
    ASSERT_GE(b.x, 0.0f);
    ASSERT_GE(b.y, 0.0f);
    ASSERT_LE(b.x + b.y, 1.0f + 1e-6f);
    corner += b.x > 0.5f;
  }
  const double p = 0.25, sigma = std::sqrt(p * (1 - p) / n);
  EXPECT_NEAR(corner / double(n), p, test::zThreshold(kAlpha) * sigma);
}

}  // namespace
}  // namespace strata
