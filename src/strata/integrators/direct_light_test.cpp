// Direct light against a closed form, independent of every sampler in strata: the irradiance a
// point receives from a uniformly emitting polygon is Lambert's formula (Arvo 1995, "Applications
// of irradiance tensors", eq. 10): E = (L_e / 2) Σᵢ θᵢ (n · Γᵢ), with θᵢ the angle edge i subtends
// at the point and Γᵢ the unit normal of the plane through the point and edge i. An unshadowed
// Lambertian point then reflects L = ρ/π · E. Every preset with max_depth 1 must agree (z-test on
// the measured variance). This is the check that exposed Cycles 3.4's mesh-light bias
// (tools/cycles/README.md).
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "strata/geometry/accel.h"
#include "strata/integrators/presets.h"
#include "strata/scene/loader.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

struct D3 {
  double x, y, z;
};
D3 operator-(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double dot(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
D3 cross(D3 a, D3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
D3 unit(D3 a) {
  const double l = std::sqrt(dot(a, a));
  return {a.x / l, a.y / l, a.z / l};
}

// Irradiance per unit emitted radiance at x (normal n) from the polygon `corners`.
double lambertPolygon(const std::vector<D3>& corners, D3 x, D3 n) {
  double sum = 0;
  for (size_t i = 0; i < corners.size(); ++i) {
    const D3 a = unit(corners[i] - x), b = unit(corners[(i + 1) % corners.size()] - x);
    sum += std::acos(std::clamp(dot(a, b), -1.0, 1.0)) * dot(n, unit(cross(a, b)));
  }
  return 0.5 * std::fabs(sum);
}

struct Point {
  const char* name;
  D3 x, n;
};

TEST(DirectLight, EveryPresetMatchesLambertsPolygonFormula) {
  const Scene scene = loadSceneByPathOrName("cornell-box");
  const Accel accel(scene);
  // The Cornell light's corners (cornell-box.obj), and two points it sees unshadowed.
  const std::vector<D3> light = {
      {343, 548.7, 227}, {343, 548.7, 332}, {213, 548.7, 332}, {213, 548.7, 227}};
  const std::array<Point, 2> points = {
      {{"back wall", {278, 400, 559.2}, {0, 0, -1}}, {"floor", {450, 0, 60}, {0, 1, 0}}}};
  const Color emission(17, 12, 4), white(0.725f, 0.71f, 0.68f);
  const std::array<const char*, 4> presets = {"reference", "bsdf", "nee", "mis"};
  const double z = test::zThreshold(0.01, int(points.size() * presets.size() * 3));
  constexpr int kSamples = 400'000;

  for (const Point& point : points) {
    const double e = lambertPolygon(light, point.x, point.n);
    for (const char* preset : presets) {
      IntegratorSettings settings = findPreset(preset)->settings;
      settings.maxDepth = 1;
      const PathIntegrator integrator(scene, accel, settings);
      // A ray straight down onto the point from 1 mm in front of it.
      const Vec3 x(float(point.x.x), float(point.x.y), float(point.x.z));
      const Vec3 n(float(point.n.x), float(point.n.y), float(point.n.z));
      const Ray ray{x + n, -n};
      double sum[3] = {0, 0, 0}, sumSq[3] = {0, 0, 0};
      PathCounters counters;
      for (int i = 0; i < kSamples; ++i) {
        Sampler sampler(17, 0, uint64_t(i));
        const Color L = integrator.radiance(ray, sampler, counters);
        for (int c = 0; c < 3; ++c) {
          sum[c] += L[c];
          sumSq[c] += double(L[c]) * L[c];
        }
      }
      for (int c = 0; c < 3; ++c) {
        const double mean = sum[c] / kSamples;
        const double sigma = std::sqrt((sumSq[c] / kSamples - mean * mean) / (kSamples - 1));
        const double expected = white[c] / M_PI * emission[c] * e;
        EXPECT_NEAR(mean, expected, z * sigma + 1e-6 * expected)
            << point.name << ", " << preset << ", channel " << c;
        // With light sampling the test resolves a 1 % error in the light (as Cycles 3.4 has).
        if (settings.nextEventEstimation) {
          EXPECT_GT(std::fabs(mean - 1.01 * expected), z * sigma) << point.name << ", " << preset;
        }
      }
    }
  }
}

}  // namespace
}  // namespace strata
