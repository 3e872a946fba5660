// The thin-lens camera: its geometry (rays from a uniform disk, all through the point in focus),
// and a closed form for what it renders — the disk of confusion of a small light behind the plane
// in focus.
#include "strata/scene/camera.h"

#include <gtest/gtest.h>

#include <cmath>

#include "strata/core/random.h"
#include "tests/support/render.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

constexpr double kAlpha = 0.01;

CameraDesc lensCamera(float aperture, float focus) {
  CameraDesc c{{1, 2, 3}, {1, 2, 13}, {0, 1, 0}, 40};
  c.apertureRadius = aperture;
  c.focusDistance = focus;
  return c;
}

TEST(ThinLens, RaysLeaveAUniformDiskAndMeetInFocus) {
  constexpr float kAperture = 0.5f, kFocus = 4;
  const Camera lens(lensCamera(kAperture, kFocus), 64, 48), pinhole(lensCamera(0, kFocus), 64, 48);
  const Point2 film{0.3f, 0.7f};
  const Ray through = pinhole.generateRay({10, 40}, {film, {0.9f, 0.1f}, 0});
  EXPECT_EQ(through.origin, Vec3(1, 2, 3));  // a pinhole ignores the lens dimensions
  const Vec3 focus = through.origin + through.direction * (kFocus / through.direction.z);
  constexpr int kN = 100'000;
  double sumX = 0, sumR2 = 0, sumR4 = 0;
  for (int i = 0; i < kN; ++i) {
    RandomStream u(5, 0, uint64_t(i));
    const Ray r = lens.generateRay({10, 40}, {film, u.get2D(), 0});
    const Vec3 offset = r.origin - Vec3(1, 2, 3);
    ASSERT_EQ(offset.z, 0.0f);  // the lens plane is perpendicular to forward (+z here)
    const double r2 = double(offset.x) * offset.x + double(offset.y) * offset.y;
    ASSERT_LE(r2, kAperture * kAperture * (1 + 1e-6));
    const Vec3 atFocus = r.origin + r.direction * (kFocus / r.direction.z);
    ASSERT_NEAR(length(atFocus - focus), 0, 1e-5 * length(focus)) << i;
    sumX += offset.x;
    sumR2 += r2;
    sumR4 += r2 * r2;
  }
  // Uniform on the disk: E[x] = 0, E[r²] = A²/2 (Var r² = A⁴/12); a square lens would give 2A²/3.
  const double z = test::zThreshold(kAlpha, 2);
  const double a2 = double(kAperture) * kAperture;
  const double meanR2 = sumR2 / kN, sigmaR2 = std::sqrt((sumR4 / kN - meanR2 * meanR2) / kN);
  EXPECT_NEAR(meanR2, a2 / 2, z * sigmaR2);
  EXPECT_GT(std::fabs(2 * a2 / 3 - a2 / 2), z * sigmaR2) << "a square lens would pass";
  EXPECT_NEAR(sumX / kN, 0, z * std::sqrt(a2 / 4 / kN));
}

// A light of radius r at distance D on the axis, in focus at F < D, aperture A: a ray through
// film point x (on the plane in focus) from lens point l passes the light's plane at
// l (1 − D/F) + x D/F, so it hits iff l lies within r F/(D − F) of x D/(D − F). Inside the disk of
// confusion (|x| < (A − r F/(D − F))(D − F)/D) that whole small disk is on the lens, so every
// pixel there sees Le · (r F / ((D − F) A))² — and beyond |x| = (A + r F/(D − F))(D − F)/D no ray
// reaches the light. (The rays lean by at most 3°, which moves the hit region by < 0.2 %.)
TEST(ThinLens, ADefocusedLightIsADiskOfConfusion) {
  constexpr float kR = 0.01f, kD = 4, kF = 1, kA = 0.05f, kLe = 10;
  constexpr float kHalf = 0.05f;  // half-height of the film on the plane in focus
  constexpr int kSide = 20;
  Scene scene;
  scene.name = "confusion";
  Material light;
  light.name = "light";
  light.kind = DiffuseMaterial{Color(0.0f)};
  light.emission = Color(kLe);
  scene.materials.push_back(light);
  scene.spheres.push_back({{0, 0, kD}, kR, 0});
  scene.camera = {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}, float(2 * std::atan(kHalf / kF) * 180 / M_PI)};
  scene.camera.apertureRadius = kA;
  scene.camera.focusDistance = kF;
  scene.settings.width = scene.settings.height = kSide;
  Settings settings = test::presetSettings(scene, "reference");
  settings.maxDepth = 0;
  const auto r = test::renderScene(scene, settings, 16384, 0, 1);

  const double small = kR * kF / (kD - kF);            // the hit region's radius on the lens
  const double inner = (kA - small) * (kD - kF) / kD;  // film radius of the uniform disk
  const double outer = (kA + small) * (kD - kF) / kD;  // and of the light's image
  const double expected = kLe * (small / kA) * (small / kA);
  const double pixel = 2 * kHalf / kSide;
  const double z = test::zThreshold(kAlpha, kSide * kSide);
  int inside = 0, outside = 0;
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x) {
      // The pixel's nearest and farthest film points from the axis.
      const double x0 = -kHalf + x * pixel, y0 = kHalf - (y + 1) * pixel;
      const double fx = std::max(std::fabs(x0), std::fabs(x0 + pixel));
      const double fy = std::max(std::fabs(y0), std::fabs(y0 + pixel));
      const double nx =
          x0 <= 0 && x0 + pixel >= 0 ? 0 : std::min(std::fabs(x0), std::fabs(x0 + pixel));
      const double ny =
          y0 <= 0 && y0 + pixel >= 0 ? 0 : std::min(std::fabs(y0), std::fabs(y0 + pixel));
      const PixelStats& p = r.film.at(x, y);
      if (std::hypot(fx, fy) < inner) {
        ++inside;
        EXPECT_NEAR(p.mean[0], expected, z * std::sqrt(p.varianceOfMean(0)) + 0.002 * expected)
            << x << " " << y;
      } else if (std::hypot(nx, ny) > outer) {
        ++outside;
        EXPECT_EQ(p.mean[0], 0.0) << x << " " << y;
      }
    }
  EXPECT_GE(inside, 16);
  EXPECT_GE(outside, 100);
}

}  // namespace
}  // namespace strata
