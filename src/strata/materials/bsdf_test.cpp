// Every check here compares against a number derived from a stated false-alarm rate or from float
// rounding, so a wrong BSDF fails: χ² of sample() against pdf() (and of the visible-normal sampler
// against D_wo), sample weights against eval·cos/pdf, dielectric lobe frequencies against Fresnel,
// the laws of reflection and refraction, and white-furnace energy balances.
#include "strata/materials/bsdf.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "strata/core/random.h"
#include "tests/support/chi2.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

using test::Chi2Options;
using test::chi2TestDirections;

constexpr double kAlpha = 0.01;
constexpr std::array<float, 4> kRoughness{0.05f, 0.2f, 0.5f, 1.0f};
constexpr std::array<float, 4> kThetaDeg{0.0f, 30.0f, 60.0f, 85.0f};
// Šidák over the χ² cases of this file that must pass (diffuse, then the glossy BSDF and the
// visible-normal sampler on the roughness × angle grid), so together they raise a false alarm 1 %
// of the time. The rejection tests must fail at the same per-case level.
constexpr int kChi2Cases = 1 + 2 * int(kRoughness.size() * kThetaDeg.size());
const double kCaseAlpha = test::sidakAlpha(kAlpha, kChi2Cases);
// Two computations of one float expression along different paths agree to a few ulps; 1e-4 leaves
// room for the ≈10 roundings in each without hiding any modelling error.
constexpr float kRoundingTolerance = 1e-4f;

// A unit direction at polar angle θ and an azimuth off the axes, so both x and y take part.
Vec3 direction(double thetaDeg, double phi = 1.0) {
  const double theta = thetaDeg * M_PI / 180.0;
  return {float(std::sin(theta) * std::cos(phi)), float(std::sin(theta) * std::sin(phi)),
          float(std::cos(theta))};
}

Material diffuse(Color albedo) {
  Material m;
  m.kind = DiffuseMaterial{albedo};
  return m;
}

Material glossy(float roughness, Color reflectance = Color(1.0f)) {
  Material m;
  m.kind = GlossyMaterial{reflectance, roughness};
  return m;
}

Material mirror(Color reflectance) {
  Material m;
  m.kind = MirrorMaterial{reflectance};
  return m;
}

Material dielectric(float ior) {
  Material m;
  m.kind = DielectricMaterial{ior};
  return m;
}

std::optional<Vec3> sampledDirection(const Bsdf& bsdf, const Vec3& wo, Point2 u) {
  const std::optional<BsdfSample> s = bsdf.sample(wo, u, 0.5f);
  if (!s) return std::nullopt;
  return s->wi;
}

// The shared χ² helper bins in (cos θ, φ) about its +z axis, where bins are thin rings: a lobe of
// width ≈ α around the local normal falls into the top ring, and the helper's midpoint rule
// misjudges its mass there (by 0.8 % for D_wo at α = 0.05 and 0.09 % at α = 0.2, as the pdf's
// slope at the pole grows like 1/α⁴), which 1e6 samples detect. The microfacet cases therefore
// hand the helper directions in a turned frame, helper (x, y, z) = local (y, z, x): the normal lies
// on the helper's equator, where bins are nearly square, and the local horizon becomes the
// meridians φ = 0 and π, which are bin edges, so the pdf's jump there is still integrated exactly.
// A cyclic permutation of the axes is a rotation, and exact in float.
test::Chi2Result chi2WithNormalOnEquator(const std::function<std::optional<Vec3>(Point2)>& sample,
                                         const std::function<double(const Vec3&)>& pdf,
                                         const Chi2Options& options = {}) {
  return chi2TestDirections(
      [&](Point2 u) -> std::optional<Vec3> {
        const std::optional<Vec3> w = sample(u);
        if (!w) return std::nullopt;
        return Vec3(w->y, w->z, w->x);
      },
      [&](const Vec3& h) { return pdf(Vec3(h.z, h.x, h.y)); }, options);
}

bool relativelyClose(double a, double b, double tolerance) {
  return std::fabs(a - b) <= tolerance * std::max(std::fabs(a), std::fabs(b));
}

// Running mean and variance of i.i.d. Monte Carlo terms (Welford).
struct MeanEstimate {
  long n = 0;
  double mean = 0, m2 = 0;

  void add(double x) {
    ++n;
    const double d = x - mean;
    mean += d / n;
    m2 += d * (x - mean);
  }
  double standardError() const { return std::sqrt(m2 / (n - 1) / n); }
};

using GridCase = std::tuple<float, float>;  // roughness, θo in degrees

std::string gridCaseName(const testing::TestParamInfo<GridCase>& info) {
  std::string name = "roughness" + std::to_string(std::get<0>(info.param)).substr(0, 4) + "_theta" +
                     std::to_string(int(std::get<1>(info.param)));
  std::replace(name.begin(), name.end(), '.', '_');
  return name;
}

// ---------------------------------------------------------------------------------------------
// χ²: samples follow the pdf

TEST(Bsdf, DiffuseSampleMatchesPdf) {
  const Material material = diffuse(Color(0.5f));
  const Bsdf bsdf(material, true);
  const Vec3 wo = direction(30);
  const auto r = chi2TestDirections([&](Point2 u) { return sampledDirection(bsdf, wo, u); },
                                    [&](const Vec3& wi) { return bsdf.pdf(wo, wi); });
  RecordProperty("chi2", r.describe());
  EXPECT_TRUE(r.passes(kCaseAlpha)) << r.describe();
  EXPECT_NEAR(r.pdfIntegral, 1.0, 1e-3) << r.describe();
}

class GlossyChi2 : public testing::TestWithParam<GridCase> {};

TEST_P(GlossyChi2, SampleMatchesPdf) {
  const auto [roughness, thetaDeg] = GetParam();
  const Material material = glossy(roughness);
  const Bsdf bsdf(material, true);
  const Vec3 wo = direction(thetaDeg);
  const auto r = chi2WithNormalOnEquator([&](Point2 u) { return sampledDirection(bsdf, wo, u); },
                                         [&](const Vec3& wi) { return bsdf.pdf(wo, wi); });
  RecordProperty("chi2", r.describe());
  EXPECT_TRUE(r.passes(kCaseAlpha)) << r.describe();
  // Samples below the horizon fail; the pdf covers the rest (the χ² compares the two masses).
  EXPECT_LE(r.pdfIntegral, 1.0 + 1e-3) << r.describe();
}

INSTANTIATE_TEST_SUITE_P(Bsdf, GlossyChi2,
                         testing::Combine(testing::ValuesIn(kRoughness),
                                          testing::ValuesIn(kThetaDeg)),
                         gridCaseName);

double visibleNormalPdf(const Vec3& wo, const Vec3& m, float alpha) {
  return ggxSmithG1(wo, alpha) * std::max(0.0f, dot(wo, m)) * ggxD(m, alpha) / wo.z;
}

class VisibleNormalChi2 : public testing::TestWithParam<GridCase> {};

TEST_P(VisibleNormalChi2, SampleMatchesDwo) {
  const auto [alpha, thetaDeg] = GetParam();
  const Vec3 wo = direction(thetaDeg);
  const auto r = chi2WithNormalOnEquator(
      [&](Point2 u) { return std::optional(sampleGgxVisibleNormal(wo, alpha, u)); },
      [&](const Vec3& m) { return visibleNormalPdf(wo, m, alpha); });
  RecordProperty("chi2", r.describe());
  EXPECT_TRUE(r.passes(kCaseAlpha)) << r.describe();
  // D_wo is normalised exactly when G1 is the Smith masking function of D: then
  // ∫ G1(wo) max(0, wo·m) D(m) dm = cos θo, the visible projected area (Heitz 2014, §2).
  EXPECT_NEAR(r.pdfIntegral, 1.0, 1e-3) << r.describe();
}

INSTANTIATE_TEST_SUITE_P(Ggx, VisibleNormalChi2,
                         testing::Combine(testing::ValuesIn(kRoughness),
                                          testing::ValuesIn(kThetaDeg)),
                         gridCaseName);

// The χ² test must be able to fail on the errors a GGX implementation typically makes.
TEST(Bsdf, Chi2RejectsAGlossyPdfOffBy10Percent) {
  const Material material = glossy(0.5f);
  const Bsdf bsdf(material, true);
  const Vec3 wo = direction(30);
  const auto r = chi2WithNormalOnEquator([&](Point2 u) { return sampledDirection(bsdf, wo, u); },
                                         [&](const Vec3& wi) { return 1.1 * bsdf.pdf(wo, wi); });
  RecordProperty("chi2", r.describe());
  EXPECT_FALSE(r.passes(kCaseAlpha)) << r.describe();
}

TEST(Ggx, Chi2RejectsTheNormalDistributionInPlaceOfTheVisibleOne) {
  // D(m) cos θm / (4 wo·m) is the pdf of sampling m from D cos θm (Walter 2007), not from D_wo.
  const float alpha = 0.5f;
  const Material material = glossy(alpha);
  const Bsdf bsdf(material, true);
  const Vec3 wo = direction(60);
  const auto r = chi2WithNormalOnEquator([&](Point2 u) { return sampledDirection(bsdf, wo, u); },
                                         [&](const Vec3& wi) -> double {
                                           if (wi.z <= 0) return 0;
                                           const Vec3 m = normalize(wo + wi);
                                           return ggxD(m, alpha) * m.z / (4 * dot(wo, m));
                                         });
  RecordProperty("chi2", r.describe());
  EXPECT_FALSE(r.passes(kCaseAlpha)) << r.describe();
}

TEST(Bsdf, Chi2RejectsA10PercentRoughnessErrorOfANarrowLobe) {
  // The narrowest lobe of the grid, sampled with α = 0.05 but judged by the pdf of α = 0.055.
  const Material material = glossy(0.05f), wrong = glossy(0.055f);
  const Bsdf bsdf(material, true), wrongBsdf(wrong, true);
  const Vec3 wo = direction(30);
  const auto r = chi2WithNormalOnEquator([&](Point2 u) { return sampledDirection(bsdf, wo, u); },
                                         [&](const Vec3& wi) { return wrongBsdf.pdf(wo, wi); });
  RecordProperty("chi2", r.describe());
  EXPECT_FALSE(r.passes(kCaseAlpha)) << r.describe();
}

// ---------------------------------------------------------------------------------------------
// Sample weights and pdfs agree with eval() and pdf(): the pdf exactly (it is the same density),
// the weight to rounding (it is computed in closed form, not as the quotient)

TEST(Bsdf, SampleWeightIsEvalCosOverPdf) {
  const Color tint(0.9f, 0.5f, 0.2f);
  std::vector<Material> materials{diffuse(tint)};
  for (float roughness : kRoughness) materials.push_back(glossy(roughness, tint));
  std::vector<float> angles(kThetaDeg.begin(), kThetaDeg.end());
  angles.push_back(89.9f);
  constexpr int n = 20'000;
  for (const Material& material : materials) {
    const Bsdf bsdf(material, true);
    for (float thetaDeg : angles) {
      const GlossyMaterial* g = material.as<GlossyMaterial>();
      SCOPED_TRACE(std::string(material.kindName()) + ", roughness " +
                   std::to_string(g ? g->roughness : 0.0f) + ", theta " + std::to_string(thetaDeg));
      const Vec3 wo = direction(thetaDeg);
      int accepted = 0, mismatches = 0;
      std::string first;
      for (int k = 0; k < n; ++k) {
        RandomStream sampler(7, 0, k);
        const std::optional<BsdfSample> s = bsdf.sample(wo, sampler.get2D(), sampler.get1D());
        if (!s) continue;
        ++accepted;
        const float pdf = bsdf.pdf(wo, s->wi);
        const Color expected = bsdf.eval(wo, s->wi) * (std::fabs(s->wi.z) / pdf);
        const bool ok = !s->specular && s->wi.z > 0 && isFinite(s->weight) && pdf > 0 &&
                        s->pdf == pdf &&
                        relativelyClose(s->weight.x, expected.x, kRoundingTolerance) &&
                        relativelyClose(s->weight.y, expected.y, kRoundingTolerance) &&
                        relativelyClose(s->weight.z, expected.z, kRoundingTolerance);
        if (!ok && mismatches++ == 0)
          first = "sample " + std::to_string(k) + ": weight (" + std::to_string(s->weight.x) +
                  ", " + std::to_string(s->weight.y) + ", " + std::to_string(s->weight.z) +
                  ") vs eval·cos/pdf (" + std::to_string(expected.x) + ", " +
                  std::to_string(expected.y) + ", " + std::to_string(expected.z) +
                  "), sample pdf " + std::to_string(s->pdf) + " vs pdf " + std::to_string(pdf);
      }
      EXPECT_GT(accepted, n / 10);
      EXPECT_EQ(mismatches, 0) << first;
    }
  }
}

TEST(Bsdf, GlossyStaysFiniteAtGrazingAnglesAndZeroRoughness) {
  const Color tint(0.9f, 0.5f, 0.2f);
  for (float roughness : {0.0f, 0.05f, 0.5f, 1.0f}) {
    const Material material = glossy(roughness, tint);
    const Bsdf bsdf(material, true);
    for (float cosTheta : {1.0f, 1e-2f, 1e-4f, 1e-6f}) {
      SCOPED_TRACE("roughness " + std::to_string(roughness) + ", cos " + std::to_string(cosTheta));
      const float sinTheta = std::sqrt(1 - cosTheta * cosTheta);
      const Vec3 wo(sinTheta * 0.6f, sinTheta * 0.8f, cosTheta);
      int bad = 0;
      for (int k = 0; k < 10'000; ++k) {
        RandomStream sampler(11, 0, k);
        const std::optional<BsdfSample> s = bsdf.sample(wo, sampler.get2D(), 0.5f);
        if (!s) continue;
        const Color f = bsdf.eval(wo, s->wi);
        // weight = R G2 / G1 ≤ R (up to rounding): a microfacet reflects at most what reaches it.
        const Color bound = tint * (1 + kRoundingTolerance);
        bad += !(isFinite(s->weight) && isFinite(f) && std::isfinite(s->pdf) && s->pdf > 0 &&
                 s->weight.x >= 0 && s->weight.x <= bound.x && s->weight.z <= bound.z);
      }
      EXPECT_EQ(bad, 0);
    }
    EXPECT_FALSE(bsdf.sample({1, 0, 0}, {0.3f, 0.6f}, 0.5f)) << "wo on the horizon";
  }
}

TEST(Bsdf, NonDeltaLobesVanishOffTheReflectionSide) {
  const Vec3 up = direction(30), down = direction(120);
  for (const Material& material : {diffuse(Color(0.5f)), glossy(0.3f)}) {
    const Bsdf bsdf(material, true);
    for (const auto& [wo, wi] : {std::pair{up, down}, std::pair{down, up}, std::pair{down, down}}) {
      EXPECT_TRUE(isBlack(bsdf.eval(wo, wi)));
      EXPECT_EQ(bsdf.pdf(wo, wi), 0.0f);
    }
    EXPECT_FALSE(bsdf.sample(down, {0.3f, 0.6f}, 0.5f));
    EXPECT_GT(bsdf.pdf(up, direction(40, 1.0 + M_PI)), 0.0f);
  }
}

// ---------------------------------------------------------------------------------------------
// GGX against the literature, computed independently in double precision

TEST(Ggx, DistributionIsNormalisedOverProjectedArea) {
  // ∫ D(m) cos θm dω = 1 (Walter 2007, eq. 4): 2π ∫ D cos θ sin θ dθ, midpoint rule in θ.
  for (float alpha : {1e-3f, 0.05f, 0.2f, 0.5f, 1.0f}) {
    constexpr int steps = 1'000'000;
    const double dTheta = 0.5 * M_PI / steps;
    double integral = 0;
    for (int i = 0; i < steps; ++i) {
      const double theta = (i + 0.5) * dTheta;
      integral += ggxD(direction(theta * 180 / M_PI), alpha) * std::cos(theta) * std::sin(theta);
    }
    EXPECT_NEAR(2 * M_PI * integral * dTheta, 1.0, 1e-4) << "alpha " << alpha;
  }
}

TEST(Ggx, EvalAndPdfMatchTheTextbookFormulas) {
  // D = α² / (π cos⁴θ (α² + tan²θ)²), Λ = (√(1 + α² tan²θ) − 1) / 2, G1 = 1 / (1 + Λ),
  // height-correlated G2 = 1 / (1 + Λo + Λi), f = R D G2 / (4 cos θo cos θi),
  // pdf = G1 D / (4 cos θo). tan²θ from x and y: 1 − cos²θ would cancel near the normal and make
  // the reference the inaccurate side.
  auto tan2 = [](const Vec3& w) {
    return (double(w.x) * w.x + double(w.y) * w.y) / (double(w.z) * w.z);
  };
  auto lambda = [&](const Vec3& w, double a) { return (std::sqrt(1 + a * a * tan2(w)) - 1) / 2; };
  const Color tint(0.9f, 0.5f, 0.2f);
  for (float alpha : kRoughness) {
    const Material material = glossy(alpha, tint);
    const Bsdf bsdf(material, true);
    for (int k = 0; k < 2000; ++k) {
      RandomStream sampler(13, 0, k);
      const Point2 u = sampler.get2D(), v = sampler.get2D();
      const Vec3 wo = direction(89.5 * u.x, 2 * M_PI * u.y),
                 wi = direction(89.5 * v.x, 2 * M_PI * v.y);
      const Vec3 m = normalize(wo + wi);
      const double a2 = double(alpha) * alpha, cos2M = 1 / (1 + tan2(m));
      const double d = a2 / (M_PI * cos2M * cos2M * (a2 + tan2(m)) * (a2 + tan2(m)));
      const double g1 = 1 / (1 + lambda(wo, alpha));
      const double g2 = 1 / (1 + lambda(wo, alpha) + lambda(wi, alpha));
      const double f = d * g2 / (4 * double(wo.z) * wi.z);
      const Color fBsdf = bsdf.eval(wo, wi);
      ASSERT_TRUE(relativelyClose(ggxD(m, alpha), d, kRoundingTolerance)) << k;
      ASSERT_TRUE(relativelyClose(ggxSmithG1(wo, alpha), g1, kRoundingTolerance)) << k;
      ASSERT_TRUE(relativelyClose(fBsdf.x, tint.x * f, kRoundingTolerance)) << k;
      ASSERT_TRUE(relativelyClose(fBsdf.z, tint.z * f, kRoundingTolerance)) << k;
      ASSERT_TRUE(relativelyClose(bsdf.pdf(wo, wi), g1 * d / (4 * wo.z), kRoundingTolerance)) << k;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Smooth dielectric

TEST(Fresnel, NormalIncidenceIsTheSquaredAmplitudeRatio) {
  for (float eta : {1.33f, 1.5f, 2.4f, 1 / 1.5f, 1 / 2.4f}) {
    const double expected = std::pow((eta - 1.0) / (eta + 1.0), 2);
    EXPECT_TRUE(relativelyClose(fresnelDielectric(1.0f, eta), expected, 1e-6)) << eta;
  }
}

TEST(Fresnel, IsOneBeyondTheCriticalAngleAndAtGrazing) {
  const float eta = 1 / 1.5f;
  const double criticalDeg = std::asin(eta) * 180 / M_PI;
  for (double thetaDeg = criticalDeg + 0.01; thetaDeg < 90; thetaDeg += 0.5)
    EXPECT_EQ(fresnelDielectric(float(std::cos(thetaDeg * M_PI / 180)), eta), 1.0f) << thetaDeg;
  EXPECT_LT(fresnelDielectric(float(std::cos((criticalDeg - 0.5) * M_PI / 180)), eta), 1.0f);
  EXPECT_NEAR(fresnelDielectric(0.0f, 1.5f), 1.0f, 1e-6f);
}

TEST(Fresnel, MatchesTheSineAndTangentForms) {
  // Rs = sin²(θi − θt) / sin²(θi + θt), Rp = tan²(θi − θt) / tan²(θi + θt) (Born & Wolf, §1.5),
  // in double; and reciprocity: light crossing either way at conjugate angles reflects equally.
  // Beyond 80° the reverse crossing nears its critical angle, where F's slope in cos θ is
  // unbounded and the float rounding of cos θt alone moves F by more than 1e-5.
  for (float eta : {1.5f, 1 / 1.5f, 2.4f}) {
    for (double thetaDeg = 1; thetaDeg < 90; thetaDeg += 1) {
      const double ti = thetaDeg * M_PI / 180, sinT = std::sin(ti) / eta;
      if (sinT >= 1) continue;
      const double tt = std::asin(sinT);
      const double rs = std::pow(std::sin(ti - tt) / std::sin(ti + tt), 2);
      const double rp = std::pow(std::tan(ti - tt) / std::tan(ti + tt), 2);
      const float f = fresnelDielectric(float(std::cos(ti)), eta);
      EXPECT_NEAR(f, 0.5 * (rs + rp), 1e-5) << eta << " at " << thetaDeg;
      if (thetaDeg <= 80) {
        EXPECT_NEAR(fresnelDielectric(float(std::cos(tt)), 1 / eta), f, 1e-5)
            << eta << " at " << thetaDeg;
      }
    }
  }
}

TEST(Bsdf, DielectricChoosesReflectionWithFresnelProbability) {
  const Material material = dielectric(1.5f);
  // Inside, the critical angle is asin(1/1.5) ≈ 41.8°: stay below it (beyond, see the next test).
  const std::array<double, 4> outside{0, 30, 60, 85}, inside{0, 20, 35, 41};
  const double z = test::zThreshold(kAlpha, int(outside.size() + inside.size()));
  constexpr int n = 200'000;
  for (bool entering : {true, false})
    for (double thetaDeg : entering ? outside : inside) {
      const Bsdf bsdf(material, entering);
      const Vec3 wo = direction(thetaDeg);
      const double f = fresnelDielectric(wo.z, entering ? 1.5f : 1 / 1.5f);
      int reflected = 0;
      for (int k = 0; k < n; ++k) {
        RandomStream sampler(17, 0, k);
        const std::optional<BsdfSample> s = bsdf.sample(wo, sampler.get2D(), sampler.get1D());
        ASSERT_TRUE(s);
        reflected += s->wi.z > 0;
      }
      const double sigma = std::sqrt(f * (1 - f) / n);
      EXPECT_NEAR(reflected / double(n), f, z * sigma)
          << (entering ? "entering" : "leaving") << " at " << thetaDeg << "°, F = " << f;
    }
}

TEST(Bsdf, DielectricDirectionsObeyReflectionAndSnell) {
  const float ior = 1.5f;
  const Material material = dielectric(ior);
  for (bool entering : {true, false}) {
    const Bsdf bsdf(material, entering);
    const float eta = entering ? ior : 1 / ior;
    int refracted = 0;
    for (int k = 0; k < 20'000; ++k) {
      RandomStream sampler(19, entering, k);
      const Point2 u = sampler.get2D();
      const Vec3 wo = direction(89.9 * u.x, 2 * M_PI * u.y);
      const std::optional<BsdfSample> s = bsdf.sample(wo, sampler.get2D(), sampler.get1D());
      ASSERT_TRUE(s);
      ASSERT_TRUE(s->specular);
      ASSERT_EQ(s->pdf, 0.0f);
      ASSERT_TRUE(isBlack(bsdf.eval(wo, s->wi)));
      ASSERT_EQ(bsdf.pdf(wo, s->wi), 0.0f);
      const Vec3 wi = s->wi;
      if (wi.z > 0) {
        ASSERT_EQ(wi, Vec3(-wo.x, -wo.y, wo.z)) << k;
        ASSERT_EQ(s->weight, Color(1.0f)) << k;
        continue;
      }
      ++refracted;
      const double sinI = std::hypot(wo.x, wo.y), sinT = std::hypot(wi.x, wi.y);
      ASSERT_NEAR(length(wi), 1.0f, 1e-6f) << k;
      ASSERT_NEAR(eta * sinT, sinI, 2e-6) << k;  // Snell
      // In the plane of incidence, on the far side of the normal.
      ASSERT_NEAR(wi.x * wo.y - wi.y * wo.x, 0.0f, 1e-6f) << k;
      ASSERT_LE(wi.x * wo.x + wi.y * wo.y, 0.0f) << k;
      ASSERT_FLOAT_EQ(s->weight.x, 1 / (eta * eta)) << k;
      ASSERT_EQ(s->weight.x, s->weight.z) << k;
    }
    EXPECT_GT(refracted, 1000);
  }
}

TEST(Bsdf, DielectricTotalInternalReflectionAlwaysReflects) {
  const Material material = dielectric(1.5f);
  const Bsdf bsdf(material, false);
  const double criticalDeg = std::asin(1 / 1.5) * 180 / M_PI;
  const float lastBelowOne = std::nextafter(1.0f, 0.0f);
  for (double thetaDeg = criticalDeg + 0.01; thetaDeg < 90; thetaDeg += 0.25) {
    const Vec3 wo = direction(thetaDeg);
    for (float uLobe : {0.0f, 0.5f, 0.999f, lastBelowOne}) {
      const std::optional<BsdfSample> s = bsdf.sample(wo, {0.5f, 0.5f}, uLobe);
      ASSERT_TRUE(s);
      EXPECT_EQ(s->wi, Vec3(-wo.x, -wo.y, wo.z)) << thetaDeg;
      EXPECT_EQ(s->weight, Color(1.0f)) << thetaDeg;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// White furnace: reflectance/albedo 1

TEST(Bsdf, MirrorFurnaceIsExactlyOne) {
  const Material material = mirror(Color(1.0f));
  const Bsdf bsdf(material, true);
  for (float thetaDeg : {0.0f, 30.0f, 60.0f, 85.0f, 89.9f}) {
    const Vec3 wo = direction(thetaDeg);
    const std::optional<BsdfSample> s = bsdf.sample(wo, {0.3f, 0.7f}, 0.2f);
    ASSERT_TRUE(s);
    EXPECT_EQ(s->weight, Color(1.0f));
    EXPECT_EQ(s->wi, Vec3(-wo.x, -wo.y, wo.z));
    EXPECT_TRUE(s->specular);
    EXPECT_EQ(s->pdf, 0.0f);
    EXPECT_TRUE(isBlack(bsdf.eval(wo, s->wi)));
  }
}

// ρ(wo) = ∫ f |cos θi| dω twice: E[sample weight], and E[f cos θi / p] with wi uniform on the
// hemisphere, which does not use sample() or pdf() at all.
struct Albedo {
  MeanEstimate bySampling, byUniform;
};

Albedo estimateAlbedo(const Bsdf& bsdf, const Vec3& wo, int n) {
  Albedo a;
  for (int k = 0; k < n; ++k) {
    RandomStream sampler(23, 0, k);
    const std::optional<BsdfSample> s = bsdf.sample(wo, sampler.get2D(), 0.5f);
    a.bySampling.add(s ? s->weight.x : 0.0);
    const Point2 u = sampler.get2D();
    const double z = u.x, r = std::sqrt(1 - z * z), phi = 2 * M_PI * u.y;
    const Vec3 wi(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
    a.byUniform.add(bsdf.eval(wo, wi).x * wi.z * 2 * M_PI);
  }
  return a;
}

TEST(Bsdf, DiffuseFurnaceIsOne) {
  const Material material = diffuse(Color(1.0f));
  const Bsdf bsdf(material, true);
  const double z = test::zThreshold(kAlpha, 2 * int(kThetaDeg.size()));
  for (float thetaDeg : kThetaDeg) {
    const Albedo a = estimateAlbedo(bsdf, direction(thetaDeg), 200'000);
    // Each weight is albedo/π · cos / (cos/π) = 1 exactly, barring a rare failed sample.
    EXPECT_NEAR(a.bySampling.mean, 1.0, z * a.bySampling.standardError() + 1e-9) << thetaDeg;
    EXPECT_NEAR(a.byUniform.mean, 1.0, z * a.byUniform.standardError()) << thetaDeg;
    EXPECT_GT(a.byUniform.standardError(), 0.0);
  }
}

class GlossyFurnace : public testing::TestWithParam<GridCase> {};

TEST_P(GlossyFurnace, AlbedoIsAtMostOne) {
  const auto [roughness, thetaDeg] = GetParam();
  const Material material = glossy(roughness);
  const Bsdf bsdf(material, true);
  const Albedo a = estimateAlbedo(bsdf, direction(thetaDeg), 200'000);
  const int cases = int(kRoughness.size() * kThetaDeg.size());
  const double z = test::zThreshold(kAlpha, 2 * cases);
  RecordProperty("albedo", std::to_string(a.bySampling.mean));
  // Single-scattering microfacets lose the energy of multiple bounces: ρ ≤ 1.
  EXPECT_LE(a.bySampling.mean, 1.0 + z * a.bySampling.standardError());
  // The uniform estimator's variance explodes for narrow lobes (a few huge terms) and its
  // standard error is then unreliable; compare the two estimators where the lobe is wide.
  if (roughness >= 0.2f) {
    const double se = std::hypot(a.bySampling.standardError(), a.byUniform.standardError());
    EXPECT_NEAR(a.bySampling.mean, a.byUniform.mean, z * se);
  }
}

INSTANTIATE_TEST_SUITE_P(Bsdf, GlossyFurnace,
                         testing::Combine(testing::ValuesIn(kRoughness),
                                          testing::ValuesIn(kThetaDeg)),
                         gridCaseName);

TEST(Bsdf, GlossyAlbedoAtUnitRoughnessAndNormalIncidenceIsOneMinusLn2) {
  // An absolute check of eval and weight: at α = 1, D = 1/π for every m, and at wo = n, Λo = 0 and
  // Λi = (1/μ − 1)/2, so G2 = 2μ/(1 + μ) (height-correlated and separable alike) and
  // ρ = ∫ D G2 / (4μ) μ dω = ½ ∫₀¹ 2μ/(1 + μ) dμ = 1 − ln 2.
  const Material material = glossy(1.0f);
  const Bsdf bsdf(material, true);
  const Albedo a = estimateAlbedo(bsdf, direction(0), 200'000);
  const double expected = 1 - std::log(2.0), z = test::zThreshold(kAlpha, 2);
  EXPECT_NEAR(a.bySampling.mean, expected, z * a.bySampling.standardError());
  EXPECT_NEAR(a.byUniform.mean, expected, z * a.byUniform.standardError());
}

TEST(Bsdf, DielectricFurnaceConservesEnergy) {
  // Reflected plus refracted flux is all of it: without the 1/eta² radiance compression every
  // weight is exactly 1. With it, E[weight] = F + (1 − F) / eta².
  const float ior = 1.5f;
  const Material material = dielectric(ior);
  const std::array<double, 3> outside{0, 45, 85}, inside{0, 30, 60};
  const double z = test::zThreshold(kAlpha, int(outside.size() + inside.size()));
  for (bool entering : {true, false})
    for (double thetaDeg : entering ? outside : inside) {
      const Bsdf bsdf(material, entering);
      const float eta = entering ? ior : 1 / ior;
      const Vec3 wo = direction(thetaDeg);
      MeanEstimate flux, radiance;
      for (int k = 0; k < 200'000; ++k) {
        RandomStream sampler(29, 0, k);
        const std::optional<BsdfSample> s = bsdf.sample(wo, sampler.get2D(), sampler.get1D());
        ASSERT_TRUE(s);
        radiance.add(s->weight.x);
        flux.add(s->wi.z < 0 ? s->weight.x * eta * eta : s->weight.x);
      }
      EXPECT_NEAR(flux.mean, 1.0, 1e-6) << thetaDeg;
      const double f = fresnelDielectric(wo.z, eta);
      EXPECT_NEAR(radiance.mean, f + (1 - f) / (eta * eta), z * radiance.standardError() + 1e-9)
          << (entering ? "entering" : "leaving") << " at " << thetaDeg;
    }
}

}  // namespace
}  // namespace strata
