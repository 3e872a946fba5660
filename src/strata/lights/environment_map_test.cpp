// Environment maps (lights/environment_light.h).
//
// - The lat-long mapping and its rotation, at directions whose texel is known by hand.
// - χ²: sampleLi's directions against pdfLi for a map with a small bright sun over a sky gradient,
//   a dim ground and black texels, under --env-sampling importance and uniform; a twin that
//   forgets the sin θ of dω = 2π² sin θ du dv must be rejected by the same test.
// - Renders against closed forms: the furnace (a constant map c over a white diffuse sphere or
//   plane: L = c everywhere) and a map that is L above the horizon and 0 below over an upward
//   diffuse plane of albedo ρ (irradiance E = πL, so L_o = ρL), z-tested on the film's variance
//   under nee and mis in both modes — and the twin, put in NEE's place, must fail.
// - The scene format: "environment": {"file", "scale", "rotation_degrees"}, its errors, the flag.
#include <fmt/core.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "strata/core/error.h"
#include "strata/core/random.h"
#include "strata/image/image.h"
#include "strata/lights/environment_light.h"
#include "strata/lights/light_sampler.h"
#include "strata/sampling/warps.h"
#include "strata/scene/loader.h"
#include "tests/support/analytic_lights.h"
#include "tests/support/chi2.h"
#include "tests/support/render.h"
#include "tests/support/sky.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

constexpr double kAlpha = 0.01;
// Šidák over the χ² cases that must pass: importance and uniform sampling of the sun map.
const test::Chi2Budget kChi2(kAlpha, {"env map importance", "env map uniform"});

// …and over the renders that must agree with their closed form: the furnace's cases on its two
// scenes (EnvironmentMapFurnace's two tests, a white sphere and a white plane), the hemisphere's
// cases.
struct RenderCase {
  const char* preset;
  EnvironmentSampling sampling;
};
constexpr RenderCase kFurnaceCases[] = {{"bsdf", EnvironmentSampling::Importance},
                                        {"nee", EnvironmentSampling::Uniform},
                                        {"nee", EnvironmentSampling::Importance},
                                        {"mis", EnvironmentSampling::Uniform},
                                        {"mis", EnvironmentSampling::Importance}};
constexpr int kFurnaceScenes = 2;
constexpr RenderCase kHemisphereCases[] = {{"nee", EnvironmentSampling::Uniform},
                                           {"nee", EnvironmentSampling::Importance},
                                           {"mis", EnvironmentSampling::Uniform},
                                           {"mis", EnvironmentSampling::Importance}};
const double kRenderAlpha = test::sidakAlpha(
    kAlpha, kFurnaceScenes* int(std::size(kFurnaceCases)) + int(std::size(kHemisphereCases)));

template <class Radiance>
std::shared_ptr<const Texture> makeMap(int width, int height, Radiance radiance) {
  TextureImage image{width, height, std::vector<Rgba>(size_t(width) * height)};
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) image.texels[size_t(y) * width + x].rgb = radiance(x, y);
  return std::make_shared<const Texture>(std::move(image), TextureWrap::Repeat,
                                         TextureWrap::ClampToEdge);
}

// 24 × 12 texels of 15°: a sky gradient (with one black texel), a sun of two texels at 37.5°
// elevation (row 3), a dim textured ground, and two black rows around the nadir.
Color sunAndSky(int x, int y) {
  if (y >= 10 || (x == 15 && y == 1)) return Color(0.0f);
  if (y == 3 && (x == 7 || x == 8)) return {40, 38, 30};
  if (y >= 6) return Color(0.05f, 0.04f, 0.03f) * float(1 + x % 3);
  return {0.2f + 0.1f * y, 0.3f + 0.05f * y, 0.8f};
}
constexpr int kSunMapWidth = 24, kSunMapHeight = 12;

double sinThetaOf(const Vec3& w) { return std::hypot(double(w.x), double(w.z)) / length(w); }

// A deliberately wrong twin: samples as `light` does but reports p(u, v) / (2π²), the density
// without the sin θ of the lat-long Jacobian.
class ForgetsSinTheta : public Light {
 public:
  explicit ForgetsSinTheta(const Light& light)
      : Light(Type::Infinite, light.index()), light_(light) {}
  std::optional<LightLiSample> sampleLi(const LightSampleContext& ctx, Point2 u) const override {
    std::optional<LightLiSample> s = light_.sampleLi(ctx, u);
    if (s) s->pdf = pdfLi(ctx, s->wi, {});
    return s && s->pdf > 0 ? s : std::nullopt;
  }
  float pdfLi(const LightSampleContext& ctx, const Vec3& wi, const Vec3& p) const override {
    return float(light_.pdfLi(ctx, wi, p) * sinThetaOf(wi));
  }
  Color Le(const Ray& ray) const override { return light_.Le(ray); }
  Color power() const override { return light_.power(); }

 private:
  const Light& light_;
};

// ---- the mapping --------------------------------------------------------------------------------

// Texel (x, y) of a 4 × 2 map holds x + 4y + 1: row 0 the upper hemisphere; columns, from u = 0,
// the quarters from −x to −z, −z to +x, +x to +z, +z to −x.
TEST(EnvironmentMap, MappingFollowsTheDocumentedConvention) {
  const EnvironmentLight env(
      test::mapSky(makeMap(4, 2, [](int x, int y) { return Color(x + 4 * y + 1); })), 1.0f);
  auto texelSeen = [&](Vec3 w) { return int(env.radiance(w).x) - 1; };
  EXPECT_EQ(texelSeen({1, 0.5f, 0.1f}), 2);     // +x, a little towards +z: right of the centre
  EXPECT_EQ(texelSeen({1, 0.5f, -0.1f}), 1);    // +x, a little towards −z: left of the centre
  EXPECT_EQ(texelSeen({-0.1f, 0.5f, 1}), 3);    // +z, a little towards −x
  EXPECT_EQ(texelSeen({-0.1f, 0.5f, -1}), 0);   // −z, towards −x
  EXPECT_EQ(texelSeen({-1, -0.5f, -0.1f}), 4);  // −x below the horizon: the left edge, row 1
  EXPECT_EQ(texelSeen({-1, -0.5f, 0.1f}), 7);   // …and the right edge
  EXPECT_NEAR(env.mapCoordinates({0, 1, 0}).y, 0.0f, 1e-7f);  // the zenith is row 0's top
  EXPECT_NEAR(env.mapCoordinates({0, -1, 0}).y, 1.0f, 1e-7f);
  const Point2 centre = env.mapCoordinates({1, 0, 0});
  EXPECT_NEAR(centre.x, 0.5f, 1e-7f);
  EXPECT_NEAR(centre.y, 0.5f, 1e-7f);
  EXPECT_NEAR(env.mapCoordinates({0, 0, 1}).x, 0.75f, 1e-7f);
  EXPECT_NEAR(env.mapCoordinates({0, 0, -1}).x, 0.25f, 1e-7f);
}

// rotation_degrees = α: what the unrotated map shows at d is seen at R_y(α) d (right-hand rule
// about +y: +x turns towards −z).
TEST(EnvironmentMap, RotationTurnsTheMapAboutY) {
  const auto map = makeMap(4, 2, [](int x, int y) { return Color(x + 4 * y + 1); });
  const EnvironmentLight turned(test::mapSky(map, 1, 90), 1.0f);
  const Point2 centre = turned.mapCoordinates({0, 0, -1});
  EXPECT_NEAR(centre.x, 0.5f, 1e-6f);
  EXPECT_NEAR(centre.y, 0.5f, 1e-6f);
  const EnvironmentLight plain(test::mapSky(map), 1.0f);
  for (float alpha : {30.0f, -75.0f, 200.0f}) {
    const EnvironmentLight rotated(test::mapSky(map, 1, alpha), 1.0f);
    const float a = alpha * kPi / 180;
    for (int k = 0; k < 1000; ++k) {
      RandomStream rs(3, 0, k);
      const Vec3 d = sampleUniformSphere(rs.get2D());
      const Vec3 turnedD(d.x * std::cos(a) + d.z * std::sin(a), d.y,
                         -d.x * std::sin(a) + d.z * std::cos(a));
      const Point2 p = plain.mapCoordinates(d), q = rotated.mapCoordinates(turnedD);
      // (u is ill-conditioned at the poles.)
      if (std::fabs(d.y) < 0.999f) {
        EXPECT_NEAR(std::remainder(p.x - q.x, 1.0f), 0.0f, 1e-5f) << alpha << " " << k;
      }
      EXPECT_NEAR(p.y, q.y, 1e-5f);
      // direction() inverts mapCoordinates().
      const Vec3 back = rotated.direction(q);
      EXPECT_NEAR(length(back - turnedD), 0.0f, 1e-5f);
    }
  }
}

// ---- χ²: sampleLi against pdfLi -----------------------------------------------------------------

// The χ² helper bins directions about its +z axis: the map's pole +y goes there, so that the bins'
// edges are lines of latitude and longitude of the map as well.
Vec3 toBinFrame(const Vec3& w) { return {w.z, w.x, w.y}; }
Vec3 fromBinFrame(const Vec3& b) { return {b.y, b.z, b.x}; }

// The expected counts the helper sums, pdf × sub-cell area at each sub-cell's midpoint, made exact
// for a lat-long map: called at a midpoint, this returns the pdf averaged over the whole sub-cell,
// split at every texel edge that crosses it (rows: θ = πk/h; columns: the azimuths at which the
// light itself puts u = i/w) and integrated per piece in (θ, φ), where dω = sin θ dθ dφ, by 3 × 3
// Gauss–Legendre points. A correct pdf · sin θ is constant on each piece (the sum is exact), and a
// wrong one is smooth there; a plain midpoint rule would misplace texel edges by up to a sub-cell,
// far beyond the statistical error of the sun's million samples.
class TexelExactAverage {
 public:
  TexelExactAverage(std::function<double(const Vec3&)> pdf, const EnvironmentLight& env, int width,
                    int height, const test::Chi2Options& o)
      : pdf_(std::move(pdf)),
        dz_(2.0 / (o.cosThetaBins * o.integrationResolution)),
        dphi_(2 * M_PI / (o.phiBins * o.integrationResolution)) {
    for (int k = 0; k <= height; ++k) thetaEdges_.push_back(M_PI * k / height);
    for (int i = 0; i < width; ++i)
      phiEdges_.push_back(phiOf(toBinFrame(env.direction({float(i) / width, 0.5f}))));
    std::sort(phiEdges_.begin(), phiEdges_.end());
  }

  double operator()(const Vec3& b) const {
    const double z0 = -1 + std::floor((double(b.z) + 1) / dz_) * dz_, z1 = z0 + dz_;
    const double phi0 = std::floor(phiOf(b) / dphi_) * dphi_, phi1 = phi0 + dphi_;
    const std::vector<double> thetas =
        split(std::acos(std::min(1.0, z1)), std::acos(std::max(-1.0, z0)), thetaEdges_);
    const std::vector<double> phis = split(phi0, phi1, phiEdges_);
    double integral = 0;
    for (size_t i = 0; i + 1 < thetas.size(); ++i)
      for (size_t j = 0; j + 1 < phis.size(); ++j)
        integral += gaussLegendre(thetas[i], thetas[i + 1], phis[j], phis[j + 1]);
    return integral / (dz_ * dphi_);
  }

 private:
  static double phiOf(const Vec3& b) {
    const double phi = std::atan2(double(b.y), double(b.x));
    return phi < 0 ? phi + 2 * M_PI : phi;
  }
  // [a, b] cut at the edges inside it.
  static std::vector<double> split(double a, double b, const std::vector<double>& edges) {
    std::vector<double> points = {a};
    for (double e : edges)
      if (e > a && e < b) points.push_back(e);
    points.push_back(b);
    return points;
  }
  double gaussLegendre(double t0, double t1, double p0, double p1) const {
    constexpr double kNodes[3] = {-0.7745966692414834, 0, 0.7745966692414834};
    constexpr double kWeights[3] = {5.0 / 9, 8.0 / 9, 5.0 / 9};
    double sum = 0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const double t = 0.5 * (t0 + t1) + 0.5 * (t1 - t0) * kNodes[i];
        const double p = 0.5 * (p0 + p1) + 0.5 * (p1 - p0) * kNodes[j];
        const Vec3 b(float(std::sin(t) * std::cos(p)), float(std::sin(t) * std::sin(p)),
                     float(std::cos(t)));
        sum += kWeights[i] * kWeights[j] * pdf_(fromBinFrame(b)) * std::sin(t);
      }
    return sum * 0.25 * (t1 - t0) * (p1 - p0);
  }

  std::function<double(const Vec3&)> pdf_;
  double dz_, dphi_;
  std::vector<double> thetaEdges_, phiEdges_;
};

// Any context: the map's strategies ignore it.
const LightSampleContext kContext{{0.2f, -0.4f, 1.3f}, normalize(Vec3(0.3f, -0.5f, 0.8f))};

test::Chi2Result chi2OfLight(const char* name, const Light& light, const EnvironmentLight& env) {
  test::Chi2Options o;
  o.integrationResolution = 8;  // each sub-cell is integrated exactly: few are needed
  const test::Chi2Result r = test::chi2TestDirections(
      [&](Point2 u) -> std::optional<Vec3> {
        const std::optional<LightLiSample> s = light.sampleLi(kContext, u);
        if (!s) return std::nullopt;
        return toBinFrame(s->wi);
      },
      TexelExactAverage([&](const Vec3& w) -> double { return light.pdfLi(kContext, w, {}); }, env,
                        kSunMapWidth, kSunMapHeight, o),
      o);
  std::printf("[chi2] %-40s %s\n", name, r.describe().c_str());
  return r;
}

const EnvironmentDesc kSunSky =
    test::mapSky(makeMap(kSunMapWidth, kSunMapHeight, sunAndSky), 2, 30);

TEST(EnvironmentMapChi2, ImportanceSamplingFollowsPdfLi) {
  const EnvironmentLight env(kSunSky, 1.0f, EnvironmentSampling::Importance);
  const test::Chi2Result r = chi2OfLight("env map importance", env, env);
  EXPECT_TRUE(r.passes(kChi2.caseAlpha("env map importance"))) << r.describe();
  EXPECT_NEAR(r.pdfIntegral, 1.0, 1e-4) << r.describe();
}

TEST(EnvironmentMapChi2, UniformSamplingFollowsPdfLi) {
  const EnvironmentLight env(kSunSky, 1.0f, EnvironmentSampling::Uniform);
  const test::Chi2Result r = chi2OfLight("env map uniform", env, env);
  EXPECT_TRUE(r.passes(kChi2.caseAlpha("env map uniform"))) << r.describe();
  EXPECT_NEAR(r.pdfIntegral, 1.0, 1e-4) << r.describe();
}

TEST(EnvironmentMapChi2, ATwinWithoutTheSinThetaJacobianIsRejected) {
  const EnvironmentLight env(kSunSky, 1.0f, EnvironmentSampling::Importance);
  const ForgetsSinTheta twin(env);
  const test::Chi2Result r = chi2OfLight("env map twin without sin(theta)", twin, env);
  EXPECT_FALSE(r.passes(kAlpha)) << r.describe();
}

// sampleLi's sample carries pdfLi and Le of its own direction, and importance sampling never
// returns a black texel (their density is 0).
TEST(EnvironmentMap, SamplesCarryTheirOwnPdfAndRadiance) {
  for (EnvironmentSampling mode : {EnvironmentSampling::Importance, EnvironmentSampling::Uniform}) {
    const EnvironmentLight env(kSunSky, 1.0f, mode);
    int black = 0;
    for (int k = 0; k < 100'000; ++k) {
      RandomStream rs(17, 0, k);
      const std::optional<LightLiSample> s = env.sampleLi(kContext, rs.get2D());
      ASSERT_TRUE(s) << k;
      EXPECT_TRUE(s->infinite);
      EXPECT_EQ(s->pdf, env.pdfLi(kContext, s->wi, {}));
      EXPECT_EQ(s->L, env.Le(Ray{kContext.p, s->wi}));
      black += isBlack(s->L);
      if (HasFailure()) return;
    }
    if (mode == EnvironmentSampling::Importance)
      EXPECT_EQ(black, 0);
    else
      EXPECT_GT(black, 1000) << "uniform sampling reaches the black rows";
  }
  const EnvironmentLight env(kSunSky, 1.0f);
  EXPECT_EQ(env.pdfLi(kContext, {0, -1, 0.01f}, {}), 0.0f) << "black texel near the nadir";
  EXPECT_EQ(env.pdfLi(kContext, {0, 1, 0}, {}), 0.0f) << "the pole itself: sin θ = 0";
}

// Φ = π · 4πR² · L̄: a map that is L on the upper hemisphere and 0 below averages L/2 over the
// sphere; a constant map is the constant sky.
TEST(EnvironmentMap, PowerIsThatOfTheSphereMean) {
  constexpr float kRadius = 3;
  const double sphere = 4 * M_PI * M_PI * kRadius * kRadius;
  const Color L(0.5f, 1, 2);
  const EnvironmentLight half(
      test::mapSky(makeMap(6, 4, [&](int, int y) { return y < 2 ? L : Color(0.0f); }), 3), kRadius);
  for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(half.power()[c], float(sphere * 3 * L[c] / 2));
  const EnvironmentLight constant(test::mapSky(makeMap(5, 3, [&](int, int) { return L; })),
                                  kRadius);
  const EnvironmentLight sky(EnvironmentDesc(L), kRadius);
  for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(constant.power()[c], sky.power()[c]);
}

TEST(EnvironmentMap, EmitsLightUnlessBlackOrScaledToZero) {
  const auto black = makeMap(2, 2, [](int, int) { return Color(0.0f); });
  const auto dot =
      makeMap(2, 2, [](int x, int y) { return Color(x == 1 && y == 1 ? 1.0f : 0.0f); });
  EXPECT_FALSE(emitsLight(test::mapSky(black)));
  EXPECT_TRUE(emitsLight(test::mapSky(dot)));
  EXPECT_FALSE(emitsLight(test::mapSky(dot, 0)));
  EXPECT_FALSE(emitsLight(EnvironmentDesc(Color(0.0f))));
}

// ---- renders against closed forms ---------------------------------------------------------------

std::string caseName(const testing::TestParamInfo<RenderCase>& info) {
  return std::string(info.param.preset) + "_" +
         std::string(nameOf(kEnvironmentSamplingNames, info.param.sampling));
}

void PrintTo(const RenderCase& c, std::ostream* os) {
  *os << c.preset << " with env sampling " << nameOf(kEnvironmentSamplingNames, c.sampling);
}

test::Rendered renderUnder(const Scene& scene, const RenderCase& c,
                           const RenderScene::LightSamplerFactory& lightSampler = {}) {
  Settings settings = test::presetSettings(scene, c.preset);
  settings.maxDepth = 4;
  settings.envSampling = c.sampling;
  return test::renderScene(scene, settings, 16384, 0, 11, lightSampler);
}

const Color kL(0.5f, 1.0f, 2.0f);

// The furnace: a constant map c around a white diffuse object; every pixel sees c.
class EnvironmentMapFurnace : public testing::TestWithParam<RenderCase> {};

const EnvironmentDesc kConstantMap = test::mapSky(makeMap(16, 8, [](int, int) { return kL; }));

TEST_P(EnvironmentMapFurnace, WhiteSphereIsInvisible) {
  const auto r = renderUnder(test::skySphereScene(kConstantMap, 1.0f), GetParam());
  EXPECT_EQ(test::disagreementWithConstant(r.film, kL, kRenderAlpha), "");
  EXPECT_TRUE(test::resolvesRelativeError(r.film, kL, 0.01, kRenderAlpha));
}

TEST_P(EnvironmentMapFurnace, WhitePlaneIsInvisible) {
  const auto r = renderUnder(test::skyPlaneScene(kConstantMap, 1.0f), GetParam());
  EXPECT_EQ(test::disagreementWithConstant(r.film, kL, kRenderAlpha), "");
  EXPECT_TRUE(test::resolvesRelativeError(r.film, kL, 0.01, kRenderAlpha));
}

INSTANTIATE_TEST_SUITE_P(Presets, EnvironmentMapFurnace, testing::ValuesIn(kFurnaceCases),
                         caseName);

// L above the horizon, 0 below (8 × 4 texels: the horizon is the edge between rows 1 and 2), over
// the upward plane of albedo ρ: E = πL, L_o = ρ E / π = ρL.
constexpr float kRho = 0.6f;
const EnvironmentDesc kUpperHemisphere =
    test::mapSky(makeMap(8, 4, [](int, int y) { return y < 2 ? kL : Color(0.0f); }));

class EnvironmentMapHemisphere : public testing::TestWithParam<RenderCase> {};

TEST_P(EnvironmentMapHemisphere, DiffusePlaneReflectsRhoTimesL) {
  const auto r = renderUnder(test::skyPlaneScene(kUpperHemisphere, kRho), GetParam());
  EXPECT_EQ(test::disagreementWithConstant(r.film, kL * kRho, kRenderAlpha), "");
  EXPECT_TRUE(test::resolvesRelativeError(r.film, kL * kRho, 0.01, kRenderAlpha))
      << "a 1 % error in the image mean would go unnoticed";
}

// NEE through the twin (its light sampler hands out only the twin); the path's own escapes still
// meet the real light. The same check must now fail.
class OnlyTheTwin : public LightSampler {
 public:
  explicit OnlyTheTwin(const Light& light) : twin_(light) {}
  std::optional<SampledLight> sample(const LightSampleContext&, uint64_t) const override {
    return SampledLight{&twin_, 1};
  }
  float pmf(const LightSampleContext&, const Light&) const override { return 1; }

 private:
  ForgetsSinTheta twin_;
};

TEST(EnvironmentMapTwin, WithoutSinThetaItFailsTheHemisphereUnderNeeAndMis) {
  for (const char* preset : {"nee", "mis"}) {
    const auto r = renderUnder(test::skyPlaneScene(kUpperHemisphere, kRho),
                               {preset, EnvironmentSampling::Importance},
                               [](LightList lights) -> std::unique_ptr<LightSampler> {
                                 return std::make_unique<OnlyTheTwin>(*lights[0]);
                               });
    const std::string verdict = test::disagreementWithConstant(r.film, kL * kRho, kRenderAlpha);
    EXPECT_NE(verdict, "") << preset;
    std::printf("[twin] %s: %s\n", preset, verdict.c_str());
  }
}

INSTANTIATE_TEST_SUITE_P(Presets, EnvironmentMapHemisphere, testing::ValuesIn(kHemisphereCases),
                         caseName);

// ---- the scene format ---------------------------------------------------------------------------

// A Radiance .hdr of flat (not run-length encoded) RGBE pixels.
std::string radianceHdr(int width, int height, const std::function<Color(int, int)>& radiance) {
  std::string out =
      fmt::format("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {} +X {}\n", height, width);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const Color c = radiance(x, y);
      const float v = maxComponent(c);
      if (v < 1e-32f) {
        out.append(4, '\0');
        continue;
      }
      int e = 0;
      const float scale = std::frexp(v, &e) * 256 / v;
      for (float channel : {c.x, c.y, c.z}) out.push_back(char(int(channel * scale)));
      out.push_back(char(e + 128));
    }
  return out;
}

// Exactly representable in RGBE: (1, 0.5, 0.25) and (4, 2, 1) times powers of two.
Color hdrTexel(int x, int y) { return Color(1, 0.5f, 0.25f) * float(1 << (x + 2 * y)); }

std::string sceneWith(const std::string& environment) {
  return R"({"camera": {"type": "perspective", "position": [0, 0, 5], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_y": 40},
    "film": {"width": 4, "height": 4}, "render": {"spp": 1, "max_depth": 1},
    "environment": )" +
         environment + "}";
}

std::string loadError(const std::string& path) {
  try {
    loadSceneByPathOrName(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(loaded)";
}

TEST(EnvironmentMapLoader, ReadsAnHdrMapBesideTheScene) {
  const std::string dir = test::makeTempDir();
  std::filesystem::create_directory(dir + "/maps");
  test::writeFile(dir + "/maps/sky.hdr", radianceHdr(2, 2, hdrTexel));
  test::writeFile(dir + "/scene.json",
                  sceneWith(R"({"file": "maps/sky.hdr", "scale": 2.5, "rotation_degrees": 450})"));
  const Scene scene = loadSceneByPathOrName(dir + "/scene.json");
  ASSERT_TRUE(scene.environment() && scene.environment()->map);
  const Texture& map = *scene.environment()->map;
  ASSERT_EQ(map.width(), 2);
  ASSERT_EQ(map.height(), 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x) EXPECT_EQ(map.texel(x, y).rgb, hdrTexel(x, y)) << x << " " << y;
  EXPECT_EQ(scene.environment()->scale, 2.5f);
  EXPECT_EQ(scene.environment()->rotationDegrees, 90.0f);
  // The map is part of the scene's content: another map, another hash (checkpoints refuse it).
  test::writeFile(dir + "/maps/sky.hdr", radianceHdr(2, 2, [](int, int) { return Color(1); }));
  EXPECT_NE(loadSceneByPathOrName(dir + "/scene.json").contentHash, scene.contentHash);
}

TEST(EnvironmentMapLoader, ReadsAnExrMap) {
  const std::string dir = test::makeTempDir();
  Image image;
  image.width = 3;
  image.height = 2;
  image.rgb = {0.1f, 0.2f, 0.3f, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 1e4f, 2e4f, 3e4f};
  writeExr(image, dir + "/sky.exr");
  test::writeFile(dir + "/scene.json", sceneWith(R"({"file": "sky.exr"})"));
  const Scene scene = loadSceneByPathOrName(dir + "/scene.json");
  ASSERT_TRUE(scene.environment() && scene.environment()->map);
  const Texture& map = *scene.environment()->map;
  ASSERT_EQ(map.width(), 3);
  EXPECT_EQ(map.texel(2, 1).rgb, Color(1e4f, 2e4f, 3e4f));
  EXPECT_EQ(scene.environment()->scale, 1.0f);
  EXPECT_EQ(scene.environment()->rotationDegrees, 0.0f);
}

TEST(EnvironmentMapLoader, BadMapsAndFieldsNameTheFileAndThePlace) {
  const std::string dir = test::makeTempDir();
  test::writeFile(dir + "/sky.hdr", radianceHdr(2, 2, hdrTexel));
  test::writeFile(dir + "/garbage.hdr", "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X");
  // Run-length encoded scanlines that stb_image would loop on forever (image/stb_codecs.cpp).
  const std::string rle = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 8\n\x02\x02";
  test::writeFile(dir + "/zero-run.hdr", rle + std::string("\x00\x08\x00", 3));
  test::writeFile(dir + "/cut-short.hdr", rle + std::string("\x00\x08\x88", 3));
  for (const auto& [name, value] : {std::pair{"negative", -1.0f}, std::pair{"nan", NAN}}) {
    Image image;
    image.width = 2;
    image.height = 1;
    image.rgb = {1, 1, 1, 1, value, 1};
    writeExr(image, dir + "/" + name + ".exr");
  }
  const std::string scene = dir + "/scene.json";
  const std::pair<std::string, std::string> cases[] = {
      {R"({"radiance": [1, 1, 1], "file": "sky.hdr"})",
       "environment: give either \"radiance\" (a constant sky) or \"file\""},
      {R"({})", "environment: needs \"radiance\""},
      {R"({"radiance": [1, 1, 1], "scale": 2})", "environment.scale: applies to a map"},
      {R"({"file": "sky.hdr", "radiance_scale": 2})", "environment.radiance_scale: unknown field"},
      {R"({"file": ""})", "environment.file: must name a file"},
      {R"({"file": "none.hdr"})",
       "environment.file: cannot read the map: " + dir + "/none.hdr: no such file"},
      {R"({"file": "garbage.hdr"})",
       "environment.file: cannot read the map: " + dir + "/garbage.hdr: cannot read image"},
      {R"({"file": "zero-run.hdr"})", "environment.file: cannot read the map: " + dir +
                                          "/zero-run.hdr: corrupt Radiance HDR: scanline 0 has a "
                                          "run of length 0"},
      {R"({"file": "cut-short.hdr"})", "environment.file: cannot read the map: " + dir +
                                           "/cut-short.hdr: corrupt Radiance HDR: scanline 0 is "
                                           "cut short"},
      {R"({"file": "negative.exr"})",
       "environment.file: " + dir + "/negative.exr: texel (1, 0) is (1.000000, -1.000000"},
      {R"({"file": "nan.exr"})", "environment.file: " + dir + "/nan.exr: texel (1, 0) is"},
      {R"({"file": "sky.hdr", "scale": -1})", "environment.scale: must lie in [0, "},
      {R"({"file": "sky.hdr", "scale": 1e30})",
       "environment.scale: times the map's brightest texel exceeds"},
      {R"({"file": "sky.hdr", "rotation_degrees": "east"})",
       "environment.rotation_degrees: must be a number"},
  };
  for (const auto& [environment, expected] : cases) {
    test::writeFile(scene, sceneWith(environment));
    EXPECT_EQ(loadError(scene).rfind(scene + ": " + expected, 0), 0u)
        << environment << "\n  gave: " << loadError(scene);
  }
}

TEST(EnvironmentMapLoader, BuiltinSunSkyHasItsMap) {
  const Scene scene = loadSceneByPathOrName("sun-sky");
  ASSERT_TRUE(scene.environment() && scene.environment()->map);
  EXPECT_EQ(scene.environment()->map->width(), 2 * scene.environment()->map->height());
  EXPECT_TRUE(emitsLight(*scene.environment()));
}

// The switch is a render flag (and so a --vary axis), and warns when NEE is off.
TEST(EnvironmentMapCli, EnvSamplingIsARenderFlag) {
  const test::CliResult help = test::runStrata({"render", "--help"});
  EXPECT_NE(help.out.find("--env-sampling"), std::string::npos);
  const std::string dir = test::makeTempDir();
  const test::CliResult r =
      test::runStrata({"render", "sun-sky", "--width", "4", "--height", "4", "--spp", "1",
                       "--env-sampling", "uniform", "--no-nee", "--quiet", "-o", dir + "/a.exr"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("--env-sampling has no effect without next event estimation"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(std::get<std::string>(readExr(dir + "/a.exr").metadata.at("env_sampling")), "uniform");
  EXPECT_NE(test::runStrata({"render", "sun-sky", "--env-sampling", "cosine"}).code, 0);
}

}  // namespace
}  // namespace strata
