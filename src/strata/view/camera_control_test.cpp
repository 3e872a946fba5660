// The viewer's camera moves: an orbit keeps look_at and the distance to it, a full turn returns
// the eye, the pitch stops short of up; a pan moves eye and look_at by one vector across the
// view; a dolly scales the distance; a moving camera's end pose moves alike.
#include "strata/view/camera_control.h"

#include <gtest/gtest.h>

#include <numbers>

namespace strata {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

CameraDesc someCamera() {
  CameraDesc c;
  c.position = {1, 2, -5};
  c.lookAt = {0, 1, 0};
  c.up = {0, 1, 0};
  c.fovYDegrees = 40;
  return c;
}

void expectNear(const Vec3& a, const Vec3& b, float tolerance) {
  EXPECT_NEAR(a.x, b.x, tolerance);
  EXPECT_NEAR(a.y, b.y, tolerance);
  EXPECT_NEAR(a.z, b.z, tolerance);
}

TEST(CameraControl, OrbitKeepsTheCentreAndTheDistance) {
  const CameraDesc start = someCamera();
  CameraDesc c = start;
  const float distance = length(c.position - c.lookAt);
  orbitCamera(c, 0.7f, 0.3f);
  expectNear(c.lookAt, start.lookAt, 0);
  EXPECT_NEAR(length(c.position - c.lookAt), distance, 1e-4f * distance);
  EXPECT_GT(length(c.position - start.position), 0.5f);  // it moved
  CameraDesc turn = start;
  for (int i = 0; i < 8; ++i) orbitCamera(turn, kPi / 4, 0);
  expectNear(turn.position, start.position, 1e-4f * distance);
  // Pitching far past the pole stops 5° short of it.
  CameraDesc pole = start;
  for (int i = 0; i < 100; ++i) orbitCamera(pole, 0, 0.1f);
  const float cosToUp = dot(normalize(pole.position - pole.lookAt), normalize(pole.up));
  EXPECT_LT(std::abs(cosToUp), 1.0f);
  EXPECT_GT(std::abs(cosToUp), std::cos(10 * kPi / 180));
}

TEST(CameraControl, PanMovesEyeAndCentreAcrossTheView) {
  const CameraDesc start = someCamera();
  CameraDesc c = start;
  panCamera(c, 10, -4, 100);
  const Vec3 move = c.position - start.position;
  expectNear(c.lookAt - start.lookAt, move, 1e-5f);
  EXPECT_NEAR(dot(move, normalize(start.lookAt - start.position)), 0, 1e-5f);
  // 100 pixels of a 100-pixel-high film span the view's height at look_at's distance.
  CameraDesc full = start;
  panCamera(full, 0, 100, 100);
  const float height = 2 * length(start.lookAt - start.position) * std::tan(20 * kPi / 180);
  EXPECT_NEAR(length(full.position - start.position), height, 1e-4f * height);
}

TEST(CameraControl, DollyScalesTheDistanceAndMovesTheEndPoseToo) {
  CameraDesc c = someCamera();
  c.end = CameraPose{{2, 2, -5}, {0, 1, 0}, {0, 1, 0}};
  const float distance = length(c.position - c.lookAt);
  const float endDistance = length(c.end->position - c.end->lookAt);
  dollyCamera(c, 0.5f);
  EXPECT_NEAR(length(c.position - c.lookAt), 0.5f * distance, 1e-5f * distance);
  EXPECT_NEAR(length(c.end->position - c.end->lookAt), 0.5f * endDistance, 1e-5f * endDistance);
  EXPECT_NE(cameraJson(c).find("\"end\""), std::string::npos);
}

}  // namespace
}  // namespace strata
