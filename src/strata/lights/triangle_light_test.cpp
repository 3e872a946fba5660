// The triangle light (lights/triangle_light.h), both of its sampling strategies: χ² of sampleLi
// against pdfLi from near, far, grazing and behind, against exact sub-triangle solid angles, and
// moving; each sample against pdfLi and the triangle's geometry; E[1/pdf] = Ω.
#include "strata/lights/triangle_light.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "strata/core/random.h"
#include "strata/lights/moving_light.h"
#include "tests/support/analytic_lights.h"
#include "tests/support/chi2.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

using namespace test;  // the analytic lights and χ² wrappers of tests/support/analytic_lights.h

constexpr double kAlpha = 0.01;
// Every χ² case of this file that must pass, one false alarm in 100 runs over all of them.
const Chi2Budget kChi2(kAlpha, {"triangle area near", "triangle area far", "triangle area grazing",
                                "triangle spherical near", "triangle spherical far",
                                "triangle spherical grazing", "triangle area behind",
                                "triangle spherical behind", "moving triangle at t = 0.6",
                                "spherical sub-triangles near", "spherical sub-triangles far",
                                "spherical sub-triangles grazing", "two-sided area behind",
                                "two-sided spherical behind"});

// Shading points around the big triangle (its size is ~2), given in canonical coordinates.
const Vec3 kNear = toWorld(0.13, -0.2, -0.27);  // 0.2 = 0.1 × size in front of it: Ω ≈ 4.6 sr
const Vec3 kFar = toWorld(0.2, -6.0, 0.2);      // 3 × size away: Ω ≈ 0.054 sr
const Vec3 kGrazing = toWorld(3.0, -0.3, 0.1);  // off to the side, cos θ_light ≈ 0.1: Ω ≈ 0.023 sr
const Vec3 kBehind = toWorld(0.1, 0.5, 0.2);         // the non-emitting side
const Vec3 kNearBehind = toWorld(0.13, 0.2, -0.27);  // kNear mirrored through the light's plane

// The precondition of the triangle χ² cases (see toWorld): from each shading point, the great
// circle through every edge stays well away from the bin grid's poles, i.e. the edge's plane
// normal n (through ref) has |n_z| ≥ 0.4 (max |z| on the circle = sqrt(1 − n_z²) ≤ 0.92).
TEST(LightChi2, GeometryKeepsEdgesAwayFromThePoles) {
  const LightDesc l = bigTriangle();
  const Vec3 corners[3] = {l.p0, l.p1, l.p2};
  for (const Vec3& ref : {kNear, kFar, kGrazing, kNearBehind})
    for (int i = 0; i < 3; ++i) {
      const Vec3 n = normalize(cross(corners[i] - ref, corners[(i + 1) % 3] - ref));
      EXPECT_GE(std::fabs(n.z), 0.4f) << "edge " << i;
    }
}

TEST(LightChi2, TriangleAreaNear) {
  const char* name = "triangle area near";
  expectChi2Passes(name, bigTriangle(), kNear, TriangleSampling::Area, kChi2.caseAlpha(name),
                   coarseBins());
}
TEST(LightChi2, TriangleAreaFar) {
  const char* name = "triangle area far";
  expectChi2Passes(name, bigTriangle(), kFar, TriangleSampling::Area, kChi2.caseAlpha(name),
                   fineBins());
}
TEST(LightChi2, TriangleAreaGrazing) {
  const char* name = "triangle area grazing";
  expectChi2Passes(name, bigTriangle(), kGrazing, TriangleSampling::Area, kChi2.caseAlpha(name),
                   fineBins());
}
TEST(LightChi2, TriangleSphericalNear) {
  const char* name = "triangle spherical near";
  expectChi2Passes(name, bigTriangle(), kNear, TriangleSampling::Spherical, kChi2.caseAlpha(name),
                   coarseBins());
}
TEST(LightChi2, TriangleSphericalFar) {
  const char* name = "triangle spherical far";
  expectChi2Passes(name, bigTriangle(), kFar, TriangleSampling::Spherical, kChi2.caseAlpha(name),
                   fineBins());
}
TEST(LightChi2, TriangleSphericalGrazing) {
  const char* name = "triangle spherical grazing";
  expectChi2Passes(name, bigTriangle(), kGrazing, TriangleSampling::Spherical,
                   kChi2.caseAlpha(name), fineBins());
}

// A moving light at time t is the static light moved by t · motion (lights/moving_light.h): from
// a context at time t its sampleLi and pdfLi pass the χ² test against the moved triangle's
// geometry, and the time-0 light's density — what NEE ignoring time would claim — fails it.
TEST(LightChi2, MovingTriangleAtItsTime) {
  const Vec3 motion = toWorld(0.3, 0.0, -0.2) - toWorld(0, 0, 0);  // within the light's plane
  constexpr float kTime = 0.6f;
  LightDesc moved = bigTriangle();
  for (Vec3* p : {&moved.p0, &moved.p1, &moved.p2}) *p += motion * kTime;
  const MovingLight light(makeLight(bigTriangle(), TriangleSampling::Area), motion);
  LightSampleContext ctx = at(kNear);
  ctx.time = kTime;
  const Chi2Options o = coarseBins();
  const std::function<double(const Vec3&)> pdf = [&](const Vec3& w) {
    const std::optional<Vec3> p = pointOnLight(moved, kNear, w);
    return p ? double(light.pdfLi(ctx, w, *p)) : 0.0;
  };
  const Chi2Result r = chi2TestDirections(
      directionsOf(light, ctx), SubcellAveragedPdf(pdf, o, silhouetteOf(moved, kNear)), o);
  const char* name = "moving triangle at t = 0.6";
  std::printf("[chi2] %-34s %s\n", name, r.describe().c_str());
  expectChi2Passes(name, r, kChi2.caseAlpha(name));
  const std::unique_ptr<Light> still = makeLight(bigTriangle(), TriangleSampling::Area);
  const std::function<double(const Vec3&)> stale = [&](const Vec3& w) {
    return pdfAlong(bigTriangle(), *still, kNear, w);
  };
  const Chi2Result wrong =
      chi2TestDirections(directionsOf(light, ctx),
                         SubcellAveragedPdf(stale, o, silhouetteOf(bigTriangle(), kNear)), o);
  EXPECT_FALSE(wrong.passes(kChi2.perCase())) << "the time-0 density went unnoticed";
}

// From behind every sample fails and the pdf is 0 everywhere: the χ² test sees all the mass in
// the "failed" cell, where 1 − ∫pdf = 1 expects it.
TEST(LightChi2, TriangleFromBehindGivesNothing) {
  const LightDesc l = bigTriangle();
  for (TriangleSampling mode : kTriangleModes) {
    const char* name =
        mode == TriangleSampling::Area ? "triangle area behind" : "triangle spherical behind";
    const Chi2Result r = runChi2(name, l, kBehind, mode, {}, /*averageSubcells=*/false);  // pdf ≡ 0
    EXPECT_TRUE(r.passes(kChi2.caseAlpha(name))) << r.describe();
    EXPECT_EQ(r.pdfIntegral, 0.0) << r.describe();
    const std::unique_ptr<Light> light = makeLight(l, mode);
    for (int k = 0; k < 1000; ++k) {
      RandomStream s(7, 0, k);
      EXPECT_FALSE(light->sampleLi(at(kBehind), s.get2D()).has_value());
    }
  }
}

// Spherical-triangle sampling against exact expectations, with no quadrature at all: the triangle
// is cut into 64 sub-triangles (an 8 × 8 barycentric grid) and a sampler uniform in solid angle
// must hit each with probability Ω(sub-triangle)/Ω, both by Van Oosterom–Strackee. Far more
// sensitive to a wrong warp than the direction histogram, whose cells straddle the silhouette.
void expectSubTrianglesMatchSolidAngles(const char* name, const Vec3& ref) {
  const LightDesc l = bigTriangle();
  const std::unique_ptr<Light> light = makeLight(l, TriangleSampling::Spherical);
  constexpr int kK = 8, kN = 1'000'000;
  const D3 p0 = toD3(l.p0),
           e1 = {double(l.p1.x) - p0[0], double(l.p1.y) - p0[1], double(l.p1.z) - p0[2]},
           e2 = {double(l.p2.x) - p0[0], double(l.p2.y) - p0[1], double(l.p2.z) - p0[2]};
  auto point = [&](double b1, double b2) {
    return D3{p0[0] + b1 * e1[0] + b2 * e2[0], p0[1] + b1 * e1[1] + b2 * e2[1],
              p0[2] + b1 * e1[2] + b2 * e2[2]};
  };
  // Cell (i, j, upper): lower = corners (i, j), (i+1, j), (i, j+1) of the grid; upper = (i+1, j),
  // (i+1, j+1), (i, j+1), which exists only for i + j ≤ K − 2.
  auto cell = [&](int i, int j, int upper) { return (i * kK + j) * 2 + upper; };
  std::vector<double> expected(2 * kK * kK, 0.0), observed(2 * kK * kK, 0.0);
  const double omega = triangleSolidAngle(l, ref);
  for (int i = 0; i < kK; ++i)
    for (int j = 0; i + j < kK; ++j) {
      const double g = 1.0 / kK;
      expected[cell(i, j, 0)] = solidAngle(point(i * g, j * g), point((i + 1) * g, j * g),
                                           point(i * g, (j + 1) * g), ref) /
                                omega;
      if (i + j <= kK - 2)
        expected[cell(i, j, 1)] =
            solidAngle(point((i + 1) * g, j * g), point((i + 1) * g, (j + 1) * g),
                       point(i * g, (j + 1) * g), ref) /
            omega;
    }
  const double e11 = e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2];
  const double e22 = e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2];
  const double e12 = e1[0] * e2[0] + e1[1] * e2[1] + e1[2] * e2[2];
  for (int k = 0; k < kN; ++k) {
    RandomStream sampler(51, 0, k);
    const std::optional<LightLiSample> s = light->sampleLi(at(ref), sampler.get2D());
    ASSERT_TRUE(s.has_value());
    // Barycentrics of the sample (normal equations of p − p0 = b1 e1 + b2 e2).
    const double d[3] = {s->pLight.x - p0[0], s->pLight.y - p0[1], s->pLight.z - p0[2]};
    const double d1 = d[0] * e1[0] + d[1] * e1[1] + d[2] * e1[2];
    const double d2 = d[0] * e2[0] + d[1] * e2[1] + d[2] * e2[2];
    const double det = e11 * e22 - e12 * e12;
    const double b1 = (d1 * e22 - d2 * e12) / det * kK, b2 = (d2 * e11 - d1 * e12) / det * kK;
    int i = std::clamp(int(std::floor(b1)), 0, kK - 1),
        j = std::clamp(int(std::floor(b2)), 0, kK - 1);
    if (i + j > kK - 1) j = kK - 1 - i;  // rounding just outside the hypotenuse
    const int upper = (b1 - i) + (b2 - j) > 1 && i + j <= kK - 2;
    observed[cell(i, j, upper)] += 1;
  }
  double chi2 = 0;
  int cells = 0;
  for (size_t c = 0; c < expected.size(); ++c) {
    if (expected[c] == 0) continue;
    const double e = kN * expected[c];
    chi2 += (observed[c] - e) * (observed[c] - e) / e;
    ++cells;
  }
  EXPECT_EQ(cells, kK * kK);
  const double p = gammaQ(0.5 * (cells - 1), 0.5 * chi2);
  std::printf("[chi2] %-34s chi2 = %.2f, dof = %d, p = %.4g\n", name, chi2, cells - 1, p);
  EXPECT_GE(p, kChi2.caseAlpha(name)) << name << ": chi2 = " << chi2;
}

TEST(LightChi2, SphericalTriangleHitsSubTrianglesByTheirSolidAngle) {
  expectSubTrianglesMatchSolidAngles("spherical sub-triangles near", kNear);
  expectSubTrianglesMatchSolidAngles("spherical sub-triangles far", kFar);
  expectSubTrianglesMatchSolidAngles("spherical sub-triangles grazing", kGrazing);
}

// The χ² test must be able to fail: Area samples near the triangle against the area pdf
// converted without the cosine (d²/A instead of d²/(A cos θ_light)).
TEST(LightChi2, RejectsAreaPdfWithoutCosine) {
  const LightDesc l = bigTriangle();
  const std::unique_ptr<Light> light = makeLight(l, TriangleSampling::Area);
  Chi2Options o = coarseBins();
  o.sampleCount = 100'000;
  const Chi2Result r = chi2TestDirections(directionsOf(*light, at(kNear)),
                                          SubcellAveragedPdf(
                                              [&](const Vec3& w) -> double {
                                                const std::optional<Vec3> p =
                                                    pointOnLight(l, kNear, w);
                                                if (!p) return 0.0;
                                                const Vec3 d = *p - kNear;
                                                return dot(d, d) / l.area;
                                              },
                                              o, silhouetteOf(l, kNear)),
                                          o);
  std::printf("[chi2] %-34s %s\n", "wrong pdf (no cosine), must fail", r.describe().c_str());
  // Rejected by the statistic itself, not by a sample where the (wrong) pdf is zero.
  EXPECT_TRUE(r.failure.empty()) << r.describe();
  EXPECT_LT(r.pValue, kChi2.perCase()) << r.describe();
}

// ---- each sample against pdfLi() and the triangle's geometry ---------------------------------

TEST(LightConsistency, TriangleSamplesMatchPdfAndLieOnTheLight) {
  const LightDesc l = bigTriangle();
  const std::unique_ptr<Light> lights[] = {makeLight(l, kTriangleModes[0]),
                                           makeLight(l, kTriangleModes[1])};
  int front = 0, behind = 0;
  for (int i = 0; i < 2000; ++i) {
    RandomStream rs(21, 0, i);
    // Shading points in [−3, 3]³ (canonical frame, y < 0 in front), a quarter of them within 0.05
    // of the plane (grazing and close); none within 1e-4, where float rounding of the rotated
    // point could put it on either side.
    const double x = 6.0 * rs.get1D() - 3, z = 6.0 * rs.get1D() - 3;
    const double y = i % 4 == 0 ? 0.1 * rs.get1D() - 0.05 : 6.0 * rs.get1D() - 3;
    if (std::fabs(y) < 1e-4) continue;
    const Vec3 ref = toWorld(x, y, z);
    const bool inFront = y < 0;
    (inFront ? front : behind) += 1;
    for (const std::unique_ptr<Light>& light : lights) {
      for (int k = 0; k < 20; ++k) {
        const std::optional<LightLiSample> s = light->sampleLi(at(ref), rs.get2D());
        if (!inFront) {
          EXPECT_FALSE(s.has_value()) << "sampled from behind";
          continue;
        }
        ASSERT_TRUE(s.has_value())
            << "no sample from the front, ref = " << ref.x << " " << ref.y << " " << ref.z;
        expectSampleConsistent(l, *light, ref, *s);
        if (HasFailure()) return;
      }
      if (!inFront) {
        // Towards the world origin, a point of the triangle (the canonical origin, inside it).
        EXPECT_EQ(light->pdfLi(at(ref), normalize(-ref), Vec3(0, 0, 0)), 0.0f);
      }
    }
  }
  EXPECT_GT(front, 500);
  EXPECT_GT(behind, 500);
}

// A triangle subtending less than the spherical-sampling threshold: Spherical mode falls back to
// Area sampling, and sampleLi() and pdfLi() must both make that choice.
TEST(LightConsistency, SphericalModeFallsBackToAreaForTinySolidAngles) {
  const LightDesc tiny = triangleLight({0, 0, 0}, {1e-3f, 0, 0}, {0, 1e-3f, 0});  // faces +z
  const std::unique_ptr<Light> tinyArea = makeLight(tiny, TriangleSampling::Area);
  const std::unique_ptr<Light> tinySpherical = makeLight(tiny, TriangleSampling::Spherical);
  const Vec3 ref{0.3f, -0.2f, 1.0f};
  ASSERT_LT(triangleSolidAngle(tiny, ref), 1e-5);
  for (int k = 0; k < 1000; ++k) {
    RandomStream rs(23, 0, k);
    const Point2 u = rs.get2D();
    const std::optional<LightLiSample> a = tinyArea->sampleLi(at(ref), u);
    const std::optional<LightLiSample> s = tinySpherical->sampleLi(at(ref), u);
    ASSERT_TRUE(a && s);
    EXPECT_EQ(a->pLight, s->pLight);
    EXPECT_EQ(a->pdf, s->pdf);
    EXPECT_EQ(tinySpherical->pdfLi(at(ref), s->wi, s->pLight), s->pdf);
    expectSampleConsistent(tiny, *tinySpherical, ref, *s);
  }
  // A triangle a few times above the threshold is sampled spherically: pdf = 1/Ω exactly.
  const LightDesc small = triangleLight({0, 0, 0}, {0.03f, 0, 0}, {0, 0.03f, 0});
  const std::unique_ptr<Light> smallSpherical = makeLight(small, TriangleSampling::Spherical);
  const double omega = triangleSolidAngle(small, ref);
  ASSERT_GT(omega, 2e-4);
  for (int k = 0; k < 1000; ++k) {
    RandomStream rs(24, 0, k);
    const std::optional<LightLiSample> s = smallSpherical->sampleLi(at(ref), rs.get2D());
    ASSERT_TRUE(s);
    EXPECT_NEAR(s->pdf, 1.0 / omega, 1e-5 / omega);
    expectSampleConsistent(small, *smallSpherical, ref, *s);
  }
}

// A two-sided emitter (pbrt-v4's twosided area lights, Material::emissionTwoSided) is sampled
// from behind as from the front: χ² of sampleLi against pdfLi there, every sample succeeding (the
// pdf integrates to 1), E[1/pdf] = Ω; its radiance is the emission on both sides, its power twice
// the one-sided π A Le. The one-sided light's emptiness from behind (above) is the twin these
// must not share.
LightDesc twoSidedTriangle() {
  LightDesc l = bigTriangle();
  l.material.emissionTwoSided = true;
  return l;
}
TEST(LightChi2, TwoSidedTriangleIsSampledFromBehind) {
  const LightDesc l = twoSidedTriangle();
  expectChi2Passes("two-sided area behind", l, kNearBehind, TriangleSampling::Area,
                   kChi2.caseAlpha("two-sided area behind"), coarseBins());
  expectChi2Passes("two-sided spherical behind", l, kNearBehind, TriangleSampling::Spherical,
                   kChi2.caseAlpha("two-sided spherical behind"), coarseBins());
  expectMeanInversePdfIsTheSolidAngle(
      {{"two-sided area behind", l, kNearBehind, TriangleSampling::Area},
       {"two-sided spherical behind", l, kNearBehind, TriangleSampling::Spherical}},
      kAlpha);
  const std::unique_ptr<Light> two = makeLight(l, TriangleSampling::Area);
  const std::unique_ptr<Light> one = makeLight(bigTriangle(), TriangleSampling::Area);
  const Vec3 n = normalize(cross(l.p1 - l.p0, l.p2 - l.p0));
  EXPECT_EQ(two->L(n, TexCoords{}, -n), l.emission());
  EXPECT_EQ(one->L(n, TexCoords{}, -n), Color(0.0f));
  EXPECT_EQ(two->power(), one->power() * 2.0f);
}

// ---- E[1/pdf] = the subtended solid angle ----------------------------------------------------

TEST(LightSolidAngle, MeanInversePdfIsTheSubtendedSolidAngleOfATriangle) {
  expectMeanInversePdfIsTheSolidAngle(
      {
          {"triangle area near", bigTriangle(), kNear, TriangleSampling::Area},
          {"triangle area far", bigTriangle(), kFar, TriangleSampling::Area},
          {"triangle area grazing", bigTriangle(), kGrazing, TriangleSampling::Area},
          {"triangle spherical near", bigTriangle(), kNear, TriangleSampling::Spherical},
          {"triangle spherical far", bigTriangle(), kFar, TriangleSampling::Spherical},
          {"triangle spherical grazing", bigTriangle(), kGrazing, TriangleSampling::Spherical},
      },
      kAlpha);
}

}  // namespace
}  // namespace strata
