// Motion blur against closed forms. An emitter (Le = 1, nothing else in the scene) translates by
// m over scene time [0, 1]; the shutter exposes [open, close]. For a camera ray with direction d,
// the set of times at which it hits the emitter is an interval known in closed form (a quadratic
// for the sphere, a slab for the quad), so the pixel's expected value is the fraction of the
// shutter that interval covers, averaged over the pixel's film area — integrated here by midpoint
// quadrature, its error bounded by comparing two grid sizes. Samples are Bernoulli (hit or not),
// so the z-test takes its variance from the prediction. The same must hold when the camera
// moves by −m instead (relative motion is all the image sees). Twins: the render must reject the
// prediction that ignores the shutter and the one that ignores the motion.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "tests/support/render.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

constexpr double kAlpha = 0.01;
constexpr int kSide = 12;
constexpr float kFovY = 30, kDepth = 4;
const Vec3 kMotion(1.2f, 0.2f, 0);
constexpr float kOpen = 0.2f, kClose = 0.7f;

// The fraction of [open, close] inside the interval [lo, hi] of hit times.
double coverage(double lo, double hi, double open, double close) {
  return std::max(0.0, std::min(hi, close) - std::max(lo, open)) / (close - open);
}

// Hit-time intervals for a ray from the origin along unit d.
struct Emitter {
  const char* name;
  std::function<void(Scene&)> add;  // the shape at time 0
  std::function<void(const Vec3& d, double& lo, double& hi)> hitTimes;
};

constexpr float kRadius = 0.35f;
const Vec3 kCenter(-0.6f, -0.1f, kDepth);
constexpr float kQuadX0 = -0.9f, kQuadX1 = -0.3f, kQuadY0 = -0.3f, kQuadY1 = 0.25f;

std::vector<Emitter> emitters() {
  return {
      {"sphere",
       [](Scene& s) {
         s.spheres.push_back({kCenter, kRadius, 0});
       },
       [](const Vec3& d, double& lo, double& hi) {
         // |q0 + t m⊥|² < r², q the part of (centre − origin) perpendicular to d.
         const Vec3 q0 = kCenter - d * dot(kCenter, d), m = kMotion - d * dot(kMotion, d);
         const double a = dot(m, m), b = 2.0 * dot(q0, m),
                      c = dot(q0, q0) - double(kRadius) * kRadius;
         const double disc = b * b - 4 * a * c;
         lo = hi = 0;
         if (disc > 0) {
           lo = (-b - std::sqrt(disc)) / (2 * a);
           hi = (-b + std::sqrt(disc)) / (2 * a);
         }
       }},
      {"quad",
       [](Scene& s) {
         s.mesh.positions = {{kQuadX0, kQuadY0, kDepth},
                             {kQuadX1, kQuadY0, kDepth},
                             {kQuadX1, kQuadY1, kDepth},
                             {kQuadX0, kQuadY1, kDepth}};
         // Counter-clockwise seen from the camera at the origin: the emitting side faces it.
         s.mesh.triangles = {{0, 2, 1}, {0, 3, 2}};
         s.mesh.materialIds = {0, 0};
       },
       [](const Vec3& d, double& lo, double& hi) {
         // The ray meets the plane z = depth at P; the moving quad holds P while both slabs do.
         const double px = d.x * kDepth / d.z, py = d.y * kDepth / d.z;
         lo = std::max((px - kQuadX1) / kMotion.x, (py - kQuadY1) / kMotion.y);
         hi = std::min((px - kQuadX0) / kMotion.x, (py - kQuadY0) / kMotion.y);
       }},
  };
}

Scene emitterScene(const Emitter& e, bool cameraMoves) {
  Scene scene;
  scene.name = std::string("moving-") + e.name;
  Material light;
  light.name = "light";
  light.kind = DiffuseMaterial{Color(0.0f)};
  light.emission = Color(1.0f);
  scene.materials.push_back(light);
  e.add(scene);
  scene.camera = {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}, kFovY};
  scene.camera.shutterOpen = kOpen;
  scene.camera.shutterClose = kClose;
  if (cameraMoves) {
    scene.camera.end = CameraPose{-kMotion, Vec3(0, 0, 1) - kMotion, {0, 1, 0}};
  } else {
    for (Sphere& s : scene.spheres) s.motion = kMotion;
    if (scene.mesh.size() > 0) scene.mesh.motions.assign(scene.mesh.positions.size(), kMotion);
  }
  scene.settings.width = scene.settings.height = kSide;
  return scene;
}

// The expected pixel value: coverage averaged over an n × n midpoint grid on the pixel, with the
// camera convention of scene/camera.h (forward +z, right = forward × up = −x, row 0 on top).
// Without `moving`, the twin that ignores motion: the emitter stays where it is at time 0.
double expectedPixel(const Emitter& e, int px, int py, int n, double open, double close,
                     bool moving = true) {
  const double t = std::tan(0.5 * kFovY * M_PI / 180);
  double sum = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double sx = (2 * (px + (i + 0.5) / n) / kSide - 1) * t;
      const double sy = (1 - 2 * (py + (j + 0.5) / n) / kSide) * t;
      const Vec3 d = normalize(Vec3(float(-sx), float(sy), 1));
      double lo, hi;
      e.hitTimes(d, lo, hi);
      sum += moving ? coverage(lo, hi, open, close) : lo <= 0 && 0 <= hi;
    }
  return sum / (n * n);
}

class MotionBlur : public testing::TestWithParam<std::tuple<int, bool>> {};

TEST_P(MotionBlur, PixelsAreTheShutterFractionTheEmitterCovers) {
  const Emitter e = emitters()[std::get<0>(GetParam())];
  const bool cameraMoves = std::get<1>(GetParam());
  const Scene scene = emitterScene(e, cameraMoves);
  Settings settings = test::presetSettings(scene, "reference");
  settings.maxDepth = 0;
  constexpr int kSpp = 4096;
  const auto r = test::renderScene(scene, settings, kSpp, 0, 5);
  const double z = test::zThreshold(kAlpha, 4 * kSide * kSide);
  double worstTruth = 0, worstNoShutter = 0, worstStill = 0;
  int partial = 0;
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x) {
      const double fine = expectedPixel(e, x, y, 64, kOpen, kClose);
      const double quadrature = std::fabs(fine - expectedPixel(e, x, y, 32, kOpen, kClose));
      const double mean = r.film.at(x, y).mean[0];
      partial += fine > 0.05 && fine < 0.95;
      // Each sample is 1 (the ray met the emitter) or 0: Bernoulli, so the predicted value gives
      // the variance too (exact where the film's s² would be 0 for a pixel that saw no hit).
      auto zOf = [&](double expected) {
        const double diff = std::fabs(mean - expected) - 2 * quadrature;
        if (diff <= 0) return 0.0;
        const double sigma = std::sqrt(expected * (1 - expected) / kSpp);
        return sigma > 0 ? diff / sigma : INFINITY;
      };
      worstTruth = std::max(worstTruth, zOf(fine));
      worstNoShutter = std::max(worstNoShutter, zOf(expectedPixel(e, x, y, 64, 0, 1)));
      worstStill = std::max(worstStill, zOf(expectedPixel(e, x, y, 64, kOpen, kClose, false)));
    }
  EXPECT_LT(worstTruth, z);
  EXPECT_GE(partial, kSide) << "the test must see blurred pixels";
  EXPECT_GT(worstNoShutter, z) << "a render that ignored the shutter would pass";
  EXPECT_GT(worstStill, z) << "a render without motion would pass";
  RecordProperty("max_z", std::to_string(worstTruth));
}

INSTANTIATE_TEST_SUITE_P(Emitters, MotionBlur,
                         testing::Combine(testing::Values(0, 1), testing::Bool()),
                         [](const auto& info) {
                           return std::string(emitters()[std::get<0>(info.param)].name) +
                                  (std::get<1>(info.param) ? "_camera_moves" : "_emitter_moves");
                         });

}  // namespace
}  // namespace strata
