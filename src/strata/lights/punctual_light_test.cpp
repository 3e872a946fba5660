// Punctual lights against their closed forms. A Lambertian plane of albedo ρ lit by a point light
// of intensity I at distance d reflects L = ρ/π · I cos θ / d²; a spot scales that by its angular
// attenuation, a directional light of irradiance E gives ρ/π · E cos θ. With one light NEE's
// estimate at a point has no variance at all, so the check is to float precision; with several,
// light selection adds variance and the mean is z-tested against the sum. The deliberately wrong
// twin: a light array that overstates its pick probabilities by 2 %, which the same z-test must
// reject.
#include "strata/lights/punctual_light.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <tuple>
#include <variant>

#include "strata/core/error.h"
#include "strata/lights/light_samplers.h"
#include "strata/scene/loader.h"
#include "tests/support/render.h"
#include "tests/support/sky.h"
#include "tests/support/stats.h"
#include "tests/support/wrong_light_samplers.h"

namespace strata {
namespace {

constexpr float kAlbedo = 0.5f;
const Vec3 kPoint(0.3f, 0.0f, -0.2f);  // the point on the floor the 1×1 camera looks at

// The sky tests' 20 × 20 floor at y = 0 facing +y (tests/support/sky.h) without the sky, and a
// 1-pixel camera 1 unit above kPoint looking straight down through a 1e-4° field of view (every
// ray lands on kPoint).
Scene floorScene(const std::vector<PunctualEmitter>& lights) {
  Scene scene = test::skyPlaneScene(EnvironmentDesc(Color(0.0f)), kAlbedo);
  scene.lights.clear();
  scene.camera = {kPoint + Vec3(0, 1, 0), kPoint, Vec3(0, 0, 1), 1e-4f};
  scene.settings.width = scene.settings.height = 1;
  scene.settings.maxDepth = 1;
  for (const PunctualEmitter& light : lights) scene.lights.push_back(punctualLightDesc(light));
  return scene;
}

// ρ/π · (the light's irradiance at kPoint on the +y floor), per the formulas above.
double expectedRadiance(const PunctualEmitter& light) {
  const Vec3 n(0, 1, 0);
  if (light.kind == PunctualEmitter::Kind::Directional)
    return kAlbedo / M_PI * light.intensity.x * std::max(0.0f, dot(n, -light.direction));
  const Vec3 d = light.position - kPoint;
  const double d2 = dot(d, d), cosTheta = dot(n, d) / std::sqrt(d2);
  const PunctualLight pl(light, 1.0f);
  const double attenuation = pl.attenuation(dot(-normalize(d), light.direction));
  return kAlbedo / M_PI * light.intensity.x * attenuation * std::max(0.0, cosTheta) / d2;
}

PunctualEmitter point(Vec3 p, float intensity) {
  return {PunctualEmitter::Kind::Point, p, Vec3(0, 0, -1), Color(intensity)};
}
PunctualEmitter spot(Vec3 p, Vec3 dir, float intensity, float inner, float outer,
                     PunctualEmitter::Falloff falloff = PunctualEmitter::Falloff::Gltf) {
  return {PunctualEmitter::Kind::Spot, p, normalize(dir), Color(intensity), inner, outer, falloff};
}
PunctualEmitter directional(Vec3 dir, float irradiance) {
  return {PunctualEmitter::Kind::Directional, Vec3(0.0f), normalize(dir), Color(irradiance)};
}

TEST(PunctualLight, EachKindGivesItsClosedFormUnderNeeAndMis) {
  // A spot whose axis misses kPoint by an angle on its ramp (between the cones), to test the
  // attenuation, not just its plateau.
  const Vec3 spotPos(0.3f, 2.0f, -0.2f);
  const PunctualEmitter cases[] = {point({1.0f, 2.0f, 0.5f}, 7.0f),
                                   spot(spotPos, Vec3(0.35f, -2.0f, 0.0f), 5.0f, 0.1f, 0.3f),
                                   directional({-0.3f, -1.0f, 0.2f}, 2.5f)};
  for (const PunctualEmitter& light : cases) {
    const double expected = expectedRadiance(light);
    ASSERT_GT(expected, 0);
    for (const char* preset : {"nee", "mis"}) {
      const Scene scene = floorScene({light});
      const auto r = test::renderScene(scene, test::presetSettings(scene, preset), 64);
      // One light, one direction: every sample is the same number up to float rounding of the
      // ~10 operations between hit point and estimate (a few ulp each).
      EXPECT_NEAR(r.film.at(0, 0).mean[0], expected, 1e-5 * expected)
          << preset << " kind " << int(light.kind);
    }
  }
}

// A scene file's "lights" list: each kind read as written (directions normalised, cone angles in
// degrees), rendering the closed form of the emitter it describes, under nee.
TEST(PunctualLight, AScenesLightsListReadsEachKind) {
  const std::string dir = test::makeTempDir();
  test::writeFile(dir + "/s.json", R"({
    "camera": {"type": "perspective", "position": [0,1,0], "look_at": [0,0,0], "up": [0,0,1], "fov_y": 1},
    "film": {"width": 1, "height": 1}, "render": {"spp": 1, "max_depth": 1},
    "lights": [
      {"type": "point", "position": [1, 2, 0.5], "intensity": [7, 7, 7]},
      {"type": "spot", "position": [0.3, 2, -0.2], "direction": [0.7, -4, 0], "intensity": [5, 5, 5],
       "inner_cone_degrees": 5.729577951, "outer_cone_degrees": 17.18873385},
      {"type": "directional", "direction": [-0.3, -1, 0.2], "irradiance": [2.5, 2.5, 2.5]}]})");
  const Scene scene = loadSceneByPathOrName(dir + "/s.json");
  ASSERT_EQ(scene.lights.size(), 3u);
  ASSERT_TRUE(std::holds_alternative<PointLightDesc>(scene.lights[0]));
  ASSERT_TRUE(std::holds_alternative<SpotLightDesc>(scene.lights[1]));
  ASSERT_TRUE(std::holds_alternative<DirectionalLightDesc>(scene.lights[2]));
  const PunctualEmitter expected[] = {
      point({1.0f, 2.0f, 0.5f}, 7.0f),
      spot({0.3f, 2.0f, -0.2f}, Vec3(0.35f, -2.0f, 0.0f), 5.0f, 0.1f, 0.3f),
      directional({-0.3f, -1.0f, 0.2f}, 2.5f)};
  const PunctualEmitter read[] = {std::get<PointLightDesc>(scene.lights[0]).emitter,
                                  std::get<SpotLightDesc>(scene.lights[1]).emitter,
                                  std::get<DirectionalLightDesc>(scene.lights[2]).emitter};
  for (size_t i = 0; i < 3; ++i) {
    const PunctualEmitter& e = read[i];
    EXPECT_EQ(int(e.kind), int(expected[i].kind));
    if (e.kind != PunctualEmitter::Kind::Directional) {
      EXPECT_EQ(e.position, expected[i].position);
    }
    EXPECT_LT(length(e.direction - expected[i].direction), 1e-6f) << i;
    EXPECT_EQ(e.intensity, expected[i].intensity);
    EXPECT_NEAR(e.innerConeRadians, expected[i].innerConeRadians, 1e-6f);
    EXPECT_NEAR(e.outerConeRadians, expected[i].outerConeRadians, 1e-6f);
    const double closedForm = expectedRadiance(e);
    const Scene lit = floorScene({e});
    const auto r = test::renderScene(lit, test::presetSettings(lit, "nee"), 16);
    EXPECT_NEAR(r.film.at(0, 0).mean[0], closedForm, 1e-5 * closedForm) << i;
  }
}

TEST(PunctualLight, TheSpotIsDarkPastItsOuterConeAndFullWithinItsInnerOne) {
  const PunctualLight s(spot({0, 0, 0}, {0, 0, -1}, 1.0f, 0.2f, 0.4f), 1.0f);
  EXPECT_EQ(s.attenuation(1.0f), 1.0f);
  EXPECT_EQ(s.attenuation(std::cos(0.19f)), 1.0f);
  EXPECT_EQ(s.attenuation(std::cos(0.41f)), 0.0f);
  const float mid = s.attenuation(std::cos(0.3f));
  EXPECT_GT(mid, 0.0f);
  EXPECT_LT(mid, 1.0f);
}

// pbrt-v4's spot (SpotLight::I): smoothstep t²(3 − 2t) of t = (cos θ − cos outer)/(cos inner −
// cos outer). At t = 1/4, 1/2, 3/4 it is 5/32, 1/2, 27/32, where glTF's t² is 1/16, 1/4, 9/16: the
// values are exact rationals, so the check is to float rounding of t (a few ulp). Equal cones: a
// step, as pbrt-v4's SmoothStep(x, a, a).
TEST(PunctualLight, PbrtsSpotFallsOffBySmoothstepBetweenItsCones) {
  using F = PunctualEmitter::Falloff;
  const float inner = 0.2f, outer = 0.4f;
  const PunctualLight pbrt(spot({0, 0, 0}, {0, 0, -1}, 1.0f, inner, outer, F::Smoothstep), 1.0f);
  const PunctualLight gltf(spot({0, 0, 0}, {0, 0, -1}, 1.0f, inner, outer, F::Gltf), 1.0f);
  const double ci = std::cos(double(inner)), co = std::cos(double(outer));
  for (auto [t, smooth, squared] :
       {std::tuple{0.25, 5.0 / 32, 1.0 / 16}, {0.5, 0.5, 0.25}, {0.75, 27.0 / 32, 9.0 / 16}}) {
    const float cosTheta = float(co + t * (ci - co));
    EXPECT_NEAR(pbrt.attenuation(cosTheta), smooth, 1e-5) << t;
    EXPECT_NEAR(gltf.attenuation(cosTheta), squared, 1e-5) << t;
  }
  EXPECT_EQ(pbrt.attenuation(std::cos(0.41f)), 0.0f);
  EXPECT_EQ(pbrt.attenuation(std::cos(0.19f)), 1.0f);
  const PunctualLight step(spot({0, 0, 0}, {0, 0, -1}, 1.0f, 0.3f, 0.3f, F::Smoothstep), 1.0f);
  EXPECT_EQ(step.attenuation(std::cos(0.29f)), 1.0f);
  EXPECT_EQ(step.attenuation(std::cos(0.31f)), 0.0f);
}

// A scene file's spot reads "falloff" ("gltf", the default, or "smoothstep") and names the field
// when it holds anything else.
TEST(PunctualLight, ASpotsFalloffIsReadAndAnUnknownOneRefused) {
  const std::string dir = test::makeTempDir();
  auto scene = [&](const std::string& falloff) {
    test::writeFile(dir + "/s.json", R"({
      "camera": {"type": "perspective", "position": [0,1,0], "look_at": [0,0,0], "up": [0,0,1], "fov_y": 1},
      "film": {"width": 1, "height": 1}, "render": {"spp": 1, "max_depth": 1},
      "lights": [{"type": "spot", "position": [0,1,0],
      "direction": [0,-1,0], "intensity": [1,1,1], "falloff": ")" +
                                         falloff + R"("}]})");
    return loadSceneByPathOrName(dir + "/s.json");
  };
  EXPECT_EQ(std::get<SpotLightDesc>(scene("smoothstep").lights[0]).emitter.falloff,
            PunctualEmitter::Falloff::Smoothstep);
  EXPECT_EQ(std::get<SpotLightDesc>(scene("gltf").lights[0]).emitter.falloff,
            PunctualEmitter::Falloff::Gltf);
  try {
    scene("linear");
    ADD_FAILURE() << "an unknown falloff was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("falloff"), std::string::npos) << e.what();
  }
}

// The spot's power is the integral of its attenuation over the sphere: against a midpoint rule in
// cos θ with n = 200 000 cells, whose error is below (1 − cos outer) h² max|t''| / 24 with
// t'' = 2 / width² for the squared ramp — far below the 1e-6 relative tolerance, which is float's.
// Smoothstep's t'' = 6/width² bounds its error the same way.
TEST(PunctualLight, SpotPowerIsTheIntegralOfItsAttenuation) {
  using F = PunctualEmitter::Falloff;
  for (auto [inner, outer, falloff] : {std::tuple{0.0f, 0.5f, F::Gltf},
                                       {0.3f, 0.31f, F::Gltf},
                                       {0.7f, 1.5f, F::Gltf},
                                       {0.0f, 0.5f, F::Smoothstep},
                                       {0.3f, 0.31f, F::Smoothstep},
                                       {0.7f, 1.5f, F::Smoothstep}}) {
    const PunctualLight s(spot({0, 0, 0}, {0, 0, -1}, 1.0f, inner, outer, falloff), 1.0f);
    const int n = 200'000;
    const double lo = std::cos(double(outer)), h = (1 - lo) / n;
    double sum = 0;
    for (int i = 0; i < n; ++i) sum += s.attenuation(float(lo + (i + 0.5) * h));
    const double integral = 2 * M_PI * sum * h;
    EXPECT_NEAR(s.power().x, integral, 2e-6 * integral + 1e-6) << inner << " " << outer;
  }
}

// Several lights: each light selector picks among them (delta lights in the light array and the
// BVH), so the estimate varies; its mean must match the sum of the closed forms (z on the film's
// variance, Šidák over the selectors and the twin), and the overstating twin must be rejected.
TEST(PunctualLight, SelectionAmongSeveralIsUnbiasedAndAnOverstatedPmfIsRejected) {
  const std::vector<PunctualEmitter> lights = {
      point({1.0f, 2.0f, 0.5f}, 7.0f), point({-3.0f, 1.0f, 0.0f}, 30.0f),
      spot({0.3f, 2.0f, -0.2f}, {0.35f, -2.0f, 0.0f}, 5.0f, 0.1f, 0.3f),
      directional({-0.3f, -1.0f, 0.2f}, 2.5f)};
  double expected = 0;
  for (const PunctualEmitter& l : lights) expected += expectedRadiance(l);
  const auto& selectors = lightSamplerInfos();
  const double z = test::zThreshold(test::sidakAlpha(1e-3, int(selectors.size()) + 1));
  const Scene scene = floorScene(lights);
  auto zOf = [&](const std::string& selector, const RenderScene::LightSamplerFactory& factory) {
    Settings settings = test::presetSettings(scene, "mis");
    settings.lightSelect = selector;
    const PixelStats p = test::renderScene(scene, settings, 200'000, 0, 3, factory).film.at(0, 0);
    const double se = std::sqrt(p.varianceOfMean(0));
    EXPECT_GT(se, 0) << selector;
    return (p.mean[0] - expected) / se;
  };
  for (const LightSamplerInfo& info : selectors)
    EXPECT_LT(std::fabs(zOf(std::string(info.name), {})), z) << info.name;
  EXPECT_GT(std::fabs(zOf("power", test::make<test::OverstatedLightArray>())), z);
}

}  // namespace
}  // namespace strata
