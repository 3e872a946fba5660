// pbrt-v4's sky maps: the equal-area square mapping at hand-computed directions, its equal-area
// property (χ² of uniform directions over the square's cells, which the plain octahedral map —
// the wrong twin — fails), and where the resampled sky shows the source's texels.
#include "strata/scene/pbrt_sky.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "strata/core/random.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

void expectNear(Point2 a, Point2 b) {
  EXPECT_NEAR(a.x, b.x, 1e-6f);
  EXPECT_NEAR(a.y, b.y, 1e-6f);
}

TEST(PbrtSky, EqualAreaSquareAtHandComputedDirections) {
  expectNear(equalAreaSphereToSquare({0, 0, 1}), {0.5f, 0.5f});
  expectNear(equalAreaSphereToSquare({1, 0, 0}), {1, 0.5f});
  expectNear(equalAreaSphereToSquare({-1, 0, 0}), {0, 0.5f});
  expectNear(equalAreaSphereToSquare({0, 1, 0}), {0.5f, 1});
  expectNear(equalAreaSphereToSquare({0, 0, -1}), {1, 1});
  // On the equator at 45°: r = 1, φ' = 1/2, so u = v = 1/2 → (3/4, 3/4).
  expectNear(equalAreaSphereToSquare(normalize(Vec3(1, 1, 0))), {0.75f, 0.75f});
}

// Uniform directions land uniformly on the square: 8 × 8 cells, N = 64000, χ² with 63 degrees
// of freedom at α = 0.01. The octahedral map without the equal-area correction must fail.
double uniformityP(const std::function<Point2(const Vec3&)>& map) {
  constexpr int kCells = 8, kN = 64000;
  std::vector<int> count(kCells * kCells, 0);
  RandomStream rng(7, 0, 0);
  for (int i = 0; i < kN; ++i) {
    const Point2 u = rng.get2D();
    const float z = 1 - 2 * u.x, r = std::sqrt(std::max(0.0f, 1 - z * z)), phi = 2 * kPi * u.y;
    const Point2 st = map({r * std::cos(phi), r * std::sin(phi), z});
    const int x = std::clamp(int(st.x * kCells), 0, kCells - 1);
    const int y = std::clamp(int(st.y * kCells), 0, kCells - 1);
    ++count[size_t(y * kCells + x)];
  }
  const double expected = double(kN) / (kCells * kCells);
  double chi2 = 0;
  for (int c : count) chi2 += (c - expected) * (c - expected) / expected;
  return test::gammaQ(0.5 * (kCells * kCells - 1), 0.5 * chi2);
}

TEST(PbrtSky, TheSquareIsEqualArea) {
  EXPECT_GT(uniformityP(equalAreaSphereToSquare), 0.01);
  // The plain octahedral map (|x| + |y| + |z| = 1 projected): not equal-area.
  const auto octahedral = [](const Vec3& d) {
    const float l1 = std::fabs(d.x) + std::fabs(d.y) + std::fabs(d.z);
    float u = d.x / l1, v = d.y / l1;
    if (d.z < 0) {
      const float uu = (1 - std::fabs(v)) * std::copysign(1.0f, u);
      v = (1 - std::fabs(u)) * std::copysign(1.0f, v);
      u = uu;
    }
    return Point2{0.5f * (u + 1), 0.5f * (v + 1)};
  };
  EXPECT_LT(uniformityP(octahedral), 0.01);
}

// A z-up equal-area map under pbrt's usual `Rotate -90 1 0 0` (light +z → world +y): the
// zenith row shows the map's centre, the nadir row its corners.
TEST(PbrtSky, ResampledSkyShowsTheMapWhereTheLightsTransformPutsIt) {
  TextureImage map{4, 4, std::vector<Rgba>(16, Rgba{Color(0.5f), 1})};
  for (int y : {1, 2})
    for (int x : {1, 2}) map.texels[size_t(y * 4 + x)].rgb = {1, 0, 0};
  for (int i : {0, 3, 12, 15}) map.texels[size_t(i)].rgb = {0, 0, 1};
  const TextureImage sky = pbrtSkyToEquirectangular(map, PbrtMatrix::rotate(-90, 1, 0, 0));
  ASSERT_EQ(sky.width, 8);
  ASSERT_EQ(sky.height, 4);
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(sky.texels[size_t(i)].rgb, Color(1, 0, 0)) << i;
    EXPECT_EQ(sky.texels[size_t(3 * 8 + i)].rgb, Color(0, 0, 1)) << i;
  }
  // Not square: pbrt-v3's lat-long about +z; under the same rotation its top row is the zenith.
  TextureImage latlong{4, 2, std::vector<Rgba>(8, Rgba{Color(0.5f), 1})};
  for (int x = 0; x < 4; ++x) latlong.texels[size_t(x)].rgb = {0, 1, 0};
  const TextureImage sky2 = pbrtSkyToEquirectangular(latlong, PbrtMatrix::rotate(-90, 1, 0, 0));
  for (int i = 0; i < 4; ++i) EXPECT_EQ(sky2.texels[size_t(i)].rgb, Color(0, 1, 0)) << i;
  for (int i = 0; i < 4; ++i) EXPECT_EQ(sky2.texels[size_t(4 + i)].rgb, Color(0.5f)) << i;
}

}  // namespace
}  // namespace strata
