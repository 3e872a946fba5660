// The constant environment (lights/environment_light.h; the map is environment_map_test.cpp):
// sampled cosine-weighted about the shading normal, χ² against pdfLi; each sample's density is
// pdfLi's and nothing comes from below; its radiance and power.
#include "strata/lights/environment_light.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <optional>

#include "strata/core/random.h"
#include "strata/sampling/warps.h"
#include "tests/support/analytic_lights.h"
#include "tests/support/chi2.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

using namespace test;  // the χ² wrappers of tests/support/analytic_lights.h

constexpr double kAlpha = 0.01;
// Every χ² case of this file that must pass, one false alarm in 100 runs over all of them.
const Chi2Budget kChi2(kAlpha, {"environment (cosine about n)"});

// The constant sky, sampled cosine-weighted about the shading normal (environment_light.h). Its
// pdf goes to 0 continuously at the horizon of n but has a kink there, and a sliver of the
// hemisphere between integration points would get no expected count: the horizon is given to
// SubcellAveragedPdf as the rim of a cone of half-angle 90° about n, refined like a sphere's.
// The normal is generic (not along a bin axis), so the horizon crosses the grid obliquely.
const LightSampleContext kSkyContext{{0.2f, -0.4f, 1.3f}, normalize(Vec3(0.3f, -0.5f, 0.8f))};
const Color kSky{0.5f, 1.0f, 2.0f};

TEST(LightChi2, EnvironmentIsCosineWeightedAboutTheShadingNormal) {
  const EnvironmentLight env(EnvironmentDesc(kSky), 3.0f);
  const Chi2Options o = coarseBins();
  Silhouette horizon;
  horizon.cone = true;
  horizon.axis = kSkyContext.n;
  horizon.cosMax = 0;
  const Chi2Result r = chi2TestDirections(
      directionsOf(env, kSkyContext),
      SubcellAveragedPdf(
          [&](const Vec3& w) -> double { return env.pdfLi(kSkyContext, w, Vec3(0.0f)); }, o,
          horizon),
      o);
  const char* name = "environment (cosine about n)";
  std::printf("[chi2] %-34s %s\n", name, r.describe().c_str());
  expectChi2Passes(name, r, kChi2.caseAlpha(name));
}

// ---- each sample, the radiance and the power --------------------------------------------------

// E[1/pdf] is no test here: for cosine sampling 1/pdf = π/cos θ has infinite variance. The
// distribution itself is LightChi2.EnvironmentIsCosineWeightedAboutTheShadingNormal.
TEST(EnvironmentLight, SampledPdfIsPdfLiAndNothingComesFromBelow) {
  const EnvironmentLight env(EnvironmentDesc(kSky), 3.0f);
  const LightSampleContext& ctx = kSkyContext;
  // pdfLi recomputes cos θ from the world direction sampleLi rotated out of its local frame: the
  // two cosines differ by the rounding of a rotation and a dot product of unit vectors, a few ulp
  // of 1 (16 · 2⁻²⁴ bounds it), which is visible next to the 1e-5 relative only near the horizon.
  const float absTolerance = 16 * 0x1p-24f * kInvPi;
  int below = 0;
  for (int k = 0; k < 100'000; ++k) {
    RandomStream rs(61, 0, k);
    // nullopt only where the density is 0: u on the disk's rim, the horizon.
    if (const std::optional<LightLiSample> s = env.sampleLi(ctx, rs.get2D())) {
      EXPECT_TRUE(s->infinite);
      EXPECT_EQ(s->L, kSky);
      EXPECT_NEAR(length(s->wi), 1.0f, 1e-5f);
      EXPECT_GT(s->pdf, 0.0f);
      EXPECT_NEAR(env.pdfLi(ctx, s->wi, Vec3(0.0f)), s->pdf, 1e-5f * s->pdf + absTolerance);
    }
    const Vec3 w = sampleUniformSphere(rs.get2D());
    if (dot(ctx.n, w) < 0) {
      ++below;
      EXPECT_EQ(env.pdfLi(ctx, w, Vec3(0.0f)), 0.0f) << "density below the shading hemisphere";
    }
    if (HasFailure()) return;
  }
  EXPECT_GT(below, 45'000);
  EXPECT_EQ(env.pdfLi(ctx, -ctx.n, Vec3(0.0f)), 0.0f);
  EXPECT_FLOAT_EQ(env.pdfLi(ctx, ctx.n, Vec3(0.0f)), kInvPi);
}

TEST(EnvironmentLight, RadianceAndPower) {
  constexpr float kRadius = 3.0f;
  const EnvironmentLight env(EnvironmentDesc(kSky), kRadius, EnvironmentSampling::Importance, 7);
  EXPECT_EQ(env.type(), Light::Type::Infinite);
  EXPECT_EQ(env.index(), 7u);
  EXPECT_EQ(env.Le(Ray{Vec3(0.0f), Vec3(0, 0, 1)}), kSky);
  EXPECT_EQ(env.L(Vec3(0, 0, 1), Point2{0, 0}, Vec3(0, 0, 1)), Color(0.0f))
      << "no surface emits the sky";
  // Φ = π · 4πR² · Le: a sphere of the scene's bounding radius bathed in Le.
  const double scale = 4 * M_PI * M_PI * kRadius * kRadius;
  EXPECT_FLOAT_EQ(env.power().x, float(scale * kSky.x));
  EXPECT_FLOAT_EQ(env.power().y, float(scale * kSky.y));
  EXPECT_FLOAT_EQ(env.power().z, float(scale * kSky.z));
}

}  // namespace
}  // namespace strata
