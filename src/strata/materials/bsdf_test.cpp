// Every check here compares against a number derived from a stated false-alarm rate or from float
// rounding, so a wrong BSDF fails: χ² of sample() against pdf() (and of the visible-normal sampler
// against D_wo), sample weights against eval·cos/pdf, dielectric lobe frequencies against Fresnel,
// the laws of reflection and refraction, and white-furnace energy balances (for glTF's
// metallic-roughness kind also the bound ρ ≤ 1, which glTF's own fresnel_mix breaks).
#include "strata/materials/bsdf.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "strata/core/random.h"
#include "strata/sampling/warps.h"
#include "tests/support/chi2.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

using test::Chi2Options;
using test::chi2TestDirections;

constexpr double kAlpha = 0.01;
constexpr std::array<float, 4> kRoughness{0.05f, 0.2f, 0.5f, 1.0f};
constexpr std::array<float, 4> kThetaDeg{0.0f, 30.0f, 60.0f, 85.0f};

// glTF metallic-roughness parameter sets: each lobe alone, both mixed, narrow and wide lobes.
struct MetallicRoughnessCase {
  const char* name;
  Color baseColor;
  float metallic, roughness;
};
const std::array<MetallicRoughnessCase, 4> kMetallicRoughness{{
    {"rough_dielectric", {0.8f, 0.3f, 0.2f}, 0.0f, 0.7f},
    {"glossy_dielectric", {0.2f, 0.4f, 0.8f}, 0.0f, 0.3f},
    {"smooth_metal", {0.95f, 0.64f, 0.54f}, 1.0f, 0.2f},
    {"half_metal", {0.5f, 0.7f, 0.9f}, 0.5f, 0.5f},
}};

// Rough dielectric cases: narrow and wide lobes, glass, water and diamond, from outside and from
// inside (where, past the critical angle of the macrosurface, only some microfacets refract).
struct RoughDielectricCase {
  const char* name;
  float alpha, ior, thetaDeg;
  bool entering;
};
const std::array<RoughDielectricCase, 8> kRoughDielectric{{
    {"narrow_glass_30", 0.05f, 1.5f, 30, true},
    {"glass_60", 0.3f, 1.5f, 60, true},
    {"wide_glass_0", 0.7f, 1.5f, 0, true},
    {"diamond_grazing", 1.0f, 2.4f, 85, true},
    {"inside_glass_20", 0.1f, 1.5f, 20, false},
    {"inside_glass_past_critical_50", 0.3f, 1.5f, 50, false},
    {"inside_water_80", 0.5f, 1.33f, 80, false},
    {"inside_near_1_10", 0.2f, 1.05f, 10, false},
}};

// Šidák over the χ² cases of this file that must pass (diffuse, then the glossy BSDF and the
// visible-normal sampler on the roughness × angle grid, then metallic-roughness on its cases ×
// angles, then the rough dielectric's cases), so together they raise a false alarm 1 % of the
// time. The rejection tests must fail at the same per-case level.
constexpr int kChi2Cases = 1 + 2 * int(kRoughness.size() * kThetaDeg.size()) +
                           int(kMetallicRoughness.size() * kThetaDeg.size()) +
                           int(kRoughDielectric.size()) + 1;  // + the specular-extension case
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

Material metallicRoughness(Color baseColor, float metallic, float roughness) {
  Material m;
  m.kind = MetallicRoughnessMaterial{baseColor, metallic, roughness};
  return m;
}

Material metallicRoughness(const MetallicRoughnessCase& c) {
  return metallicRoughness(c.baseColor, c.metallic, c.roughness);
}

std::string describe(const Material& material) {
  std::string d(material.kindName());
  if (const auto* g = material.as<GlossyMaterial>())
    d += ", roughness " + std::to_string(g->roughness);
  if (const auto* mr = material.as<MetallicRoughnessMaterial>())
    d += ", metallic " + std::to_string(mr->metallic) + ", roughness " +
         std::to_string(mr->roughness);
  return d;
}

std::optional<Vec3> sampledDirection(const Bsdf& bsdf, const Vec3& wo, Point2 u) {
  const std::optional<BsdfSample> s = bsdf.sample(wo, u, 0.5f);
  if (!s) return std::nullopt;
  return s->wi;
}

// For kinds with several lobes: the χ² helper hands out two uniform numbers per sample, and the
// lobe takes a third from a stream of its own (the helper calls `sample` sequentially).
std::function<std::optional<Vec3>(Point2)> sampledDirectionWithLobe(const Bsdf& bsdf,
                                                                    const Vec3& wo) {
  return [&bsdf, wo, lobes = RandomStream(31, 0, 0)](Point2 u) mutable -> std::optional<Vec3> {
    const std::optional<BsdfSample> s = bsdf.sample(wo, u, lobes.get1D());
    if (!s) return std::nullopt;
    return s->wi;
  };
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
  // Variables, not a structured binding: the lambdas capture alpha (clang 14 cannot capture one).
  const float alpha = std::get<0>(GetParam());
  const float thetaDeg = std::get<1>(GetParam());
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

using MetallicRoughnessGridCase = std::tuple<MetallicRoughnessCase, float>;  // θo in degrees

std::string metallicRoughnessCaseName(
    const testing::TestParamInfo<MetallicRoughnessGridCase>& info) {
  return std::string(std::get<0>(info.param).name) + "_theta" +
         std::to_string(int(std::get<1>(info.param)));
}

class MetallicRoughnessChi2 : public testing::TestWithParam<MetallicRoughnessGridCase> {};

// Both lobes at once: the lobe choice, the visible-normal and the cosine sampler against the
// mixture pdf p_s pdf_ggx + (1 − p_s) cos θi / π.
TEST_P(MetallicRoughnessChi2, SampleMatchesPdf) {
  const auto [parameters, thetaDeg] = GetParam();
  const Material material = metallicRoughness(parameters);
  const Bsdf bsdf(material, true);
  const Vec3 wo = direction(thetaDeg);
  const auto r = chi2WithNormalOnEquator(sampledDirectionWithLobe(bsdf, wo),
                                         [&](const Vec3& wi) { return bsdf.pdf(wo, wi); });
  RecordProperty("chi2", r.describe());
  RecordProperty("specular_probability",
                 std::to_string(material.as<MetallicRoughnessMaterial>()->specularProbability(wo)));
  EXPECT_TRUE(r.passes(kCaseAlpha)) << r.describe();
  EXPECT_LE(r.pdfIntegral, 1.0 + 1e-3) << r.describe();
}

INSTANTIATE_TEST_SUITE_P(Bsdf, MetallicRoughnessChi2,
                         testing::Combine(testing::ValuesIn(kMetallicRoughness),
                                          testing::ValuesIn(kThetaDeg)),
                         metallicRoughnessCaseName);

// The mistakes a one-sample mixture typically makes, on the rough dielectric (p_s at its floor
// 0.1, far from ½) and the half metal: the χ² must reject them at the level the cases above pass.
TEST(Bsdf, Chi2RejectsAMetallicRoughnessPdfThatForgetsTheLobeProbability) {
  // ½ pdf_ggx + ½ pdf_cos: normalised, but not the density the lobe choice makes.
  const MetallicRoughnessMaterial kind{{0.8f, 0.3f, 0.2f}, 0.0f, 0.7f};
  Material material;
  material.kind = kind;
  const Bsdf bsdf(material, true);
  const Vec3 wo = direction(30);
  const auto r = chi2WithNormalOnEquator(sampledDirectionWithLobe(bsdf, wo), [&](const Vec3& wi) {
    return 0.5 * kind.specularLobe().pdf(wo, wi, true) + 0.5 * pdfCosineHemisphere(wi);
  });
  RecordProperty("chi2", r.describe());
  EXPECT_FALSE(r.passes(kCaseAlpha)) << r.describe();
}

TEST(Bsdf, Chi2RejectsAMetallicRoughnessPdfOfOneLobeAlone) {
  // The chosen lobe's own pdf, as a MIS weight computed from the specular sample alone would use.
  const MetallicRoughnessMaterial kind{{0.5f, 0.7f, 0.9f}, 0.5f, 0.5f};
  Material material;
  material.kind = kind;
  const Bsdf bsdf(material, true);
  const Vec3 wo = direction(30);
  const auto r = chi2WithNormalOnEquator(sampledDirectionWithLobe(bsdf, wo), [&](const Vec3& wi) {
    return double(kind.specularLobe().pdf(wo, wi, true));
  });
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
  for (const MetallicRoughnessCase& c : kMetallicRoughness)
    materials.push_back(metallicRoughness(c));
  materials.push_back(metallicRoughness(tint, 0.0f, 0.0f));  // α at its floor: a mirror-like lobe
  std::vector<float> angles(kThetaDeg.begin(), kThetaDeg.end());
  angles.push_back(89.9f);
  constexpr int n = 20'000;
  for (const Material& material : materials) {
    const Bsdf bsdf(material, true);
    for (float thetaDeg : angles) {
      SCOPED_TRACE(describe(material) + ", theta " + std::to_string(thetaDeg));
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

TEST(Bsdf, MetallicRoughnessStaysFiniteAndBoundedAtGrazingAnglesAndZeroRoughness) {
  const Color tint(0.9f, 0.5f, 0.2f);
  for (float metallic : {0.0f, 0.5f, 1.0f})
    for (float roughness : {0.0f, 0.05f, 0.5f, 1.0f}) {
      const MetallicRoughnessMaterial kind{tint, metallic, roughness};
      Material material;
      material.kind = kind;
      const Bsdf bsdf(material, true);
      for (float cosTheta : {1.0f, 1e-2f, 1e-4f, 1e-6f}) {
        SCOPED_TRACE(describe(material) + ", cos " + std::to_string(cosTheta));
        const float sinTheta = std::sqrt(1 - cosTheta * cosTheta);
        const Vec3 wo(sinTheta * 0.6f, sinTheta * 0.8f, cosTheta);
        // weight = f cos / (p_s pdf_ggx + (1 − p_s) pdf_cos) ≤ F G2/G1 / p_s + T_o T_i c / (1 −
        // p_s) (each part of f over its own part of the pdf), with F, G2/G1, the transmittances T
        // and the diffuse colour c all ≤ 1.
        const float ps = kind.specularProbability(wo);
        const float bound =
            (1 / ps + (isBlack(kind.diffuseColor()) ? 0 : 1 / (1 - ps))) * (1 + kRoundingTolerance);
        int bad = 0;
        for (int k = 0; k < 10'000; ++k) {
          RandomStream sampler(11, 0, k);
          const std::optional<BsdfSample> s = bsdf.sample(wo, sampler.get2D(), sampler.get1D());
          if (!s) continue;
          const Color f = bsdf.eval(wo, s->wi);
          bad += !(isFinite(s->weight) && isFinite(f) && std::isfinite(s->pdf) && s->pdf > 0 &&
                   s->weight.x >= 0 && s->weight.z >= 0 && maxComponent(s->weight) <= bound);
        }
        EXPECT_EQ(bad, 0);
      }
      EXPECT_FALSE(bsdf.sample({1, 0, 0}, {0.3f, 0.6f}, 0.5f)) << "wo on the horizon";
    }
}

TEST(Bsdf, NonDeltaLobesVanishOffTheReflectionSide) {
  const Vec3 up = direction(30), down = direction(120);
  for (const Material& material :
       {diffuse(Color(0.5f)), glossy(0.3f), metallicRoughness(Color(0.5f), 0.5f, 0.5f)}) {
    const Bsdf bsdf(material, true);
    for (const auto& [wo, wi] : {std::pair{up, down}, std::pair{down, up}, std::pair{down, down}}) {
      EXPECT_TRUE(isBlack(bsdf.eval(wo, wi)));
      EXPECT_EQ(bsdf.pdf(wo, wi), 0.0f);
    }
    EXPECT_FALSE(bsdf.sample(down, {0.3f, 0.6f}, 0.5f));
    EXPECT_GT(bsdf.pdf(up, direction(40, 1.0 + M_PI)), 0.0f);
  }
}

// Kinds that declare kReflectsOnly (scattering.h) let the light BVH cull every light behind the
// shading point's plane, so their eval must be 0 for every wi below the surface, from any wo —
// checked on 4,000 random pairs. The check can fail: a rough dielectric, which transmits (and
// declares nothing), has eval > 0 below; a mirror and a dielectric declare nothing either.
TEST(Bsdf, KindsThatReflectOnlyVanishForEveryDirectionBelowTheSurface) {
  Material roughGlass;
  roughGlass.kind = RoughDielectricMaterial{0.3f, 1.5f, Color(1.0f)};
  auto nonzeroBelow = [](const Bsdf& bsdf) {
    int nonzero = 0;
    RandomStream r(11, 0, 0);
    for (int k = 0; k < 4000; ++k) {
      Vec3 wo = sampleUniformSphere(r.get2D()), wi = sampleUniformSphere(r.get2D());
      if (wi.z > 0) wi.z = -wi.z;
      nonzero += !isBlack(bsdf.eval(wo, wi));
    }
    return nonzero;
  };
  for (const Material& material :
       {diffuse(Color(0.5f)), glossy(0.3f), glossy(1e-4f),
        metallicRoughness(Color(0.5f), 0.5f, 0.5f), metallicRoughness(Color(0.9f), 1.0f, 0.05f)})
    for (bool entering : {true, false}) {
      const Bsdf bsdf(material, entering);
      EXPECT_TRUE(bsdf.reflectsOnly()) << material.kindName();
      EXPECT_EQ(nonzeroBelow(bsdf), 0) << material.kindName();
    }
  for (bool entering : {true, false}) {
    EXPECT_FALSE(Bsdf(roughGlass, entering).reflectsOnly());
    EXPECT_GT(nonzeroBelow(Bsdf(roughGlass, entering)), 100) << "the check must see transmission";
  }
  EXPECT_FALSE(Bsdf(mirror(Color(1.0f)), true).reflectsOnly());
  EXPECT_FALSE(Bsdf(dielectric(1.5f), true).reflectsOnly());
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

// The lobe is picked by a fifth random number, after the four the directions use.
Albedo estimateAlbedo(const Bsdf& bsdf, const Vec3& wo, int n) {
  Albedo a;
  for (int k = 0; k < n; ++k) {
    RandomStream sampler(23, 0, k);
    const Point2 uSample = sampler.get2D(), u = sampler.get2D();
    const std::optional<BsdfSample> s = bsdf.sample(wo, uSample, sampler.get1D());
    a.bySampling.add(s ? s->weight.x : 0.0);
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

// The furnace bound at θo, one of `cases` parameter sets (Šidák over them): single-scattering
// microfacets lose the energy of multiple bounces, so ρ ≤ 1. The uniform estimator's variance
// explodes for narrow lobes (a few huge terms) and its standard error is then unreliable; where
// the lobes are wide it is compared with the sampled one — and as it uses neither sample() nor
// pdf(), agreement says the sampled weights are unbiased.
void expectAlbedoAtMostOne(const Material& material, float thetaDeg, int cases, bool wideLobes) {
  const Bsdf bsdf(material, true);
  const Albedo a = estimateAlbedo(bsdf, direction(thetaDeg), 200'000);
  const double z = test::zThreshold(kAlpha, 2 * cases);
  testing::Test::RecordProperty("albedo", std::to_string(a.bySampling.mean));
  EXPECT_LE(a.bySampling.mean, 1.0 + z * a.bySampling.standardError());
  if (wideLobes) {
    const double se = std::hypot(a.bySampling.standardError(), a.byUniform.standardError());
    EXPECT_NEAR(a.bySampling.mean, a.byUniform.mean, z * se);
  }
}

TEST_P(GlossyFurnace, AlbedoIsAtMostOne) {
  const auto [roughness, thetaDeg] = GetParam();
  expectAlbedoAtMostOne(glossy(roughness), thetaDeg, int(kRoughness.size() * kThetaDeg.size()),
                        roughness >= 0.2f);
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

// glTF metallic-roughness with a white base, so every channel is the worst case: the albedo is
// linear in the base colour (metallic_roughness.h).
constexpr std::array<float, 3> kFurnaceMetallic{0.0f, 0.5f, 1.0f};
constexpr std::array<float, 5> kFurnaceRoughness{0.01f, 0.05f, 0.2f, 0.5f, 1.0f};
constexpr std::array<float, 5> kFurnaceThetaDeg{0.0f, 30.0f, 60.0f, 85.0f, 89.5f};
using MetallicRoughnessFurnaceCase = std::tuple<float, float, float>;  // metallic, roughness, θo

std::string metallicRoughnessFurnaceName(
    const testing::TestParamInfo<MetallicRoughnessFurnaceCase>& info) {
  const auto [metallic, roughness, thetaDeg] = info.param;
  std::string name = "metallic" + std::to_string(metallic).substr(0, 3) + "_roughness" +
                     std::to_string(roughness).substr(0, 4) + "_theta" +
                     std::to_string(thetaDeg).substr(0, 4);
  std::replace(name.begin(), name.end(), '.', '_');
  return name;
}

class MetallicRoughnessFurnace : public testing::TestWithParam<MetallicRoughnessFurnaceCase> {};

TEST_P(MetallicRoughnessFurnace, AlbedoIsAtMostOne) {
  const auto [metallic, roughness, thetaDeg] = GetParam();
  // Both lobes are wide where α = roughness² ≥ 0.25.
  expectAlbedoAtMostOne(
      metallicRoughness(Color(1.0f), metallic, roughness), thetaDeg,
      int(kFurnaceMetallic.size() * kFurnaceRoughness.size() * kFurnaceThetaDeg.size()),
      roughness >= 0.5f);
}

INSTANTIATE_TEST_SUITE_P(Bsdf, MetallicRoughnessFurnace,
                         testing::Combine(testing::ValuesIn(kFurnaceMetallic),
                                          testing::ValuesIn(kFurnaceRoughness),
                                          testing::ValuesIn(kFurnaceThetaDeg)),
                         metallicRoughnessFurnaceName);

TEST(Bsdf, MetallicRoughnessWhiteMetalFurnaceIsOneAsAlphaGoesToZero) {
  // F = 1 and no diffuse lobe: ρ = E[G2/G1], whose Smith loss at α = roughness² = 1e-4 is below
  // Λ ≈ α² tan²θ / 4 = 3e-7 at 85°: the mean must be 1 to its standard error plus the rounding of
  // the weight. (With α = roughness, the loss at 85° would be 3e-3.)
  const Material material = metallicRoughness(Color(1.0f), 1.0f, 0.01f);
  const Bsdf bsdf(material, true);
  const double z = test::zThreshold(kAlpha, int(kThetaDeg.size()));
  for (float thetaDeg : kThetaDeg) {
    const Albedo a = estimateAlbedo(bsdf, direction(thetaDeg), 200'000);
    EXPECT_NEAR(a.bySampling.mean, 1.0, z * a.bySampling.standardError() + kRoundingTolerance)
        << thetaDeg;
  }
}

TEST(Bsdf, MetallicRoughnessWhiteDielectricAlbedoAsAlphaGoesToZeroIsInClosedForm) {
  // At α → 0 the specular lobe is a mirror reflecting F(cos θo), and the diffuse albedo is
  // (1 − F(cos θo)) (1 − F̄) with F̄ = 2∫ F(μ) μ dμ = F0 + (1 − F0)/21 (F0 = 0.04, Schlick): the
  // constants of the model, checked absolutely.
  const Material material = metallicRoughness(Color(1.0f), 0.0f, 0.01f);
  const Bsdf bsdf(material, true);
  const std::array<double, 3> angles{0, 60, 85};
  const double z = test::zThreshold(kAlpha, int(angles.size()));
  const double f0 = 0.04, fBar = f0 + (1 - f0) / 21;
  for (double thetaDeg : angles) {
    const double cosTheta = std::cos(thetaDeg * M_PI / 180);
    const double f = f0 + (1 - f0) * std::pow(1 - cosTheta, 5);
    const Albedo a = estimateAlbedo(bsdf, direction(thetaDeg), 200'000);
    EXPECT_NEAR(a.bySampling.mean, f + (1 - f) * (1 - fBar), z * a.bySampling.standardError())
        << thetaDeg;
  }
}

TEST(Bsdf, MetallicRoughnessFurnaceRejectsGltfFresnelMix) {
  // glTF's fresnel_mix weighs the diffuse by 1 − F(wo·h) per direction pair (Appendix B). At
  // grazing wo its albedo exceeds 1 (metallic_roughness.h), and the furnace bound above must say
  // so: E[f_gltf cos θi / pdf] with this kind's own sampler, whose pdf covers every direction.
  const MetallicRoughnessMaterial kind{Color(1.0f), 0.0f, 0.05f};
  Material material;
  material.kind = kind;
  const Bsdf bsdf(material, true);
  const Vec3 wo = direction(85);
  MeanEstimate gltf;
  for (int k = 0; k < 200'000; ++k) {
    RandomStream sampler(37, 0, k);
    const std::optional<BsdfSample> s = bsdf.sample(wo, sampler.get2D(), sampler.get1D());
    if (!s) {
      gltf.add(0);
      continue;
    }
    const Color fresnel = schlickFresnel(kind.specularF0(), dot(wo, normalize(wo + s->wi)));
    const Color f = fresnel * kind.specularLobe().eval(wo, s->wi, true) +
                    (Color(1.0f) - fresnel) * kind.diffuseColor() * kInvPi;
    gltf.add(f.x * s->wi.z / s->pdf);
  }
  const int cases =
      int(kFurnaceMetallic.size() * kFurnaceRoughness.size() * kFurnaceThetaDeg.size());
  const double z = test::zThreshold(kAlpha, 2 * cases);
  RecordProperty("albedo", std::to_string(gltf.mean));
  EXPECT_GT(gltf.mean, 1.0 + z * gltf.standardError());
}

TEST(Bsdf, MetallicRoughnessWhiteMetalIsTheGlossyLobeWithAlphaRoughnessSquared) {
  // F0 = base = 1 makes Schlick exactly 1, and metallic 1 leaves no diffuse lobe to choose.
  for (float roughness : {0.0f, 0.1f, 0.5f, 1.0f}) {
    const MetallicRoughnessMaterial kind{Color(1.0f), 1.0f, roughness};
    const GlossyMaterial lobe{Color(1.0f), std::max(roughness * roughness, kMinGgxAlpha)};
    for (int k = 0; k < 1000; ++k) {
      RandomStream sampler(41, 0, k);
      const Point2 u = sampler.get2D(), v = sampler.get2D();
      const Vec3 wo = direction(89.5 * u.x, 2 * M_PI * u.y),
                 wi = direction(89.5 * v.x, 2 * M_PI * v.y);
      ASSERT_EQ(kind.specularProbability(wo), 1.0f) << k;
      ASSERT_EQ(kind.eval(wo, wi, true), lobe.eval(wo, wi, true)) << k;
      ASSERT_EQ(kind.pdf(wo, wi, true), lobe.pdf(wo, wi, true)) << k;
    }
  }
}

TEST(Bsdf, MetallicRoughnessReadsGltfFieldsAndRanges) {
  // glTF's factors: base colour, metallic and perceptual roughness, each in [0, 1].
  struct Recorder : ParameterReader {
    mutable std::vector<std::tuple<std::string, double, double>> calls;
    bool has(std::string_view) const override { return true; }
    Color color(std::string_view field, float min, float max) const override {
      calls.emplace_back(field, min, max);
      return {0.1f, 0.2f, 0.3f};
    }
    Vec3 vector(std::string_view field, double, double) const override {
      ADD_FAILURE() << "a material reads no vector, asked for " << field;
      return {};
    }
    float number(std::string_view field, double min, double max) const override {
      calls.emplace_back(field, min, max);
      return field == "metallic" ? 0.4f : 0.5f;
    }
    size_t choice(std::string_view field, std::initializer_list<std::string_view>) const override {
      ADD_FAILURE() << "a material reads no choice, asked for " << field;
      return 0;
    }
    NamedFile file(std::string_view field, std::string_view) const override {
      ADD_FAILURE() << "a material reads no file, asked for " << field;
      return {};
    }
    [[noreturn]] void fail(std::string_view field, const std::string& message) const override {
      throw std::runtime_error(std::string(field) + ": " + message);
    }
  } reader;
  const MetallicRoughnessMaterial kind = MetallicRoughnessMaterial::read(reader);
  EXPECT_EQ(kind.baseColor, Color(0.1f, 0.2f, 0.3f));
  EXPECT_EQ(kind.metallic, 0.4f);
  EXPECT_EQ(kind.roughness, 0.5f);
  using Call = std::tuple<std::string, double, double>;
  EXPECT_EQ(reader.calls,
            (std::vector<Call>{{"base_color", 0, 1}, {"metallic", 0, 1}, {"roughness", 0, 1}}));
  for (const auto& [field, min, max] : reader.calls)
    EXPECT_NE(std::find(kind.kFields.begin(), kind.kFields.end(), std::string_view(field)),
              kind.kFields.end())
        << field;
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

// ---------------------------------------------------------------------------------------------
// glTF's KHR_materials_specular: the metallic-roughness kind with another dielectric F0 and F90

// F0 = f0 · f90 (f0 ≤ 1, so min() leaves it), F90 = f90.
MetallicRoughnessMaterial withSpecular(Color base, float metallic, float roughness, Color f0,
                                       float f90) {
  MetallicRoughnessMaterial k{base, metallic, roughness};
  k.specularColor = f0;
  k.specular = f90;
  EXPECT_EQ(k.dielectricF0(), f0 * f90);
  return k;
}

TEST(Bsdf, MetallicRoughnessWithSpecularColourSampleMatchesPdf) {
  Material material;
  material.kind = withSpecular({0.7f, 0.5f, 0.3f}, 0.25f, 0.4f, {0.3f, 0.1f, 0.02f}, 0.5f);
  const Bsdf bsdf(material, true);
  const Vec3 wo = direction(45);
  const auto r = chi2WithNormalOnEquator(sampledDirectionWithLobe(bsdf, wo),
                                         [&](const Vec3& wi) { return bsdf.pdf(wo, wi); });
  RecordProperty("chi2", r.describe());
  EXPECT_TRUE(r.passes(kCaseAlpha)) << r.describe();
}

TEST(Bsdf, MetallicRoughnessWithSpecularExtremesStaysAtMostOne) {
  // The bound's argument (metallic_roughness.h) holds for any F0, F90 in [0, 1]: ρ is at most
  // 1 at the extremes — F0 = F90 = 1 (all specular), F0 = F90 = 0 (the Lambertian base alone,
  // exactly 1), and the strongest colour glTF allows, F0 = 1 with F90 = 1 in one channel only.
  struct Extreme {
    Color f0;
    float f90;
  };
  const std::array<Extreme, 3> extremes{{{Color(1.0f), 1}, {Color(0.0f), 0}, {{1, 0.04f, 0}, 1}}};
  const int cases = int(extremes.size() * 2 * 3);
  for (const Extreme& e : extremes)
    for (float roughness : {0.05f, 0.5f})
      for (float thetaDeg : {0.0f, 60.0f, 85.0f}) {
        Material material;
        material.kind = withSpecular(Color(1.0f), 0, roughness, e.f0, e.f90);
        expectAlbedoAtMostOne(material, thetaDeg, cases, roughness >= 0.5f);
      }
}

// ---------------------------------------------------------------------------------------------
// Rough dielectric (Walter et al. 2007): χ² over the whole sphere, a twin without the refraction
// Jacobian, reciprocity, the furnace

Material roughDielectric(const RoughDielectricCase& c) {
  Material m;
  m.kind = RoughDielectricMaterial{c.alpha, c.ior, Color(1.0f)};
  return m;
}

std::string roughDielectricCaseName(const testing::TestParamInfo<RoughDielectricCase>& info) {
  return info.param.name;
}

class RoughDielectricChi2 : public testing::TestWithParam<RoughDielectricCase> {};

TEST_P(RoughDielectricChi2, SampleMatchesPdf) {
  const RoughDielectricCase c = GetParam();
  const Material material = roughDielectric(c);
  const Bsdf bsdf(material, c.entering);
  const Vec3 wo = direction(c.thetaDeg);
  const auto r = chi2WithNormalOnEquator(sampledDirectionWithLobe(bsdf, wo),
                                         [&](const Vec3& wi) { return bsdf.pdf(wo, wi); });
  RecordProperty("chi2", r.describe());
  EXPECT_TRUE(r.passes(kCaseAlpha)) << r.describe();
  // Samples whose microfacet sends them to the wrong side fail; the pdf covers the rest.
  EXPECT_LE(r.pdfIntegral, 1.0 + 1e-3) << r.describe();
  EXPECT_GT(r.pdfIntegral, 0.5) << r.describe();
}

INSTANTIATE_TEST_SUITE_P(Bsdf, RoughDielectricChi2, testing::ValuesIn(kRoughDielectric),
                         roughDielectricCaseName);

TEST(Bsdf, Chi2RejectsARoughDielectricPdfWithoutTheRefractionJacobian) {
  // The wrong twin: the refracted direction's density taken as its microfacet's, (1 − F) D_wo(h),
  // without dω_h/dω_i = |wi·h| / (wi·h + wo·h/η)² (Walter eq. 17). Reflection is left exact.
  const RoughDielectricCase c{"twin", 0.3f, 1.5f, 30, true};
  const Material material = roughDielectric(c);
  const Bsdf bsdf(material, true);
  const Vec3 wo = direction(c.thetaDeg);
  const auto r = chi2WithNormalOnEquator(sampledDirectionWithLobe(bsdf, wo), [&](const Vec3& wi) {
    const double exact = bsdf.pdf(wo, wi);
    if (wi.z >= 0 || exact == 0) return exact;
    const Vec3 h = -normalize(c.ior * wi + wo);
    const double wih = dot(wi, h), woh = dot(wo, h), denominator = wih + woh / c.ior;
    return exact * denominator * denominator / std::fabs(wih);
  });
  EXPECT_FALSE(r.passes(kCaseAlpha)) << r.describe();
}

TEST(Bsdf, RoughDielectricIsReciprocal) {
  // Reflection: f(wo, wi) = f(wi, wo). Refraction in radiance units (f carries 1/η²): seen from
  // the other side, f(wi, wo) = η² f(wo, wi) (Veach 1997, eq. 5.14). The other side's frame is
  // this one with z flipped (a mirror image; the BSDF is isotropic).
  const auto flip = [](const Vec3& w) { return Vec3(w.x, w.y, -w.z); };
  RandomStream random(37, 0, 0);
  int refractions = 0, reflections = 0;
  for (const RoughDielectricCase& c : kRoughDielectric) {
    const RoughDielectricMaterial kind{c.alpha, c.ior, Color(1.0f)};
    for (int k = 0; k < 2000; ++k) {
      const Vec3 wo = direction(80 * random.get1D(), 2 * M_PI * random.get1D());
      const std::optional<BsdfSample> s =
          kind.sample(wo, random.get2D(), random.get1D(), c.entering);
      if (!s || std::fabs(s->wi.z) < 0.17f) continue;  // θi ≤ 80°, as wo, away from grazing
      const Color f = kind.eval(wo, s->wi, c.entering);
      if (s->wi.z > 0) {
        ++reflections;
        // Near the critical angle Fresnel's slope grows as 1/g, g² = 1 − n²(1 − (wo·h)²) (n: the
        // index of wo's side over the other's), so the rounding difference of wo·h and wi·h is
        // amplified by n²(wo·h)²/g (20× at 1 % of g² from total internal reflection).
        const float n = c.entering ? 1 / c.ior : c.ior;
        const float cosH = dot(wo, normalize(wo + s->wi));
        const float g2 = 1 - n * n * (1 - cosH * cosH);
        const float amplification =
            std::max(1.0f, n * n * cosH * cosH / std::sqrt(std::max(std::fabs(g2), 1e-12f)));
        EXPECT_TRUE(relativelyClose(kind.eval(s->wi, wo, c.entering).x, f.x,
                                    kRoundingTolerance * amplification))
            << c.name;
      } else {
        ++refractions;
        const float eta = c.entering ? c.ior : 1 / c.ior;
        // The half vector is the normalised sum η wi + wo: where η is near 1 the sum is short and
        // its rounding is amplified by (η + 1) / |η wi + wo| (20× at η = 1.05, θ = 10°).
        const float amplification = std::max(1.0f, (eta + 1) / length(eta * s->wi + wo));
        EXPECT_TRUE(relativelyClose(kind.eval(flip(s->wi), flip(wo), !c.entering).x,
                                    eta * eta * f.x, kRoundingTolerance * amplification))
            << c.name << " wo " << wo.z << " wi " << s->wi.z;
      }
    }
  }
  EXPECT_GT(reflections, 1000);
  EXPECT_GT(refractions, 1000);
}

// The furnace: all light reflected or refracted, counted as flux (a refracted weight × η² undoes
// the radiance compression), is at most 1 — single scattering loses what bounces between
// microfacets. Where the lobes are wide the sampled estimate is compared with one that draws wi
// uniformly over the sphere and uses neither sample() nor pdf(): agreement says the weights are
// unbiased. The measured loss is recorded (README, issue 21).
TEST(Bsdf, RoughDielectricFurnaceIsAtMostOne) {
  constexpr std::array<float, 4> alphas{0.01f, 0.1f, 0.5f, 1.0f};
  constexpr std::array<float, 3> thetas{0, 45, 80};
  const double z = test::zThreshold(kAlpha, int(2 * 2 * alphas.size() * thetas.size()));
  for (bool entering : {true, false})
    for (float alpha : alphas)
      for (float thetaDeg : thetas) {
        const float ior = 1.5f, eta = entering ? ior : 1 / ior;
        const RoughDielectricMaterial kind{alpha, ior, Color(1.0f)};
        const Vec3 wo = direction(thetaDeg);
        MeanEstimate sampled, uniform;
        for (int k = 0; k < 100'000; ++k) {
          RandomStream sampler(41, 0, k);
          const Point2 uSample = sampler.get2D();
          const std::optional<BsdfSample> s = kind.sample(wo, uSample, sampler.get1D(), entering);
          sampled.add(!s ? 0.0 : s->wi.z < 0 ? s->weight.x * eta * eta : s->weight.x);
          const Point2 u = sampler.get2D();
          const double cz = 1 - 2 * u.x, r = std::sqrt(std::max(0.0, 1 - cz * cz));
          const Vec3 wi(float(r * std::cos(2 * M_PI * u.y)), float(r * std::sin(2 * M_PI * u.y)),
                        float(cz));
          const double flux = wi.z < 0 ? eta * eta : 1;
          uniform.add(kind.eval(wo, wi, entering).x * std::fabs(wi.z) * 4 * M_PI * flux);
        }
        const std::string where = std::string(entering ? "outside" : "inside") + " α " +
                                  std::to_string(alpha) + " θ " + std::to_string(thetaDeg);
        RecordProperty("albedo " + where, std::to_string(sampled.mean));
        EXPECT_LE(sampled.mean, 1 + z * sampled.standardError()) << where;
        if (alpha >= 0.5f) {
          EXPECT_NEAR(sampled.mean, uniform.mean,
                      z * std::hypot(sampled.standardError(), uniform.standardError()))
              << where;
        }
      }
}

TEST(Bsdf, RoughDielectricTintScalesOnlyTheRefraction) {
  const Color tint(0.2f, 0.5f, 0.9f);
  const RoughDielectricMaterial white{0.3f, 1.5f, Color(1.0f)}, tinted{0.3f, 1.5f, tint};
  const Vec3 wo = direction(30), reflected = direction(40, 1 + M_PI),
             refracted = -direction(20, 1 + M_PI);
  EXPECT_EQ(tinted.eval(wo, reflected, true), white.eval(wo, reflected, true));
  EXPECT_EQ(tinted.eval(wo, refracted, true), white.eval(wo, refracted, true) * tint);
  EXPECT_EQ(tinted.pdf(wo, refracted, true), white.pdf(wo, refracted, true));
}

}  // namespace
}  // namespace strata
