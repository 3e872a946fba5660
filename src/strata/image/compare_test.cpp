#include "strata/image/compare.h"

#include <gtest/gtest.h>

#include <cmath>

namespace strata {
namespace {

Image constant(float v, float variance) {
  Image image;
  image.width = 4;
  image.height = 2;
  image.rgb.assign(24, v);
  image.variance.assign(24, variance);
  return image;
}

TEST(Compare, MetricsFollowTheirFormulas) {
  const Image reference = constant(1.0f, 0.0f), test = constant(1.1f, 0.01f);
  const ImageComparison c = compareImages(test, reference);
  EXPECT_NEAR(c.mse, 0.01, 1e-6);
  EXPECT_NEAR(c.relMse, 0.01 / (1.0 + kRelMseEpsilon), 1e-6);
  EXPECT_NEAR(c.bias[1], 0.1, 1e-6);
  // σ of the mean difference over 8 pixels of variance 0.01: √(8·0.01)/8.
  ASSERT_TRUE(c.hasZ);
  EXPECT_NEAR(c.z[2], 0.1 / (std::sqrt(0.08) / 8), 1e-3);
}

TEST(Compare, DifferentSizesAreAnInputError) {
  Image a = constant(1, 0), b = constant(1, 0);
  b.width = 2;
  b.rgb.resize(12);
  EXPECT_THROW(compareImages(a, b), std::exception);
}

}  // namespace
}  // namespace strata
