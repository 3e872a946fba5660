// Direct light against a closed form, independent of every sampler in strata: the irradiance a
// point receives from a uniformly emitting polygon is Lambert's formula (Arvo 1995, "Applications
// of irradiance tensors", eq. 10): E = (L_e / 2) Σᵢ θᵢ (n · Γᵢ), with θᵢ the angle edge i subtends
// at the point and Γᵢ the unit normal of the plane through the point and edge i. An unshadowed
// Lambertian point then reflects L = ρ/π · E. Every preset with max_depth 1 must agree (z-test on
// the measured variance), and a light sampler that overstates its probabilities by 2 % must be
// rejected. This is the check that exposed Cycles 3.4's mesh-light bias
// (tools/cycles/README.md).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <string>

#include "strata/scene/loader.h"
#include "tests/support/render.h"
#include "tests/support/stats.h"
#include "tests/support/wrong_light_samplers.h"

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

// The Cornell light's corners (cornell-box.obj), and two points it sees unshadowed.
const std::vector<D3> kLight = {
    {343, 548.7, 227}, {343, 548.7, 332}, {213, 548.7, 332}, {213, 548.7, 227}};
const std::array<Point, 2> kPoints = {
    {{"back wall", {278, 400, 559.2}, {0, 0, -1}}, {"floor", {450, 0, 60}, {0, 1, 0}}}};
const Color kEmission(17, 12, 4), kWhite(0.725f, 0.71f, 0.68f);
constexpr int kSamples = 400'000;

// Direct light (max_depth 1) at `point` with `preset`: a 1×1-pixel camera 1 mm in front of the
// point, looking straight at it through a field of view so narrow (1e-4°) that every ray lands
// within 1e-9 mm of it.
PixelStats directLight(const Point& point, const char* preset,
                       const RenderScene::LightSamplerFactory& lightSampler = {},
                       const std::function<void(Settings&)>& adjust = {}) {
  Scene scene = loadSceneByPathOrName("cornell-box");
  const Vec3 x(float(point.x.x), float(point.x.y), float(point.x.z));
  const Vec3 n(float(point.n.x), float(point.n.y), float(point.n.z));
  scene.camera = {x + n, x, Frame(n).s, 1e-4f};
  scene.settings.width = scene.settings.height = 1;
  Settings settings = test::presetSettings(scene, preset);
  settings.maxDepth = 1;
  if (adjust) adjust(settings);
  return test::renderScene(scene, settings, kSamples, 0, 17, lightSampler).film.at(0, 0);
}

double expected(const Point& point, int channel) {
  return kWhite[channel] / M_PI * kEmission[channel] * lambertPolygon(kLight, point.x, point.n);
}

TEST(DirectLight, EveryPresetMatchesLambertsPolygonFormula) {
  const std::array<const char*, 4> presets = {"reference", "bsdf", "nee", "mis"};
  const double z = test::zThreshold(0.01, int(kPoints.size() * presets.size() * 3));
  for (const Point& point : kPoints)
    for (const char* preset : presets) {
      const PixelStats p = directLight(point, preset);
      for (int c = 0; c < 3; ++c) {
        const double mean = p.mean[c], sigma = std::sqrt(p.varianceOfMean(c));
        EXPECT_NEAR(mean, expected(point, c), z * sigma + 1e-6 * expected(point, c))
            << point.name << ", " << preset << ", channel " << c;
        // With light sampling the test resolves a 1 % error in the light (as Cycles 3.4 has).
        if (std::string(preset) == "nee" || std::string(preset) == "mis") {
          EXPECT_GT(std::fabs(mean - 1.01 * expected(point, c)), z * sigma)
              << point.name << ", " << preset;
        }
      }
    }
}

// The wrong twin: a light array that claims 2 % more probability than it picks with. Under NEE
// every estimate is 2 % low, and the same test must reject it at every point and channel.
TEST(DirectLight, OverstatedLightProbabilitiesAreRejected) {
  const double z = test::zThreshold(0.01, int(kPoints.size()) * 3);
  for (const Point& point : kPoints) {
    const PixelStats p = directLight(point, "nee", test::make<test::OverstatedLightArray>());
    for (int c = 0; c < 3; ++c) {
      const double mean = p.mean[c], sigma = std::sqrt(p.varianceOfMean(c));
      EXPECT_GT(std::fabs(mean - expected(point, c)), z * sigma) << point.name << ", channel " << c;
      EXPECT_NEAR(mean, expected(point, c) / 1.02, z * sigma) << "the bias is the 2 % it claims";
    }
  }
}

// RIS (integrators/ris.h) against the same closed form. `talbot` and `slide-normalized` must match
// it for M = 1 … 32, under NEE and under MIS; `slide` must miss it by exactly the factor M the
// derivation predicts (under NEE alone, where the estimate is all RIS), and so must Talbot's
// weight without its 1/M — the same renders, scaled by M, must be rejected.
struct RisCase {
  int candidates;
  RisWeight weight;
  const char* preset;
};

TEST(DirectLight, ResampledImportanceSamplingMatchesLambertsFormula) {
  std::vector<RisCase> cases;
  for (int m : {1, 2, 8, 32})
    for (const char* preset : {"nee", "mis"}) {
      cases.push_back({m, RisWeight::Talbot, preset});
      if (m <= 8) cases.push_back({m, RisWeight::SlideNormalized, preset});
    }
  for (int m : {2, 8}) cases.push_back({m, RisWeight::Slide, "nee"});
  const double z = test::zThreshold(0.01, int(kPoints.size() * cases.size() * 3));
  for (const Point& point : kPoints)
    for (const RisCase& c : cases) {
      const PixelStats p = directLight(point, c.preset, {}, [&](Settings& s) {
        s.lightSelect = std::string(kRisLightSelect);
        s.risCandidates = c.candidates;
        s.risWeight = c.weight;
      });
      const std::string what = std::string(point.name) + ", " + c.preset +
                               ", M = " + std::to_string(c.candidates) + ", " +
                               std::string(nameOf(kRisWeightNames, c.weight));
      for (int ch = 0; ch < 3; ++ch) {
        const double mean = p.mean[ch], sigma = std::sqrt(p.varianceOfMean(ch));
        const double truth = expected(point, ch);
        if (c.weight == RisWeight::Slide) {
          EXPECT_GT(std::fabs(mean - truth), z * sigma) << what;
          EXPECT_NEAR(mean, c.candidates * truth, z * sigma) << what << ": the predicted factor";
        } else {
          EXPECT_NEAR(mean, truth, z * sigma + 1e-6 * truth) << what;
          if (c.weight == RisWeight::Talbot && c.candidates > 1 && std::string(c.preset) == "nee") {
            EXPECT_GT(std::fabs(c.candidates * mean - truth), z * c.candidates * sigma)
                << what << ": Talbot's weight without 1/M went unnoticed";
          }
        }
      }
    }
}

}  // namespace
}  // namespace strata
