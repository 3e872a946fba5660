// The sphere light (lights/sphere_light.h), sampled uniformly in its cone: χ² of sampleLi against
// pdfLi near, far, from inside and as small and distant as veach-mis's smallest light; each sample
// against pdfLi and the sphere; a float-precise pdf far away, and none where it is no float;
// E[1/pdf] = Ω.
#include "strata/lights/sphere_light.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "strata/core/random.h"
#include "strata/sampling/warps.h"
#include "tests/support/analytic_lights.h"
#include "tests/support/chi2.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

using namespace test;  // the analytic lights and χ² wrappers of tests/support/analytic_lights.h

constexpr double kAlpha = 0.01;
// Every χ² case of this file that must pass, one false alarm in 100 runs over all of them.
const Chi2Budget kChi2(kAlpha, {"sphere near (d = 1.5 r)", "sphere far (d = 50 r)",
                                "sphere from inside", "tiny distant sphere, radial"});

TEST(LightChi2, SphereNear) {
  const LightDesc l = sphereLight({0.3f, -0.2f, 0.5f}, 0.7f);
  const Vec3 ref = l.center - normalize(Vec3(1, 2, -0.5f)) * (1.5f * l.radius);  // d = 1.5 r
  const char* name = "sphere near (d = 1.5 r)";
  expectChi2Passes(name, l, ref, TriangleSampling::Area, kChi2.caseAlpha(name), coarseBins());
}

// d = 50 r: the cone is 1.26e-3 sr, 1 − cos θ_max ≈ 2e-4, far below one default bin. The sphere is
// put straight above the shading point (world +z, no rotation needed), where the equal-area bins
// are rings, and cos θ is cut into ~95 000 bins so that the cap spans 9.5 rings × 40 sectors. The
// cap's edge then sits in the middle of a ring: with integration resolution 2 every sub-cell is
// wholly inside or outside the cap, so the plain midpoint rule is exact for the constant pdf (no
// sub-cell averaging needed) and the cheap resolution costs nothing in accuracy.
TEST(LightChi2, SphereFar) {
  const LightDesc l = sphereLight({0.25f, -0.5f, 11.0f}, 0.2f);
  const Vec3 ref{0.25f, -0.5f, 1.0f};  // d = 10 = 50 r
  const double oneMinusCos = sphereOneMinusCos(l, ref);
  Chi2Options o;
  o.cosThetaBins = 2 * int(std::lround(9.5 / oneMinusCos));  // ring width 2/bins, cap 9.5 rings
  o.phiBins = 40;
  o.integrationResolution = 2;
  const char* name = "sphere far (d = 50 r)";
  expectChi2Passes(name, l, ref, TriangleSampling::Area, kChi2.caseAlpha(name), o,
                   /*averageSubcells=*/false);
}

TEST(LightChi2, SphereFromInside) {
  const LightDesc l = sphereLight({0.3f, -0.2f, 0.5f}, 0.7f);
  const Vec3 ref = l.center + Vec3(0.2f, -0.25f, 0.3f);
  const char* name = "sphere from inside";
  expectChi2Passes(name, l, ref, TriangleSampling::Area, kChi2.caseAlpha(name), coarseBins());
}

// A sphere as small and distant as veach-mis's smallest light (r = 0.0333 at d = 10, 1 − cos θ_max
// ≈ 5.5e-6, below what a float cos θ near 1 can resolve): 1 − cos θ of the samples, as a fraction
// of 1 − cos θ_max, must be uniform. Ten equal-probability rings, χ² with gammaQ.
TEST(LightChi2, TinyDistantSphereIsUniformInItsCone) {
  const LightDesc l = sphereLight({-3.75f, 0, 0}, 0.03333f);
  const std::unique_ptr<Light> light = makeLight(l, TriangleSampling::Area);
  const Vec3 ref{2.25f, 8.0f, 0.0f};  // d = 10
  const double omc = sphereOneMinusCos(l, ref);
  const double ax = double(l.center.x) - ref.x, ay = double(l.center.y) - ref.y,
               az = double(l.center.z) - ref.z;
  const double alen = std::sqrt(ax * ax + ay * ay + az * az);
  constexpr int kRings = 10, kN = 1'000'000;
  std::vector<double> count(kRings, 0);
  for (int k = 0; k < kN; ++k) {
    RandomStream sampler(11, 0, k);
    const std::optional<LightLiSample> s = light->sampleLi(at(ref), sampler.get2D());
    ASSERT_TRUE(s.has_value());
    // Angle to the axis, accurately: atan2(|w × a|, w · a).
    const double w[3] = {s->wi.x, s->wi.y, s->wi.z}, a[3] = {ax / alen, ay / alen, az / alen};
    const double cx = w[1] * a[2] - w[2] * a[1], cy = w[2] * a[0] - w[0] * a[2],
                 cz = w[0] * a[1] - w[1] * a[0];
    const double theta =
        std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), w[0] * a[0] + w[1] * a[1] + w[2] * a[2]);
    const double oneMinusCos = 2 * std::sin(theta / 2) * std::sin(theta / 2);
    const double f = oneMinusCos / omc;
    ASSERT_LE(f, 1.0 + 1e-3) << "sample outside the cone";
    count[std::min(kRings - 1, int(f * kRings))] += 1;
  }
  double chi2 = 0;
  for (double c : count) chi2 += (c - kN / kRings) * (c - kN / kRings) / (kN / kRings);
  const double p = gammaQ(0.5 * (kRings - 1), 0.5 * chi2);
  const char* name = "tiny distant sphere, radial";
  std::printf("[chi2] %-34s chi2 = %.2f, dof = %d, p = %.4g\n", name, chi2, kRings - 1, p);
  EXPECT_GE(p, kChi2.caseAlpha(name)) << "chi2 = " << chi2;
}

// ---- each sample against pdfLi() and the sphere -----------------------------------------------

TEST(LightConsistency, SphereSamplesMatchPdfAndLieOnTheLight) {
  const LightDesc l = sphereLight({0.3f, -0.2f, 0.5f}, 0.7f);
  const std::unique_ptr<Light> light = makeLight(l, TriangleSampling::Area);
  int inside = 0;
  for (int i = 0; i < 2000; ++i) {
    RandomStream rs(22, 0, i);
    // Distances from 0 to ~60 r, in every direction.
    const Vec3 dir = sampleUniformSphere(rs.get2D());
    const float d = l.radius * (i % 3 == 0 ? 1.2f * rs.get1D() : std::exp(4.1f * rs.get1D()));
    const Vec3 ref = l.center + dir * d;
    inside += length(ref - l.center) <= l.radius;
    for (int k = 0; k < 20; ++k) {
      const std::optional<LightLiSample> s = light->sampleLi(at(ref), rs.get2D());
      ASSERT_TRUE(s.has_value());
      expectSampleConsistent(l, *light, ref, *s);
      if (HasFailure()) return;
    }
  }
  EXPECT_GT(inside, 300);
}

// pdfLi() of a distant small sphere keeps its precision: 1/(2π(1 − cos θ_max)) to 1e-5 relative,
// where computing 1 − cos θ_max in float would be off by up to ~1 %.
TEST(LightConsistency, DistantSpherePdfIsPrecise) {
  for (double ratio : {50.0, 300.0, 3000.0, 30000.0}) {
    const LightDesc l = sphereLight({-3.75f, 0, 0}, 0.03333f);
    const std::unique_ptr<Light> light = makeLight(l, TriangleSampling::Area);
    const Vec3 ref = l.center + Vec3(0.6f, 0.8f, 0) * float(ratio * l.radius);
    const double expected = 1.0 / (2 * M_PI * sphereOneMinusCos(l, ref));
    RandomStream rs(25, 0, 0);
    const std::optional<LightLiSample> s = light->sampleLi(at(ref), rs.get2D());
    ASSERT_TRUE(s) << ratio;
    EXPECT_NEAR(s->pdf, expected, 1e-5 * expected) << "d = " << ratio << " r";
    EXPECT_EQ(light->pdfLi(at(ref), s->wi, s->pLight), s->pdf);
    expectSampleConsistent(l, *light, ref, *s);
  }
}

// A sphere too small for its cone density to be a float: 1/(2π(1 − cos θ_max)) ≈ d²/(π r²) ≈
// 3e39 > FLT_MAX for r = 1e-20 at d = 1. sampleLi gives nothing and pdfLi 0 (finite), so the two
// agree and no MIS weight sees an infinity. A tiny but representable one (r = 1e-6, pdf ≈ 3e11)
// still gives one finite density both ways, the cone's.
TEST(LightConsistency, SphereTooSmallForAFloatDensityIsNeverSampled) {
  const Vec3 ref{0.1f, 0.2f, 0.3f};
  const Vec3 axis = normalize(Vec3(1, 2, 2));
  const LightDesc vanishing = sphereLight(ref + axis, 1e-20f);
  const std::unique_ptr<Light> vanishingLight = makeLight(vanishing, TriangleSampling::Area);
  ASSERT_GT(1.0 / (2 * M_PI * sphereOneMinusCos(vanishing, ref)),
            double(std::numeric_limits<float>::max()));
  for (int k = 0; k < 1000; ++k) {
    RandomStream rs(26, 0, k);
    EXPECT_FALSE(vanishingLight->sampleLi(at(ref), rs.get2D()).has_value());
    // Any direction into the cone, with the point a ray along it finds (≈ the near pole).
    const Vec3 w = normalize(axis + 1e-21f * sampleUniformSphere(rs.get2D()));
    const float pdf = vanishingLight->pdfLi(at(ref), w, vanishing.center - vanishing.radius * w);
    EXPECT_TRUE(std::isfinite(pdf));
    EXPECT_EQ(pdf, 0.0f);
    if (HasFailure()) return;
  }

  const LightDesc tiny = sphereLight(ref + axis, 1e-6f);
  const std::unique_ptr<Light> tinyLight = makeLight(tiny, TriangleSampling::Area);
  const double expected = 1.0 / (2 * M_PI * sphereOneMinusCos(tiny, ref));
  ASSERT_LT(expected, double(std::numeric_limits<float>::max()));
  for (int k = 0; k < 1000; ++k) {
    RandomStream rs(27, 0, k);
    const std::optional<LightLiSample> s = tinyLight->sampleLi(at(ref), rs.get2D());
    ASSERT_TRUE(s.has_value());
    ASSERT_TRUE(std::isfinite(s->pdf));
    EXPECT_EQ(tinyLight->pdfLi(at(ref), s->wi, s->pLight), s->pdf);
    EXPECT_NEAR(s->pdf, expected, 1e-5 * expected);
  }
}

// ---- E[1/pdf] = the subtended solid angle ----------------------------------------------------

TEST(LightSolidAngle, MeanInversePdfIsTheSubtendedSolidAngleOfASphere) {
  const LightDesc sphere = sphereLight({0.3f, -0.2f, 0.5f}, 0.7f);
  const LightDesc xs = sphereLight({-3.75f, 0, 0}, 0.03333f);
  expectMeanInversePdfIsTheSolidAngle(
      {
          {"sphere near", sphere, sphere.center + Vec3(0, 0, 1.5f * sphere.radius),
           TriangleSampling::Area},
          {"sphere far", sphere, sphere.center + Vec3(0, 50 * sphere.radius, 0),
           TriangleSampling::Area},
          {"sphere inside (4π)", sphere, sphere.center + Vec3(0.2f, -0.25f, 0.3f),
           TriangleSampling::Area},
          {"veach-mis xs sphere", xs, Vec3(2.25f, 8.0f, 0.0f), TriangleSampling::Area},
      },
      kAlpha);
}

}  // namespace
}  // namespace strata
