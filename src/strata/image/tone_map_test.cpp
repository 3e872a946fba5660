#include "strata/image/tone_map.h"

#include <gtest/gtest.h>

#include <cmath>

namespace strata {
namespace {

TEST(ToneMap, ClampAtZeroExposureIsTheOldPngMapping) {
  for (float v : {0.0f, 0.001f, 0.25f, 0.5f, 0.999f, 1.0f}) EXPECT_EQ(toDisplay(v, {}), v);
  EXPECT_EQ(toDisplay(3.0f, {}), 1.0f);
  EXPECT_EQ(toDisplay(-1.0f, {}), 0.0f);
}

TEST(ToneMap, ExposureScalesByTwoToTheStops) {
  EXPECT_FLOAT_EQ(toDisplay(0.25f, {1, ToneCurve::Clamp}), 0.5f);
  EXPECT_FLOAT_EQ(toDisplay(4.0f, {-3, ToneCurve::Clamp}), 0.5f);
}

// Narkowicz's ACES fit: 0 at 0, increasing, below 1 for any finite radiance, and at mid-grey
// 0.18 the curve's value 0.18 (2.51 · 0.18 + 0.03) / (0.18 (2.43 · 0.18 + 0.59) + 0.14).
TEST(ToneMap, AcesRollsHighlightsOffMonotonically) {
  const DisplayTransform aces{0, ToneCurve::Aces};
  EXPECT_EQ(toDisplay(0.0f, aces), 0.0f);
  const double x = 0.18;
  EXPECT_FLOAT_EQ(toDisplay(0.18f, aces),
                  float(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14)));
  float previous = 0;
  for (float v = 0.01f; v < 6.0f; v *= 1.1f) {
    const float y = toDisplay(v, aces);
    EXPECT_GT(y, previous) << v;
    EXPECT_LE(y, 1.0f) << v;
    previous = y;
  }
  EXPECT_LT(toDisplay(2.0f, aces), 1.0f) << "2 is not cut to white, as clamp cuts it";
}

}  // namespace
}  // namespace strata
