#include "strata/lights/light.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "strata/core/random.h"
#include "strata/lights/environment_light.h"
#include "strata/lights/light_array.h"
#include "strata/lights/light_bvh.h"
#include "strata/lights/light_sampler.h"
#include "strata/lights/light_samplers.h"
#include "strata/lights/moving_light.h"
#include "strata/lights/sphere_light.h"
#include "strata/lights/triangle_light.h"
#include "strata/lights/uniform_light_sampler.h"
#include "strata/render/render_scene.h"
#include "strata/sampling/warps.h"
#include "strata/scene/loader.h"
#include "tests/support/chi2.h"
#include "tests/support/render.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

using test::Chi2Options;
using test::chi2TestDirections;

constexpr double kAlpha = 0.01;
// Šidák over every χ² case of this file: 8 triangle + 3 sphere + 1 environment + 1 moving-triangle
// direction tests, 3 spherical-triangle sub-triangle tests, the radial test of a tiny distant
// sphere, and 4 light-selection frequency tests (power and uniform over a few lights, and over 10⁵
// lights). The light BVH's frequency tests carry their own budget (LightBvh below).
constexpr int kChi2Cases = 21;
const double kCaseAlpha = test::sidakAlpha(kAlpha, kChi2Cases);

// ---- lights and an independent, analytic way to find them along a direction -----------------

// What the test knows about a light, independently of the light classes: its shape, geometry and
// emission, which the analytic helpers below read. makeLight() builds the light under test from
// it; that light points at `material`, so the description must outlive it.
struct LightDesc {
  enum class Shape { Triangle, Sphere } shape;
  Vec3 p0, p1, p2;  // triangle corners (counter-clockwise: the emitting side)
  Vec3 center;      // sphere
  float radius = 0;
  float area = 0;
  Material material;  // of which only the emission matters

  const Color& emission() const { return material.emission; }
};

// A triangle light's sampling strategy is chosen when it is made; spheres have one, and ignore
// `mode`.
std::unique_ptr<Light> makeLight(const LightDesc& d, TriangleSampling mode) {
  if (d.shape == LightDesc::Shape::Triangle)
    return std::make_unique<TriangleLight>(d.p0, d.p1, d.p2, d.material, mode);
  return std::make_unique<SphereLight>(d.center, d.radius, d.material);
}

constexpr TriangleSampling kTriangleModes[] = {TriangleSampling::Area, TriangleSampling::Spherical};

// Area lights read only the position of a shading context (the shading normal matters to the
// environment light alone), and these tests' shading points are points in space.
LightSampleContext at(const Vec3& ref) { return {ref, Vec3(0, 0, 1)}; }

// The test configuration is built in a canonical frame — a large triangle in the plane y = 0,
// emitting towards −y, shading points at y < 0 — and then turned by one fixed rotation into world
// space (the triangle also turned by 25° within its plane). The χ² helper bins world directions on
// a (cos θ, φ) grid, and its expected counts are only as good as the grid's view of the light's
// silhouette. Two orientations are bad: a triangle edge running along a grid row or column (in the
// axis-aligned set-up, a horizontal edge seen from the front gave p ≈ 1e-45 at 1e7 samples for
// Area and Spherical sampling alike), and an edge passing close to a pole, where it becomes a thin
// strip along the z = ±1 row that no integration point reaches (a first generic rotation put one
// edge 0.011 rad from the pole: samples in a bin with zero expectation). The rotation used was
// chosen (by a small search) to keep every edge's great circle, from every χ² shading point, at
// least 26° from both poles; LightChi2.GeometryKeepsEdgesAwayFromThePoles checks that.
Vec3 toWorld(double x, double y, double z) {
  // In-plane turn by 25° about y, then Rodrigues' rotation by 111° about (0.1, 0.8, 0.5).
  const double t = 25 * M_PI / 180;
  const double px = x * std::cos(t) - z * std::sin(t), pz = x * std::sin(t) + z * std::cos(t);
  const double v[3] = {px, y, pz};
  const double n = std::sqrt(0.01 + 0.64 + 0.25), k[3] = {0.1 / n, 0.8 / n, 0.5 / n};
  const double a = 111 * M_PI / 180, c = std::cos(a), sn = std::sin(a);
  const double kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
  const double kx[3] = {k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2],
                        k[0] * v[1] - k[1] * v[0]};
  double r[3];
  for (int i = 0; i < 3; ++i) r[i] = v[i] * c + kx[i] * sn + k[i] * kv * (1 - c);
  return {float(r[0]), float(r[1]), float(r[2])};
}

// Corners (−1, −1), (1, −1), (0, 1) in (x, z) of the canonical plane y = 0: area 2, size ~2,
// counter-clockwise seen from −y.
LightDesc bigTriangle() {
  LightDesc l{};
  l.shape = LightDesc::Shape::Triangle;
  l.p0 = toWorld(-1, 0, -1);
  l.p1 = toWorld(1, 0, -1);
  l.p2 = toWorld(0, 0, 1);
  l.material.emission = {2, 3, 4};
  l.area = 0.5f * length(cross(l.p1 - l.p0, l.p2 - l.p0));
  return l;
}

LightDesc triangleLight(Vec3 p0, Vec3 p1, Vec3 p2) {
  LightDesc l = bigTriangle();
  l.p0 = p0;
  l.p1 = p1;
  l.p2 = p2;
  l.area = 0.5f * length(cross(p1 - p0, p2 - p0));
  return l;
}

LightDesc sphereLight(Vec3 center, float radius) {
  LightDesc l{};
  l.shape = LightDesc::Shape::Sphere;
  l.center = center;
  l.radius = radius;
  l.material.emission = {5, 5, 5};
  l.area = 4 * kPi * radius * radius;
  return l;
}

Vec3 triangleNormal(const LightDesc& l) { return normalize(cross(l.p1 - l.p0, l.p2 - l.p0)); }

// Ray/triangle (Möller–Trumbore) in double: distance along unit w, or nullopt on a miss.
std::optional<double> hitTriangle(const LightDesc& l, const Vec3& o, const Vec3& w) {
  const double e1[3] = {double(l.p1.x) - l.p0.x, double(l.p1.y) - l.p0.y, double(l.p1.z) - l.p0.z};
  const double e2[3] = {double(l.p2.x) - l.p0.x, double(l.p2.y) - l.p0.y, double(l.p2.z) - l.p0.z};
  const double d[3] = {w.x, w.y, w.z};
  const double s[3] = {double(o.x) - l.p0.x, double(o.y) - l.p0.y, double(o.z) - l.p0.z};
  auto crossD = [](const double* a, const double* b, double* r) {
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
  };
  auto dotD = [](const double* a, const double* b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  };
  double p[3], q[3];
  crossD(d, e2, p);
  const double det = dotD(e1, p);
  if (det == 0) return std::nullopt;
  const double u = dotD(s, p) / det;
  crossD(s, e1, q);
  const double v = dotD(d, q) / det;
  const double t = dotD(e2, q) / det;
  if (u < 0 || v < 0 || u + v > 1 || t <= 0) return std::nullopt;
  return t;
}

// Ray/sphere in double: the first intersection in front of o (the exit point from inside).
std::optional<double> hitSphere(const LightDesc& l, const Vec3& o, const Vec3& w) {
  const double oc[3] = {double(o.x) - l.center.x, double(o.y) - l.center.y,
                        double(o.z) - l.center.z};
  const double b = oc[0] * w.x + oc[1] * w.y + oc[2] * w.z;
  const double c = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - double(l.radius) * l.radius;
  const double disc = b * b - c;
  if (disc < 0) return std::nullopt;
  const double sq = std::sqrt(disc);
  // q-form avoids cancellation for a distant sphere: t₁t₂ = c.
  const double qq = -b - std::copysign(sq, b);
  double t0 = qq, t1 = qq != 0 ? c / qq : 0;
  if (t0 > t1) std::swap(t0, t1);
  if (t0 > 0) return t0;
  if (t1 > 0) return t1;
  return std::nullopt;
}

// Where the ray from o along unit w meets the light, or nullopt on a miss.
std::optional<Vec3> pointOnLight(const LightDesc& l, const Vec3& o, const Vec3& w) {
  const std::optional<double> t =
      l.shape == LightDesc::Shape::Triangle ? hitTriangle(l, o, w) : hitSphere(l, o, w);
  if (!t) return std::nullopt;
  return Vec3(float(o.x + *t * w.x), float(o.y + *t * w.y), float(o.z + *t * w.z));
}

// The density the light claims for direction w from ref: 0 where w misses the light. pdfLi gets
// the point the ray found, as the integrator passes it the point Embree found.
double pdfAlong(const LightDesc& l, const Light& light, const Vec3& ref, const Vec3& w) {
  const std::optional<Vec3> p = pointOnLight(l, ref, w);
  return p ? light.pdfLi(at(ref), w, *p) : 0.0;
}

// Solid angle of the triangle (a, b, c) at ref, Van Oosterom & Strackee with unit vectors, in
// double (written independently of triangle_light.cpp's version).
using D3 = std::array<double, 3>;
D3 toD3(const Vec3& v) { return {v.x, v.y, v.z}; }
double solidAngle(const D3& p0, const D3& p1, const D3& p2, const Vec3& ref) {
  double a[3][3];
  const D3* p[3] = {&p0, &p1, &p2};
  for (int i = 0; i < 3; ++i) {
    const double v[3] = {(*p[i])[0] - ref.x, (*p[i])[1] - ref.y, (*p[i])[2] - ref.z};
    const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int k = 0; k < 3; ++k) a[i][k] = v[k] / len;
  }
  auto dotD = [](const double* x, const double* y) {
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
  };
  const double triple = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                        a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                        a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  const double denom = 1 + dotD(a[0], a[1]) + dotD(a[1], a[2]) + dotD(a[2], a[0]);
  return 2 * std::atan2(std::fabs(triple), denom);
}
double triangleSolidAngle(const LightDesc& l, const Vec3& ref) {
  return solidAngle(toD3(l.p0), toD3(l.p1), toD3(l.p2), ref);
}

// 1 − cos θ_max of the cone a sphere subtends from outside, in double without cancellation.
double sphereOneMinusCos(const LightDesc& l, const Vec3& ref) {
  const double dx = double(l.center.x) - ref.x, dy = double(l.center.y) - ref.y,
               dz = double(l.center.z) - ref.z;
  const double s2 = double(l.radius) * l.radius / (dx * dx + dy * dy + dz * dz);
  return s2 / (1 + std::sqrt(1 - s2));
}

double sphereSolidAngle(const LightDesc& l, const Vec3& ref) {
  const double dx = double(l.center.x) - ref.x, dy = double(l.center.y) - ref.y,
               dz = double(l.center.z) - ref.z;
  if (dx * dx + dy * dy + dz * dz <= double(l.radius) * l.radius) return 4 * M_PI;  // inside
  return 2 * M_PI * sphereOneMinusCos(l, ref);
}

// ---- χ²: sampleLi() against pdfLi() ---------------------------------------------------------

// Expected counts. chi2TestDirections integrates the pdf over each (cos θ, φ) bin by the midpoint
// rule on integrationResolution² sub-cells, calling pdf once per sub-cell midpoint. A light's pdf
// jumps to 0 at its silhouette — and, for Area sampling close to a triangle, rises like
// 1/sin³(elevation) towards it — where the midpoint rule is only first-order accurate; worse, a
// sliver of the light between midpoints gets no expected count at all, so a single sample there
// fails the test ("samples in bin … where the pdf is zero"). All of these were seen with plain
// midpoints: a corner poking into a bin, the needle-thin corners of a triangle seen edge-on, and an
// edge at its extreme z bulging across a bin boundary by 1/100 of a sub-cell.
//
// This wrapper, called at a sub-cell midpoint, returns the pdf AVERAGED over that sub-cell instead,
// so that the helper's sum is the integral. Where the light's silhouette may cross a cell — the
// midpoint is within the cell's angular radius (× 1.5) of an edge arc of the triangle, or of the
// rim of a sphere's cone, a bound rather than a probe — the cell is split in four, recursively,
// down to 1/1024 of a sub-cell; elsewhere the pdf is smooth, cells are split (down to 1/64) while
// it varies by more than 2 % over a cell's corners, and each is integrated by (2 · midpoint + mean
// of the corners) / 3, exact for quadratics. The χ² statistic itself is the shared helper's.
struct Silhouette {
  struct Arc {
    Vec3 a, b, n;  // unit end points and the unit normal of their great circle
  };
  std::vector<Arc> arcs;  // a triangle's edges as seen from ref
  bool cone = false;      // a sphere seen from outside: the rim of its cone
  Vec3 axis;
  double cosMax = 0;
};

Silhouette silhouetteOf(const LightDesc& l, const Vec3& ref) {
  Silhouette s;
  if (l.shape == LightDesc::Shape::Triangle) {
    const Vec3 c[3] = {normalize(l.p0 - ref), normalize(l.p1 - ref), normalize(l.p2 - ref)};
    for (int i = 0; i < 3; ++i)
      s.arcs.push_back({c[i], c[(i + 1) % 3], normalize(cross(c[i], c[(i + 1) % 3]))});
  } else if (length(ref - l.center) > l.radius) {
    s.cone = true;
    s.axis = normalize(l.center - ref);
    s.cosMax = 1 - sphereOneMinusCos(l, ref);
  }
  return s;
}

class SubcellAveragedPdf {
 public:
  SubcellAveragedPdf(std::function<double(const Vec3&)> pdf, const Chi2Options& o, Silhouette sil)
      : pdf_(std::move(pdf)),
        dz_(2.0 / (o.cosThetaBins * o.integrationResolution)),
        dphi_(2 * M_PI / (o.phiBins * o.integrationResolution)),
        sil_(std::move(sil)) {}

  double operator()(const Vec3& w) const {
    const double z0 = -1 + std::floor((double(w.z) + 1) / dz_) * dz_;
    const double phi0 = std::floor(phiOf(w) / dphi_) * dphi_;
    return average(z0, z0 + dz_, phi0, phi0 + dphi_, 0, pdf_(w));
  }

 private:
  static constexpr int kMaxDepth = 10;      // 1/1024 of a sub-cell, at the silhouette
  static constexpr int kMaxSteepDepth = 6;  // 1/64, where the pdf is merely steep

  // Average of the pdf over the cell [z0, z1] × [p0, p1], whose midpoint value is `mid`: split in
  // four while the silhouette may cross it, or while the pdf varies by more than 2 % over its
  // corners (the midpoint rule underestimates a convex pdf such as Area sampling's near an edge).
  double average(double z0, double z1, double p0, double p1, int depth, double mid) const {
    bool split = depth < kMaxDepth && mayCrossSilhouette(z0, z1, p0, p1);
    if (!split && mid > 0) {
      double lo = mid, hi = mid, corners = 0;
      for (double z : {z0, z1})
        for (double p : {p0, p1}) {
          const double v = pdf_(direction(z, p));
          lo = std::min(lo, v);
          hi = std::max(hi, v);
          corners += 0.25 * v;
        }
      split = depth < kMaxSteepDepth && hi > 1.02 * lo;
      // (2 · midpoint + mean of the corners) / 3 is exact for a quadratic pdf over the cell.
      if (!split && lo > 0) return (2 * mid + corners) / 3;
    }
    if (!split) return mid;
    const double zm = 0.5 * (z0 + z1), pm = 0.5 * (p0 + p1);
    double sum = 0;
    for (const auto& [a0, a1] : {std::pair{z0, zm}, std::pair{zm, z1}})
      for (const auto& [b0, b1] : {std::pair{p0, pm}, std::pair{pm, p1}})
        sum +=
            average(a0, a1, b0, b1, depth + 1, pdf_(direction(0.5 * (a0 + a1), 0.5 * (b0 + b1))));
    return 0.25 * sum;
  }

  // Whether the silhouette may pass through the cell [z0, z1] × [p0, p1]: its midpoint lies within
  // 1.5 × the cell's angular radius of an edge arc or of the cone's rim. (Distance on the unit
  // sphere bounds |n·w| and |axis·w − cos θ_max|: both change by at most the angle moved.)
  bool mayCrossSilhouette(double z0, double z1, double p0, double p1) const {
    const double dtheta =
        std::acos(std::clamp(z0, -1.0, 1.0)) - std::acos(std::clamp(z1, -1.0, 1.0));
    const double rMax = (z0 <= 0 && z1 >= 0) ? 1.0 : std::sqrt(1 - std::min(z0 * z0, z1 * z1));
    const double reach = 1.5 * std::hypot(0.5 * dtheta, 0.5 * rMax * (p1 - p0));
    const Vec3 w = direction(0.5 * (z0 + z1), 0.5 * (p0 + p1));
    for (const Silhouette::Arc& arc : sil_.arcs) {
      if (std::fabs(dot(arc.n, w)) > reach) continue;
      // Near the great circle; is it near the arc? The foot of w on the circle lies between the
      // end points, or w is near an end point.
      const bool between =
          dot(cross(arc.a, w), arc.n) >= -reach && dot(cross(w, arc.b), arc.n) >= -reach;
      if (between || length(w - arc.a) <= reach || length(w - arc.b) <= reach) return true;
    }
    return sil_.cone && std::fabs(double(dot(sil_.axis, w)) - sil_.cosMax) <= reach;
  }

  static double phiOf(const Vec3& w) {
    const double phi = std::atan2(double(w.y), double(w.x));
    return phi < 0 ? phi + 2 * M_PI : phi;
  }
  static Vec3 direction(double z, double phi) {
    z = std::clamp(z, -1.0, 1.0);
    const double r = std::sqrt(std::max(0.0, 1 - z * z));
    return Vec3(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
  }

  std::function<double(const Vec3&)> pdf_;
  double dz_, dphi_;
  Silhouette sil_;
};

// The default 20 × 40 bins, for lights that subtend a large solid angle. Resolution 16 suffices:
// SubcellAveragedPdf refines where the pdf has edges or is steep.
Chi2Options coarseBins() {
  Chi2Options o;
  o.integrationResolution = 16;
  return o;
}

// Bins for lights subtending ~0.02–0.06 sr: equal-area cells of 4.2e-4 sr (~0.02 × 0.021 rad at
// the equator; these lights sit at 40–45° latitude), so the light covers ~100–200 cells instead of
// 1–4 of the default 20 × 40.
Chi2Options fineBins() {
  Chi2Options o;
  o.cosThetaBins = 100;
  o.phiBins = 300;
  o.integrationResolution = 16;
  return o;
}

// The directions sampleLi draws from ctx, as the χ² helper takes a sampler.
std::function<std::optional<Vec3>(Point2)> directionsOf(const Light& light,
                                                        const LightSampleContext& ctx) {
  return [&light, ctx](Point2 u) -> std::optional<Vec3> {
    const std::optional<LightLiSample> s = light.sampleLi(ctx, u);
    if (!s) return std::nullopt;
    return s->wi;
  };
}

test::Chi2Result runChi2(const char* name, const LightDesc& l, const Vec3& ref,
                         TriangleSampling mode, const Chi2Options& o = {},
                         bool averageSubcells = true) {
  const std::unique_ptr<Light> light = makeLight(l, mode);
  const std::function<double(const Vec3&)> pdf = [&](const Vec3& w) {
    return pdfAlong(l, *light, ref, w);
  };
  const test::Chi2Result r = chi2TestDirections(
      directionsOf(*light, at(ref)),
      averageSubcells
          ? std::function<double(const Vec3&)>(SubcellAveragedPdf(pdf, o, silhouetteOf(l, ref)))
          : pdf,
      o);
  std::printf("[chi2] %-34s %s\n", name, r.describe().c_str());
  return r;
}

void expectChi2Passes(const char* name, const test::Chi2Result& r) {
  EXPECT_TRUE(r.passes(kCaseAlpha)) << name << ": " << r.describe();
  // Every sample from a front-facing point succeeds, so the pdf integrates to 1.
  EXPECT_NEAR(r.pdfIntegral, 1.0, 1e-4) << name << ": " << r.describe();
}

void expectChi2Passes(const char* name, const LightDesc& l, const Vec3& ref, TriangleSampling mode,
                      const Chi2Options& o = {}, bool averageSubcells = true) {
  expectChi2Passes(name, runChi2(name, l, ref, mode, o, averageSubcells));
}

// Shading points around the big triangle (its size is ~2), given in canonical coordinates.
const Vec3 kNear = toWorld(0.13, -0.2, -0.27);  // 0.2 = 0.1 × size in front of it: Ω ≈ 4.6 sr
const Vec3 kFar = toWorld(0.2, -6.0, 0.2);      // 3 × size away: Ω ≈ 0.054 sr
const Vec3 kGrazing = toWorld(3.0, -0.3, 0.1);  // off to the side, cos θ_light ≈ 0.1: Ω ≈ 0.023 sr
const Vec3 kBehind = toWorld(0.1, 0.5, 0.2);  // the non-emitting side

// The precondition of the triangle χ² cases (see toWorld): from each shading point, the great
// circle through every edge stays well away from the bin grid's poles, i.e. the edge's plane
// normal n (through ref) has |n_z| ≥ 0.4 (max |z| on the circle = sqrt(1 − n_z²) ≤ 0.92).
TEST(LightChi2, GeometryKeepsEdgesAwayFromThePoles) {
  const LightDesc l = bigTriangle();
  const Vec3 corners[3] = {l.p0, l.p1, l.p2};
  for (const Vec3& ref : {kNear, kFar, kGrazing})
    for (int i = 0; i < 3; ++i) {
      const Vec3 n = normalize(cross(corners[i] - ref, corners[(i + 1) % 3] - ref));
      EXPECT_GE(std::fabs(n.z), 0.4f) << "edge " << i;
    }
}

TEST(LightChi2, TriangleAreaNear) {
  expectChi2Passes("triangle area near", bigTriangle(), kNear, TriangleSampling::Area,
                   coarseBins());
}
TEST(LightChi2, TriangleAreaFar) {
  expectChi2Passes("triangle area far", bigTriangle(), kFar, TriangleSampling::Area, fineBins());
}
TEST(LightChi2, TriangleAreaGrazing) {
  expectChi2Passes("triangle area grazing", bigTriangle(), kGrazing, TriangleSampling::Area,
                   fineBins());
}
TEST(LightChi2, TriangleSphericalNear) {
  expectChi2Passes("triangle spherical near", bigTriangle(), kNear, TriangleSampling::Spherical,
                   coarseBins());
}
TEST(LightChi2, TriangleSphericalFar) {
  expectChi2Passes("triangle spherical far", bigTriangle(), kFar, TriangleSampling::Spherical,
                   fineBins());
}
TEST(LightChi2, TriangleSphericalGrazing) {
  expectChi2Passes("triangle spherical grazing", bigTriangle(), kGrazing,
                   TriangleSampling::Spherical, fineBins());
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
  const test::Chi2Result r = chi2TestDirections(
      directionsOf(light, ctx), SubcellAveragedPdf(pdf, o, silhouetteOf(moved, kNear)), o);
  std::printf("[chi2] %-34s %s\n", "moving triangle at t = 0.6", r.describe().c_str());
  expectChi2Passes("moving triangle at t = 0.6", r);
  const std::unique_ptr<Light> still = makeLight(bigTriangle(), TriangleSampling::Area);
  const std::function<double(const Vec3&)> stale = [&](const Vec3& w) {
    return pdfAlong(bigTriangle(), *still, kNear, w);
  };
  const test::Chi2Result wrong =
      chi2TestDirections(directionsOf(light, ctx),
                         SubcellAveragedPdf(stale, o, silhouetteOf(bigTriangle(), kNear)), o);
  EXPECT_FALSE(wrong.passes(kCaseAlpha)) << "the time-0 density went unnoticed";
}

// From behind every sample fails and the pdf is 0 everywhere: the χ² test sees all the mass in
// the "failed" cell, where 1 − ∫pdf = 1 expects it.
TEST(LightChi2, TriangleFromBehindGivesNothing) {
  const LightDesc l = bigTriangle();
  for (TriangleSampling mode : kTriangleModes) {
    const char* name =
        mode == TriangleSampling::Area ? "triangle area behind" : "triangle spherical behind";
    const test::Chi2Result r =
        runChi2(name, l, kBehind, mode, {}, /*averageSubcells=*/false);  // pdf ≡ 0
    EXPECT_TRUE(r.passes(kCaseAlpha)) << r.describe();
    EXPECT_EQ(r.pdfIntegral, 0.0) << r.describe();
    const std::unique_ptr<Light> light = makeLight(l, mode);
    for (int k = 0; k < 1000; ++k) {
      RandomStream s(7, 0, k);
      EXPECT_FALSE(light->sampleLi(at(kBehind), s.get2D()).has_value());
    }
  }
}

TEST(LightChi2, SphereNear) {
  const LightDesc l = sphereLight({0.3f, -0.2f, 0.5f}, 0.7f);
  const Vec3 ref = l.center - normalize(Vec3(1, 2, -0.5f)) * (1.5f * l.radius);  // d = 1.5 r
  expectChi2Passes("sphere near (d = 1.5 r)", l, ref, TriangleSampling::Area, coarseBins());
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
  expectChi2Passes("sphere far (d = 50 r)", l, ref, TriangleSampling::Area, o,
                   /*averageSubcells=*/false);
}

TEST(LightChi2, SphereFromInside) {
  const LightDesc l = sphereLight({0.3f, -0.2f, 0.5f}, 0.7f);
  const Vec3 ref = l.center + Vec3(0.2f, -0.25f, 0.3f);
  expectChi2Passes("sphere from inside", l, ref, TriangleSampling::Area, coarseBins());
}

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
  const test::Chi2Result r = chi2TestDirections(
      directionsOf(env, kSkyContext),
      SubcellAveragedPdf(
          [&](const Vec3& w) -> double { return env.pdfLi(kSkyContext, w, Vec3(0.0f)); }, o,
          horizon),
      o);
  std::printf("[chi2] %-34s %s\n", "environment (cosine about n)", r.describe().c_str());
  expectChi2Passes("environment (cosine about n)", r);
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
  const double p = test::gammaQ(0.5 * (cells - 1), 0.5 * chi2);
  std::printf("[chi2] %-34s chi2 = %.2f, dof = %d, p = %.4g\n", name, chi2, cells - 1, p);
  EXPECT_GE(p, kCaseAlpha) << name << ": chi2 = " << chi2;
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
  const test::Chi2Result r = chi2TestDirections(directionsOf(*light, at(kNear)),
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
  EXPECT_LT(r.pValue, kCaseAlpha) << r.describe();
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
  const double p = test::gammaQ(0.5 * (kRings - 1), 0.5 * chi2);
  std::printf("[chi2] %-34s chi2 = %.2f, dof = %d, p = %.4g\n", "tiny distant sphere, radial", chi2,
              kRings - 1, p);
  EXPECT_GE(p, kCaseAlpha) << "chi2 = " << chi2;
}

// ---- consistency of each sample with pdfLi() and with the light's geometry --------------------

void expectSampleConsistent(const LightDesc& l, const Light& light, const Vec3& ref,
                            const LightLiSample& s) {
  ASSERT_TRUE(std::isfinite(s.pdf) && s.pdf > 0) << s.pdf;
  const float pdf = light.pdfLi(at(ref), s.wi, s.pLight);
  EXPECT_NEAR(pdf, s.pdf, 1e-3f * s.pdf);
  EXPECT_FALSE(s.infinite) << "an area light's shadow ray ends at pLight";
  EXPECT_NEAR(length(s.wi), 1.0f, 1e-5f);
  const float distance = length(s.pLight - ref);
  const Vec3 back = ref + s.wi * distance;
  EXPECT_NEAR(length(back - s.pLight), 0.0f, 1e-5f * (distance + length(ref)))
      << "wi does not point at pLight";
  if (l.shape == LightDesc::Shape::Triangle) {
    const Vec3 n = triangleNormal(l);
    const float scale = length(l.p0) + length(l.p1) + length(l.p2);
    EXPECT_NEAR(dot(n, s.pLight - l.p0), 0.0f, 1e-5f * scale) << "p off the triangle's plane";
    // Inside: the three edge functions agree in sign with the normal.
    const Vec3 e[3] = {l.p1 - l.p0, l.p2 - l.p1, l.p0 - l.p2};
    const Vec3 v[3] = {l.p0, l.p1, l.p2};
    for (int i = 0; i < 3; ++i)
      EXPECT_GE(dot(cross(e[i], s.pLight - v[i]), n), -1e-5f * scale * scale)
          << "p outside edge " << i;
    EXPECT_EQ(s.L, l.emission());
    EXPECT_LT(dot(s.wi, n), 0.0f) << "a sample must see the emitting side";
    // The radiance NEE gets is the one a path hitting that point gets.
    EXPECT_EQ(light.L(n, Point2{0, 0}, -s.wi), s.L);
  } else {
    EXPECT_NEAR(length(s.pLight - l.center), l.radius, 1e-5f * (length(l.center) + l.radius));
    const bool inside = length(ref - l.center) <= l.radius;
    if (inside) {
      EXPECT_EQ(s.L, Color(0.0f)) << "the inside does not emit";
    } else {
      EXPECT_EQ(s.L, l.emission());
      EXPECT_LE(dot(s.wi, normalize(s.pLight - l.center)), 1e-3f)
          << "a sample from outside must be on the visible side";
    }
  }
}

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

TEST(LightSolidAngle, MeanInversePdfIsTheSubtendedSolidAngle) {
  struct Case {
    const char* name;
    LightDesc light;
    Vec3 ref;
    TriangleSampling mode;
  };
  const LightDesc sphere = sphereLight({0.3f, -0.2f, 0.5f}, 0.7f);
  const LightDesc xs = sphereLight({-3.75f, 0, 0}, 0.03333f);
  const std::vector<Case> cases = {
      {"triangle area near", bigTriangle(), kNear, TriangleSampling::Area},
      {"triangle area far", bigTriangle(), kFar, TriangleSampling::Area},
      {"triangle area grazing", bigTriangle(), kGrazing, TriangleSampling::Area},
      {"triangle spherical near", bigTriangle(), kNear, TriangleSampling::Spherical},
      {"triangle spherical far", bigTriangle(), kFar, TriangleSampling::Spherical},
      {"triangle spherical grazing", bigTriangle(), kGrazing, TriangleSampling::Spherical},
      {"sphere near", sphere, sphere.center + Vec3(0, 0, 1.5f * sphere.radius),
       TriangleSampling::Area},
      {"sphere far", sphere, sphere.center + Vec3(0, 50 * sphere.radius, 0),
       TriangleSampling::Area},
      {"sphere inside (4π)", sphere, sphere.center + Vec3(0.2f, -0.25f, 0.3f),
       TriangleSampling::Area},
      {"veach-mis xs sphere", xs, Vec3(2.25f, 8.0f, 0.0f), TriangleSampling::Area},
  };
  const double z = test::zThreshold(kAlpha, int(cases.size()));
  constexpr int kN = 200'000;
  for (const Case& c : cases) {
    const std::unique_ptr<Light> light = makeLight(c.light, c.mode);
    double sum = 0, sum2 = 0;
    for (int k = 0; k < kN; ++k) {
      RandomStream rs(31, 0, k);
      const std::optional<LightLiSample> s = light->sampleLi(at(c.ref), rs.get2D());
      const double x = s ? 1.0 / s->pdf : 0.0;
      sum += x;
      sum2 += x * x;
    }
    const double mean = sum / kN;
    const double sigma = std::sqrt(std::max(0.0, sum2 / kN - mean * mean) / (kN - 1));
    const double omega = c.light.shape == LightDesc::Shape::Triangle
                             ? triangleSolidAngle(c.light, c.ref)
                             : sphereSolidAngle(c.light, c.ref);
    // z·σ of the Monte Carlo estimate, plus 1e-5 relative for the float pdf: where 1/pdf is a
    // constant (spherical triangle, cone) σ is ~0 and only rounding is left.
    std::printf("[solid angle] %-28s E[1/pdf] = %.7g, Ω = %.7g, σ = %.3g\n", c.name, mean, omega,
                sigma);
    EXPECT_NEAR(mean, omega, z * sigma + 1e-5 * omega) << c.name;
  }
}

// ---- the environment ---------------------------------------------------------------------------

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

// ---- the render scene's lights -----------------------------------------------------------------

TEST(RenderSceneLights, OneLightPerEmissivePrimitiveTrianglesFirstThenTheEnvironment) {
  Scene scene;
  scene.materials.resize(3);
  scene.materials[1].emission = {1, 2, 3};
  scene.materials[2].emission = {0, 0, 0.5f};
  scene.mesh.positions = {{0, 0, 0}, {2, 0, 0}, {0, 3, 0}, {0, 0, 1}};
  scene.mesh.triangles = {{0, 1, 2}, {0, 1, 2}, {0, 2, 3}, {1, 2, 3}};
  scene.mesh.materialIds = {0, 1, 0, 2};
  scene.spheres = {{{5, 5, 5}, 0.5f, 2}, {{1, 1, 1}, 1.0f, 0}, {{-1, 0, 0}, 2.0f, 1}};
  scene.lights = {EnvironmentDesc{{0.1f, 0.2f, 0.3f}}};
  Settings settings;
  settings.width = settings.height = 8;
  const RenderScene rs(scene, settings);
  const LightList lights = rs.lights();
  ASSERT_EQ(lights.size(), 5u);
  for (uint32_t i = 0; i < lights.size(); ++i) EXPECT_EQ(lights[i]->index(), i);

  // Triangles 1 and 3, the emissive ones, in mesh order. The light has no accessor for its
  // corners: the solid angle it subtends (computed here independently, from the expected corners)
  // pins them down, and sampling from either side of it their order, i.e. the emitting side.
  struct Triangle {
    Vec3 p0, p1, p2;
    Color emission;
  };
  const Triangle triangles[] = {{{0, 0, 0}, {2, 0, 0}, {0, 3, 0}, {1, 2, 3}},
                                {{2, 0, 0}, {0, 3, 0}, {0, 0, 1}, {0, 0, 0.5f}}};
  for (int i = 0; i < 2; ++i) {
    const auto* light = dynamic_cast<const TriangleLight*>(lights[i]);
    ASSERT_NE(light, nullptr) << i;
    const Triangle& t = triangles[i];
    EXPECT_EQ(light->emission(), t.emission) << i;
    // Φ = π A Le: the power carries the area.
    EXPECT_FLOAT_EQ(light->power().z,
                    t.emission.z * kPi * 0.5f * length(cross(t.p1 - t.p0, t.p2 - t.p0)))
        << i;
    const Vec3 n = normalize(cross(t.p1 - t.p0, t.p2 - t.p0)), c = (t.p0 + t.p1 + t.p2) / 3.0f;
    for (const Vec3& ref : {c + n, c - 2.0f * n, Vec3(3, -1, 0.7f)}) {
      // Both in double from the same float corners: they differ by double rounding only.
      const double omega = solidAngle(toD3(t.p0), toD3(t.p1), toD3(t.p2), ref);
      EXPECT_NEAR(light->solidAngle(ref), omega, 1e-12 * omega) << i;
    }
    EXPECT_TRUE(light->sampleLi(at(c + n), {0.3f, 0.6f}).has_value()) << i;
    EXPECT_FALSE(light->sampleLi(at(c - n), {0.3f, 0.6f}).has_value()) << i;
  }

  // Spheres 0 and 2 (sphere 1 is not emissive): centre and radius through the samples, which lie
  // on the sphere, and their density, the cone's of that centre and radius.
  LightDesc spheres[] = {sphereLight({5, 5, 5}, 0.5f), sphereLight({-1, 0, 0}, 2.0f)};
  spheres[0].material.emission = {0, 0, 0.5f};
  spheres[1].material.emission = {1, 2, 3};
  for (int i = 0; i < 2; ++i) {
    const auto* light = dynamic_cast<const SphereLight*>(lights[2 + i]);
    ASSERT_NE(light, nullptr) << i;
    const LightDesc& s = spheres[i];
    EXPECT_EQ(light->emission(), s.emission()) << i;
    const Vec3 ref = s.center + Vec3(0, 0, 3 * s.radius);
    const double pdf = 1.0 / (2 * M_PI * sphereOneMinusCos(s, ref));
    for (int k = 0; k < 100; ++k) {
      RandomStream rng(28, i, k);
      const std::optional<LightLiSample> sample = light->sampleLi(at(ref), rng.get2D());
      ASSERT_TRUE(sample.has_value());
      EXPECT_NEAR(length(sample->pLight - s.center), s.radius,
                  1e-5f * (length(s.center) + s.radius));
      EXPECT_NEAR(sample->pdf, pdf, 1e-5 * pdf);
    }
  }
  // Φ = π · A · Le with A = 4πr²: π for sphere 0, 16π for sphere 2.
  EXPECT_FLOAT_EQ(lights[2]->power().z, 0.5f * kPi * kPi);
  EXPECT_FLOAT_EQ(lights[3]->power().y, 2 * kPi * 16 * kPi);

  // The hits know their light: a ray straight down onto the top of each sphere.
  const struct {
    Vec3 top;
    const Light* light;
  } rays[] = {{{5, 5, 5.5f}, lights[2]}, {{1, 1, 2}, nullptr}, {{-1, 0, 2}, lights[3]}};
  for (const auto& r : rays) {
    SurfaceInteraction hit;
    ASSERT_TRUE(rs.intersect(Ray{r.top + Vec3(0, 0, 5), Vec3(0, 0, -1)}, hit));
    EXPECT_NEAR(hit.p.z, r.top.z, 1e-5f * length(r.top)) << "not the top of the sphere";
    EXPECT_EQ(hit.areaLight, r.light);
  }

  // Last, the environment, the one infinite light. Its power is that of the scene's bounding
  // sphere bathed in Le, R being half the diagonal of the scene's box (render_scene.cpp):
  // [−3, 5.5] × [−2, 5.5] × [−2, 5.5], spheres included.
  const auto* env = dynamic_cast<const EnvironmentLight*>(lights[4]);
  ASSERT_NE(env, nullptr);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(lights[i]->type(), Light::Type::Area) << i;
  EXPECT_EQ(env->type(), Light::Type::Infinite);
  ASSERT_EQ(rs.infiniteLights().size(), 1u);
  EXPECT_EQ(rs.infiniteLights()[0], lights[4]);
  const float bound = 0.5f * length(Vec3(8.5f, 7.5f, 7.5f));
  EXPECT_FLOAT_EQ(env->power().z, 4 * kPi * kPi * bound * bound * 0.3f);
}

// An OBJ/MTL with thousands of Ke triangles: every emissive triangle is its own light, with its
// material's Ke, and the BVH over them has one leaf per light.
TEST(RenderSceneLights, ThousandsOfKeTrianglesFromAnObjAreThousandsOfLights) {
  constexpr int kTriangles = 3000;
  const std::string dir = test::makeTempDir();
  std::string obj = "mtllib lights.mtl\n", mtl;
  for (int i = 0; i < kTriangles; ++i) {
    const float x = float(i % 100), z = float(i / 100);
    obj += fmt::format("v {} 2 {}\nv {} 2 {}\nv {} 2 {}\n", x, z, x, z + 0.5f, x + 0.5f, z);
    if (i % 1000 == 0)
      mtl += fmt::format("newmtl ke{}\nKd 0 0 0\nKe {} 1 1\n", i / 1000, 1 + i / 1000);
    if (i % 1000 == 0) obj += fmt::format("usemtl ke{}\n", i / 1000);
    obj += fmt::format("f {} {} {}\n", 3 * i + 1, 3 * i + 2, 3 * i + 3);
  }
  test::writeFile(dir + "/lights.obj", obj);
  test::writeFile(dir + "/lights.mtl", mtl);
  test::writeFile(dir + "/scene.json", R"({"camera": {"type": "perspective", "position": [0, 0, 5],
    "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_y": 40}, "film": {"width": 4, "height": 4},
    "render": {"spp": 1, "max_depth": 1}, "shapes": [{"type": "obj", "file": "lights.obj"}]})");
  const Scene scene = loadSceneByPathOrName(dir + "/scene.json");
  Settings settings;
  settings.lightSelect = "bvh";
  const RenderScene rs(scene, settings);
  ASSERT_EQ(rs.lights().size(), size_t(kTriangles));
  for (int i = 0; i < kTriangles; ++i) {
    const auto* light = dynamic_cast<const TriangleLight*>(rs.lights()[i]);
    ASSERT_NE(light, nullptr);
    EXPECT_EQ(light->emission(), Color(float(1 + i / 1000), 1, 1)) << i;
  }
  const LightBvh bvh(rs.lights());
  EXPECT_EQ(bvh.nodeCount(), size_t(2 * kTriangles - 1));
}

// ---- light selection ---------------------------------------------------------------------------

// A light as a light sampler sees it: only its power and its index matter.
class PowerOnlyLight : public Light {
 public:
  PowerOnlyLight(const Color& power, uint32_t index) : Light(Type::Area, index), power_(power) {}
  std::optional<LightLiSample> sampleLi(const LightSampleContext&, Point2) const override {
    return std::nullopt;
  }
  float pdfLi(const LightSampleContext&, const Vec3&, const Vec3&) const override { return 0; }
  Color power() const override { return power_; }

 private:
  Color power_;
};

// Grey lights of the given powers (luminance = power), indexed 0, 1, … as a render scene's.
class LightSet {
 public:
  explicit LightSet(const std::vector<float>& powers) {
    lights_.reserve(powers.size());
    for (size_t i = 0; i < powers.size(); ++i) lights_.emplace_back(Color(powers[i]), uint32_t(i));
    for (const PowerOnlyLight& l : lights_) list_.push_back(&l);
  }
  LightSet(const LightSet&) = delete;
  LightSet& operator=(const LightSet&) = delete;

  LightList list() const { return list_; }
  uint32_t size() const { return uint32_t(lights_.size()); }
  const Light& operator[](uint32_t i) const { return lights_[i]; }

 private:
  std::vector<PowerOnlyLight> lights_;
  std::vector<const Light*> list_;
};

// Neither `uniform` nor `power` looks at the shading point.
const LightSampleContext kAnywhere{Vec3(0.0f), Vec3(0, 0, 1)};

// The light sample() draws from the 64-bit u, or UINT32_MAX if it draws none.
uint32_t pick(const LightSampler& ls, uint64_t u) {
  const std::optional<SampledLight> s = ls.sample(kAnywhere, u);
  return s ? s->light->index() : UINT32_MAX;
}

// The smallest u that sampleUniformIndex(u, m) maps to slot k: ⌈k · 2⁶⁴ / m⌉.
uint64_t firstBitsOfSlot(uint64_t k, uint64_t m) {
  return uint64_t(((static_cast<unsigned __int128>(k) << 64) + (m - 1)) / m);
}

// The slot table as sample() exposes it: the light drawn at each slot's first u. The u just
// below it must still draw the previous slot's light: the pick is exact at every boundary.
std::vector<uint32_t> slotTable(const LightSampler& ls, uint32_t slots) {
  std::vector<uint32_t> t(slots);
  for (uint32_t k = 0; k < slots; ++k) {
    const uint64_t first = firstBitsOfSlot(k, slots);
    t[k] = pick(ls, first);
    if (k > 0 && pick(ls, first - 1) != t[k - 1]) {
      ADD_FAILURE() << "slot " << k - 1 << " does not end at u = " << first - 1;
      break;
    }
  }
  return t;
}

// How many slots of the table each of the n lights owns; each must own one contiguous run.
std::vector<uint32_t> slotsPerLight(const std::vector<uint32_t>& table, uint32_t n) {
  std::vector<uint32_t> slots(n, 0);
  for (size_t k = 0; k < table.size(); ++k) {
    EXPECT_LT(table[k], n);
    if (table[k] >= n) break;
    if (k > 0) {
      EXPECT_GE(table[k], table[k - 1]) << "each light owns one contiguous run";
    }
    ++slots[table[k]];
  }
  return slots;
}

std::vector<double> pmfsOf(const LightSampler& ls, const LightSet& lights) {
  std::vector<double> pmf(lights.size());
  for (uint32_t i = 0; i < lights.size(); ++i) pmf[i] = ls.pmf(kAnywhere, lights[i]);
  return pmf;
}

// How often each of n lights is drawn by `draws` picks from full 64-bit u (RandomStream(seed,
// stream, k), as the renderer's light-pick dimension), checking that every pick reports pmf()'s
// probability.
std::vector<double> countPicks(const LightSampler& ls, uint32_t n, int draws, uint64_t seed,
                               uint64_t stream) {
  std::vector<double> count(n, 0);
  for (int k = 0; k < draws; ++k) {
    RandomStream rs(seed, stream, k);
    const std::optional<SampledLight> s = ls.sample(kAnywhere, rs.getBits());
    if (!s || s->light->index() >= n) {
      ADD_FAILURE() << "no pick, or one out of range";
      return count;
    }
    if (s->pmf != ls.pmf(kAnywhere, *s->light)) {
      ADD_FAILURE() << "sample() reports pmf " << s->pmf << " for light " << s->light->index()
                    << ", pmf() " << ls.pmf(kAnywhere, *s->light);
      return count;
    }
    count[s->light->index()] += 1;
  }
  return count;
}

// Pearson's χ² of pick counts against a pmf, pooled as the shared direction helper pools
// (smallest expectations first, until every cell expects at least 5); p-value from gammaQ.
double frequencyChi2PValue(const std::vector<double>& count, const std::vector<double>& pmf,
                           const char* name) {
  const double draws = std::accumulate(count.begin(), count.end(), 0.0);
  std::vector<uint32_t> order(pmf.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(),
                   [&](uint32_t a, uint32_t b) { return pmf[a] < pmf[b]; });
  double chi2 = 0, pooledExpected = 0, pooledObserved = 0;
  int cells = 0;
  auto addCell = [&] {
    const double d = pooledObserved - pooledExpected;
    chi2 += d * d / pooledExpected;
    ++cells;
    pooledExpected = pooledObserved = 0;
  };
  for (uint32_t i : order) {
    if (pmf[i] == 0) {
      if (count[i] > 0) ADD_FAILURE() << count[i] << " picks of light " << i << " with pmf 0";
      continue;
    }
    pooledExpected += draws * pmf[i];
    pooledObserved += count[i];
    if (pooledExpected >= 5) addCell();
  }
  if (pooledExpected > 0) addCell();
  const int dof = std::max(1, cells - 1);
  const double p = test::gammaQ(0.5 * dof, 0.5 * chi2);
  std::printf("[chi2] %-34s chi2 = %.2f, dof = %d, p = %.4g\n", name, chi2, dof, p);
  return p;
}

// χ² of 1e6 picks against pmf().
double pickChi2PValue(const LightSampler& ls, const LightSet& lights, const char* name) {
  return frequencyChi2PValue(countPicks(ls, lights.size(), 1'000'000, 41, 0), pmfsOf(ls, lights),
                             name);
}

TEST(LightSampler, PowerArrayHasExactSlotsAndMatchingFrequencies) {
  // Importances: one light of 10, 99 of 1, one of 1e-9 and one black light (both get 1 slot).
  std::vector<float> powers = {10.0f};
  powers.insert(powers.end(), 99, 1.0f);
  powers.push_back(1e-9f);
  powers.push_back(0.0f);
  const LightSet lights(powers);
  const uint32_t n = lights.size();
  const uint32_t m = LightArray::kSlotsPerLight * n;
  const LightArray ls(lights.list());
  ASSERT_TRUE(ls.sample(kAnywhere, 0).has_value());

  const std::vector<uint32_t> table = slotTable(ls, m);
  const std::vector<uint32_t> slots = slotsPerLight(table, n);
  double pmfSum = 0;
  for (uint32_t i = 0; i < n; ++i) {
    const float pmf = ls.pmf(kAnywhere, lights[i]);
    EXPECT_GE(slots[i], 1u);
    EXPECT_EQ(ls.slotCount(i), slots[i]) << i;
    EXPECT_EQ(pmf, float(slots[i]) / float(m)) << i;
    EXPECT_GE(pmf, 1.0f / float(m)) << i;
    pmfSum += pmf;
  }
  EXPECT_NEAR(pmfSum, 1.0, 1e-6);
  EXPECT_EQ(std::accumulate(slots.begin(), slots.end(), 0u), m);
  EXPECT_EQ(slots[n - 2], 1u);
  EXPECT_EQ(slots[n - 1], 1u);

  // Largest remainder: the lights with importance share the M − 2 slots left by the two 1-slot
  // lights, each within one slot of its quota; the bright one gets ~10× a dim one's.
  const double quotaBig = (m - 2) * 10.0 / 109.0, quotaDim = (m - 2) * 1.0 / 109.0;
  EXPECT_LT(std::fabs(slots[0] - quotaBig), 1.0);
  for (uint32_t i = 1; i < 100; ++i) EXPECT_LT(std::fabs(slots[i] - quotaDim), 1.0) << i;
  const double ratio = double(slots[0]) / slots[1];
  EXPECT_GE(ratio, (quotaBig - 1) / (quotaDim + 1));
  EXPECT_LE(ratio, (quotaBig + 1) / (quotaDim - 1));
  std::printf("[light array] M = %u, bright light %u slots, dim lights %u/%u slots\n", m, slots[0],
              slots[1], slots[99]);

  EXPECT_GE(pickChi2PValue(ls, lights, "light array power picks"), kCaseAlpha);
  EXPECT_EQ(ls.pmf(kAnywhere, PowerOnlyLight(Color(1.0f), n)), 0.0f) << "not one of its lights";
}

TEST(LightSampler, TenTimesTheImportanceGetsAboutTenTimesTheSlots) {
  const LightSet lights({10.0f, 1.0f});
  const LightArray ls(lights.list());
  const float m = float(2 * LightArray::kSlotsPerLight);
  // Quotas 29.09 and 2.91 of 32 slots: 29 and 3.
  EXPECT_EQ(ls.pmf(kAnywhere, lights[0]) * m, 29.0f);
  EXPECT_EQ(ls.pmf(kAnywhere, lights[1]) * m, 3.0f);
}

TEST(LightSampler, UniformIsOneOverN) {
  std::vector<float> powers;
  for (int i = 0; i < 7; ++i) powers.push_back(float((i + 1) * i));
  const LightSet lights(powers);
  const UniformLightSampler ls(lights.list());
  for (uint32_t i = 0; i < 7; ++i) EXPECT_EQ(ls.pmf(kAnywhere, lights[i]), 1.0f / 7.0f);
  EXPECT_GE(pickChi2PValue(ls, lights, "light array uniform picks"), kCaseAlpha);
  EXPECT_EQ(pick(ls, 0), 0u);
  EXPECT_EQ(pick(ls, UINT64_MAX), 6u);
}

TEST(LightSampler, AllImportancesZeroFallsBackToUniform) {
  const LightSet lights(std::vector<float>(5, 0.0f));
  const LightArray ls(lights.list());
  for (uint32_t i = 0; i < 5; ++i) EXPECT_EQ(ls.pmf(kAnywhere, lights[i]), 1.0f / 5.0f);
  const std::vector<uint32_t> table = slotTable(ls, 80);
  for (uint32_t k = 0; k < 80; ++k) EXPECT_EQ(table[k], k / 16);
}

TEST(LightSampler, EmptyLightList) {
  for (const LightSamplerInfo& info : lightSamplerInfos()) {
    const std::unique_ptr<LightSampler> ls = info.make({});
    EXPECT_FALSE(ls->sample(kAnywhere, 0).has_value()) << info.name;
    EXPECT_FALSE(ls->sample(kAnywhere, UINT64_MAX).has_value()) << info.name;
    EXPECT_EQ(ls->pmf(kAnywhere, PowerOnlyLight(Color(1.0f), 0)), 0.0f) << info.name;
  }
}

TEST(LightSampler, RegistryMakesEachKindByName) {
  const LightSet lights({1.0f, 2.0f});
  ASSERT_NE(findLightSampler("power"), nullptr);
  ASSERT_NE(findLightSampler("uniform"), nullptr);
  EXPECT_EQ(findLightSampler("no-such-sampler"), nullptr);
  const std::unique_ptr<LightSampler> power = findLightSampler("power")->make(lights.list());
  const std::unique_ptr<LightSampler> uniform = findLightSampler("uniform")->make(lights.list());
  EXPECT_NE(dynamic_cast<const LightArray*>(power.get()), nullptr);
  EXPECT_NE(dynamic_cast<const UniformLightSampler*>(uniform.get()), nullptr);
  EXPECT_EQ(lightSamplerInfos().front().name, Settings{}.lightSelect) << "the default comes first";
}

// 10⁵ lights with powers spread evenly in log over six decades, 10^(6k/N). Σ Φ ≈ N · 10⁶ /
// (6 ln 10), so every light below ~4.7e3 (61 % of them) is worth less than one of the M = 16 N
// slots and gets the minimum, one; the brightest gets ≈ 214.
constexpr uint32_t kManyLights = 100'000;
// 4e6 picks: ≈ 2.5 per one-slot light (pooled in pairs), 40 per light under `uniform`.
constexpr int kManyDraws = 4'000'000;

const LightSet& manyLights() {
  static const LightSet lights([] {
    std::vector<float> powers(kManyLights);
    for (uint32_t k = 0; k < kManyLights; ++k)
      powers[k] = float(std::pow(10.0, 6.0 * k / kManyLights));
    return powers;
  }());
  return lights;
}

TEST(LightSampler, ManyLightsOverSixDecadesArePickedAsTheirPmf) {
  const LightSet& lights = manyLights();
  const uint32_t n = lights.size();
  // Each float pmf is within 2⁻²⁴ (relative) of its exact value, and those sum to 1; summing in
  // double adds at most (n − 1) · 2⁻⁵³.
  const double sumTolerance = 0x1p-24 + (n - 1) * 0x1p-53;
  const char* names[] = {"uniform", "power"};
  for (uint64_t stream = 0; stream < 2; ++stream) {
    const std::unique_ptr<LightSampler> ls = findLightSampler(names[stream])->make(lights.list());
    const std::vector<double> pmf = pmfsOf(*ls, lights);
    EXPECT_NEAR(std::accumulate(pmf.begin(), pmf.end(), 0.0), 1.0, sumTolerance) << names[stream];
    const std::string label = std::string("1e5 lights, ") + names[stream] + " picks";
    EXPECT_GE(frequencyChi2PValue(countPicks(*ls, n, kManyDraws, 42, stream), pmf, label.c_str()),
              kCaseAlpha)
        << names[stream];
  }
}

TEST(LightSampler, ManyLightsPowerPmfIsSlotsOverM) {
  const LightSet& lights = manyLights();
  const uint32_t n = lights.size();
  const uint32_t m = LightArray::kSlotsPerLight * n;
  const LightArray ls(lights.list());
  uint64_t total = 0;
  uint32_t oneSlot = 0, mismatches = 0;
  for (uint32_t i = 0; i < n; ++i) {
    total += ls.slotCount(i);
    oneSlot += ls.slotCount(i) == 1;
    EXPECT_GE(ls.slotCount(i), 1u) << i;
    mismatches += ls.pmf(kAnywhere, lights[i]) != float(ls.slotCount(i)) / float(m);
  }
  EXPECT_EQ(total, m);
  EXPECT_EQ(mismatches, 0u) << "pmf ≠ slotCount / M";
  // The dimmest light, 10⁻⁶ of the brightest, owns exactly one slot: probability 1/M, exactly.
  ASSERT_EQ(ls.slotCount(0), 1u);
  EXPECT_EQ(ls.pmf(kAnywhere, lights[0]), 1.0f / float(m));
  std::printf("[light array] 1e5 lights: M = %u, %u with one slot, the brightest %u slots\n", m,
              oneSlot, ls.slotCount(n - 1));
}

// The pick is exact: with u at the exact slot boundaries, ⌈k · 2⁶⁴ / M⌉, every slot is drawn by
// its own first u (and its last, the next boundary − 1), so the slot table read off the
// boundaries holds each light exactly slotCount times; u = 2⁶⁴ − 1 draws the last slot.
TEST(LightSampler, BoundaryBitsDrawExactlyTheirSlots) {
  const LightSet& lights = manyLights();
  const uint32_t n = lights.size();
  const uint32_t m = LightArray::kSlotsPerLight * n;
  const LightArray ls(lights.list());
  const std::vector<uint32_t> table = slotTable(ls, m);
  const std::vector<uint32_t> slots = slotsPerLight(table, n);
  uint32_t mismatches = 0;
  for (uint32_t i = 0; i < n; ++i) mismatches += slots[i] != ls.slotCount(i);
  EXPECT_EQ(mismatches, 0u) << "slots drawn by boundary u ≠ slotCount";
  EXPECT_EQ(pick(ls, 0), 0u);
  EXPECT_EQ(pick(ls, UINT64_MAX), table[m - 1]);
  EXPECT_EQ(pick(ls, UINT64_MAX), n - 1);

  // Uniform selection is the same map with one slot per light.
  const UniformLightSampler uniform(lights.list());
  const std::vector<uint32_t> uniformTable = slotTable(uniform, n);
  mismatches = 0;
  for (uint32_t i = 0; i < n; ++i) mismatches += uniformTable[i] != i;
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(pick(uniform, UINT64_MAX), n - 1);
}

// The frequency test must be able to fail: the power picks of ManyLightsOverSixDecades… against
// their pmf off by ±3 % on alternate lights (renormalised). The wrong pmf raises the statistic by
// λ ≈ draws · δ² ≈ 3600 (a little less where pooling pairs a +δ with a −δ light) over ~6·10⁴
// degrees of freedom, σ ≈ 350: the critical value at kCaseAlpha lies ≈ 3.3 σ ≈ 1150 above the
// mean, more than 6 σ short of where the wrong pmf puts it. An error on one light alone is far
// below the test's resolution — 1 % of the brightest light's ≈ 535 expected picks is 5, against
// a standard deviation of 23 — which is what the exact checks above are for.
TEST(LightSampler, FrequencyTestRejectsAPmfOffByThreePercent) {
  const LightSet& lights = manyLights();
  const LightArray ls(lights.list());
  std::vector<double> pmf = pmfsOf(ls, lights);
  constexpr double kDelta = 0.03;
  double sum = 0;
  for (uint32_t i = 0; i < pmf.size(); ++i) {
    pmf[i] *= i % 2 ? 1 + kDelta : 1 - kDelta;
    sum += pmf[i];
  }
  for (double& p : pmf) p /= sum;
  const double p = frequencyChi2PValue(countPicks(ls, lights.size(), kManyDraws, 42, 1), pmf,
                                       "wrong pmf (±3 %), must fail");
  EXPECT_LT(p, kCaseAlpha);
}

// ---- the light BVH ------------------------------------------------------------------------------

// many-lights:200 under a sky, with a light BVH: 200 quads (400 triangle lights) of powers over
// three decades, facing down, sideways and up, some in an open box, plus the environment.
struct BvhScene {
  BvhScene() : rs(makeScene(), makeSettings()) {}
  static Scene makeScene() {
    Scene scene = loadSceneByPathOrName("many-lights:200");
    scene.lights = {EnvironmentDesc{Color(0.2f)}};
    return scene;
  }
  static Settings makeSettings() {
    Settings s;
    s.lightSelect = "bvh";
    return s;
  }
  // Shading points across the room, with normals in every direction; every other one glossy (a
  // sharp or a rough GGX lobe about a random mirror direction), which the BVH weighs by.
  static std::vector<LightSampleContext> contexts() {
    std::vector<LightSampleContext> out;
    RandomStream r(5, 0, 0);
    for (int i = 0; i < 12; ++i) {
      const Vec3 p(-2.8f + 5.6f * r.get1D(), 0.05f + 2.9f * r.get1D(), -1.9f + 4.6f * r.get1D());
      out.push_back({p, sampleUniformSphere(r.get2D()), 0});
      if (i % 2 == 1)
        out.back().lobe = {sampleUniformSphere(r.get2D()), i % 4 == 1 ? 0.005f : 0.1f};
    }
    out.push_back({{1.2f, 0.05f, -0.8f}, {0, 1, 0}, 0});   // inside the open box, on its floor
    out.push_back({{0.0f, 2.995f, 0.0f}, {0, -1, 0}, 0});  // on the ceiling, among its lights
    return out;
  }
  RenderScene rs;
};

// A node's bound is looser than its children's, so a walk can reach a node whose children both have
// importance 0 (every light below is culled: none can contribute); that pick fails. So the pmfs sum
// to 1 − P(no pick), and the counts are tested with "no pick" as one more outcome.
TEST(LightBvh, PmfsAndNoPickSumToOneAndPicksFollowThemAtEveryShadingPoint) {
  const BvhScene scene;
  const LightSampler& bvh = scene.rs.lightSampler();
  const LightList lights = scene.rs.lights();
  const auto contexts = BvhScene::contexts();
  const double alpha = test::sidakAlpha(0.01, int(contexts.size()));
  int rejectedWrong = 0, glossy = 0, rejectedLobeless = 0;
  double noPick = 0;
  for (const LightSampleContext& ctx : contexts) {
    std::vector<double> pmf(lights.size() + 1), uniform(lights.size() + 1);
    double sum = 0;
    for (const Light* l : lights) sum += pmf[l->index()] = bvh.pmf(ctx, *l);
    EXPECT_LE(sum, 1 + 1e-5);
    pmf.back() = std::max(0.0, 1 - sum);  // "no pick"
    for (size_t i = 0; i < lights.size(); ++i) uniform[i] = sum / lights.size();
    uniform.back() = pmf.back();
    std::vector<double> count(lights.size() + 1, 0);
    for (int k = 0; k < 200'000; ++k) {
      RandomStream rs(77, k, 0);
      const std::optional<SampledLight> s = bvh.sample(ctx, rs.getBits());
      if (!s) {
        count.back() += 1;
        continue;
      }
      // The probability of the pick is the product of the branch probabilities taken, and pmf()
      // replays it to the bit.
      ASSERT_EQ(s->pmf, bvh.pmf(ctx, *s->light));
      count[s->light->index()] += 1;
    }
    EXPECT_GT(frequencyChi2PValue(count, pmf, "bvh"), alpha);
    noPick = std::max(noPick, pmf.back());
    rejectedWrong += frequencyChi2PValue(count, uniform, "bvh against uniform (wrong)") < alpha;
    if (ctx.lobe.alpha > 0) {  // wrong twin: the pmf of a BVH that forgets the lobe
      LightSampleContext lobeless = ctx;
      lobeless.lobe = {};
      std::vector<double> wrong(lights.size() + 1);
      double wrongSum = 0;
      for (const Light* l : lights) wrongSum += wrong[l->index()] = bvh.pmf(lobeless, *l);
      wrong.back() = std::max(0.0, 1 - wrongSum);
      ++glossy;
      rejectedLobeless += frequencyChi2PValue(count, wrong, "bvh without the lobe (wrong)") < alpha;
    }
  }
  EXPECT_EQ(rejectedWrong, int(contexts.size())) << "the test must tell the BVH from uniform";
  EXPECT_EQ(rejectedLobeless, glossy) << "the test must see the glossy lobe";
  RecordProperty("worst_no_pick_probability", std::to_string(noPick));
}

// The importance is a bound: a light that can light the shading point (one of 64 points sampled on
// it sends radiance there, |cos| at the receiver > 0) never gets pmf 0.
TEST(LightBvh, NoLightThatCanContributeHasProbabilityZero) {
  const BvhScene scene;
  int lit = 0, culled = 0;
  for (const LightSampleContext& ctx : BvhScene::contexts())
    for (const Light* l : scene.rs.lights()) {
      bool contributes = false;
      for (int k = 0; k < 64 && !contributes; ++k) {
        RandomStream r(3, k, l->index());
        const std::optional<LightLiSample> s = l->sampleLi(ctx, r.get2D());
        contributes = s && !isBlack(s->L) && std::fabs(dot(s->wi, ctx.n)) > 0;
      }
      const float pmf = scene.rs.lightSampler().pmf(ctx, *l);
      if (contributes) {
        ++lit;
        EXPECT_GT(pmf, 0.0f) << "light " << l->index();
      } else {
        culled += pmf == 0;
      }
    }
  EXPECT_GT(lit, 1000);
  EXPECT_GT(culled, 0) << "the BVH culls lights that face away";
}

}  // namespace
}  // namespace strata
