// What the light tests know about a light independently of the light classes — its shape,
// geometry and emission, and exact (double) ray hits and solid angles from them — and the χ²
// wrappers they share: the pdf averaged over the χ² helper's sub-cells where a silhouette crosses
// them, and the pick-frequency test of a light sampler's counts against its pmf. Used by
// lights/*_test.cpp and render/render_scene_test.cpp.
#pragma once

#include <array>
#include <functional>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "strata/lights/light.h"
#include "strata/lights/triangle_light.h"
#include "strata/materials/material.h"
#include "tests/support/chi2.h"

namespace strata::test {

// A test file's χ² cases, listed by name: the list's length is the Šidák count, so the file's
// cases together raise a false alarm at rate α, and a case missing from the list fails its test
// (none can run outside the budget).
class Chi2Budget {
 public:
  Chi2Budget(double alpha, std::initializer_list<std::string_view> cases);
  // The per-case α, for a listed case; a test failure for one that is not.
  double caseAlpha(std::string_view name) const;
  // The per-case α a deliberately wrong twin must fall below.
  double perCase() const { return perCase_; }
  int size() const { return int(cases_.size()); }

 private:
  std::vector<std::string_view> cases_;
  double perCase_;
};

// ---- lights and an independent, analytic way to find them along a direction -----------------

// The light under test is built from this by makeLight(); that light points at `material`, so the
// description must outlive it.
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
std::unique_ptr<Light> makeLight(const LightDesc& d, TriangleSampling mode);

inline constexpr std::array<TriangleSampling, 2> kTriangleModes = {TriangleSampling::Area,
                                                                   TriangleSampling::Spherical};

// Area lights read only the position of a shading context (the shading normal matters to the
// environment light alone), and these tests' shading points are points in space.
LightSampleContext at(const Vec3& ref);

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
Vec3 toWorld(double x, double y, double z);

// Corners (−1, −1), (1, −1), (0, 1) in (x, z) of the canonical plane y = 0: area 2, size ~2,
// counter-clockwise seen from −y.
LightDesc bigTriangle();
LightDesc triangleLight(Vec3 p0, Vec3 p1, Vec3 p2);
LightDesc sphereLight(Vec3 center, float radius);
Vec3 triangleNormal(const LightDesc& l);

// Ray/triangle (Möller–Trumbore) in double: distance along unit w, or nullopt on a miss.
std::optional<double> hitTriangle(const LightDesc& l, const Vec3& o, const Vec3& w);
// Ray/sphere in double: the first intersection in front of o (the exit point from inside).
std::optional<double> hitSphere(const LightDesc& l, const Vec3& o, const Vec3& w);
// Where the ray from o along unit w meets the light, or nullopt on a miss.
std::optional<Vec3> pointOnLight(const LightDesc& l, const Vec3& o, const Vec3& w);
// The density the light claims for direction w from ref: 0 where w misses the light. pdfLi gets
// the point the ray found, as the integrator passes it the point Embree found.
double pdfAlong(const LightDesc& l, const Light& light, const Vec3& ref, const Vec3& w);

// Solid angle of the triangle (a, b, c) at ref, Van Oosterom & Strackee with unit vectors, in
// double (written independently of triangle_light.cpp's version).
using D3 = std::array<double, 3>;
D3 toD3(const Vec3& v);
double solidAngle(const D3& p0, const D3& p1, const D3& p2, const Vec3& ref);
double triangleSolidAngle(const LightDesc& l, const Vec3& ref);
// 1 − cos θ_max of the cone a sphere subtends from outside, in double without cancellation.
double sphereOneMinusCos(const LightDesc& l, const Vec3& ref);
// 4π from inside.
double sphereSolidAngle(const LightDesc& l, const Vec3& ref);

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
// SubcellAveragedPdf, called at a sub-cell midpoint, returns the pdf AVERAGED over that sub-cell
// instead, so that the helper's sum is the integral. Where the light's silhouette may cross a cell
// — the midpoint is within the cell's angular radius (× 1.5) of an edge arc of the triangle, or of
// the rim of a sphere's cone, a bound rather than a probe — the cell is split in four,
// recursively, down to 1/1024 of a sub-cell; elsewhere the pdf is smooth, cells are split (down to
// 1/64) while it varies by more than 2 % over a cell's corners, and each is integrated by (2 ·
// midpoint + mean of the corners) / 3, exact for quadratics. The χ² statistic itself is the shared
// helper's.
struct Silhouette {
  struct Arc {
    Vec3 a, b, n;  // unit end points and the unit normal of their great circle
  };
  std::vector<Arc> arcs;  // a triangle's edges as seen from ref
  bool cone = false;      // a sphere seen from outside: the rim of its cone
  Vec3 axis;
  double cosMax = 0;
};

Silhouette silhouetteOf(const LightDesc& l, const Vec3& ref);

class SubcellAveragedPdf {
 public:
  SubcellAveragedPdf(std::function<double(const Vec3&)> pdf, const Chi2Options& o, Silhouette sil);
  double operator()(const Vec3& w) const;

 private:
  static constexpr int kMaxDepth = 10;      // 1/1024 of a sub-cell, at the silhouette
  static constexpr int kMaxSteepDepth = 6;  // 1/64, where the pdf is merely steep

  double average(double z0, double z1, double p0, double p1, int depth, double mid) const;
  bool mayCrossSilhouette(double z0, double z1, double p0, double p1) const;
  static double phiOf(const Vec3& w);
  static Vec3 direction(double z, double phi);

  std::function<double(const Vec3&)> pdf_;
  double dz_, dphi_;
  Silhouette sil_;
};

// The default 20 × 40 bins, for lights that subtend a large solid angle. Resolution 16 suffices:
// SubcellAveragedPdf refines where the pdf has edges or is steep.
Chi2Options coarseBins();
// Bins for lights subtending ~0.02–0.06 sr: equal-area cells of 4.2e-4 sr (~0.02 × 0.021 rad at
// the equator; these lights sit at 40–45° latitude), so the light covers ~100–200 cells instead of
// 1–4 of the default 20 × 40.
Chi2Options fineBins();

// The directions sampleLi draws from ctx, as the χ² helper takes a sampler.
std::function<std::optional<Vec3>(Point2)> directionsOf(const Light& light,
                                                        const LightSampleContext& ctx);

// The χ² test of the light made from `l` with `mode`, seen from ref (printed as `name`).
Chi2Result runChi2(const char* name, const LightDesc& l, const Vec3& ref, TriangleSampling mode,
                   const Chi2Options& o = {}, bool averageSubcells = true);

// Passes at the case's α, and — every sample from a front-facing point succeeding — the pdf
// integrates to 1.
void expectChi2Passes(const char* name, const Chi2Result& r, double caseAlpha);
void expectChi2Passes(const char* name, const LightDesc& l, const Vec3& ref, TriangleSampling mode,
                      double caseAlpha, const Chi2Options& o = {}, bool averageSubcells = true);

// ---- each sample against pdfLi() and the light's geometry; E[1/pdf] = Ω ---------------------

// The sample's density is pdfLi's, wi points at pLight, pLight lies on the light's visible side
// and carries its emission (and, for a triangle, the radiance a path hitting it gets).
void expectSampleConsistent(const LightDesc& l, const Light& light, const Vec3& ref,
                            const LightLiSample& s);

struct SolidAngleCase {
  const char* name;
  LightDesc light;
  Vec3 ref;
  TriangleSampling mode;
};
// The mean of 1/pdf over 2·10⁵ samples is the solid angle the light subtends, within the z
// threshold of false-alarm rate `alpha` Šidák-split over the cases.
void expectMeanInversePdfIsTheSolidAngle(const std::vector<SolidAngleCase>& cases, double alpha);

// ---- light selection: pick frequencies against a pmf ----------------------------------------

// Pearson's χ² of pick counts against a pmf, pooled as the shared direction helper pools
// (smallest expectations first, until every cell expects at least 5); p-value from gammaQ. A pick
// of a light whose pmf is 0 is a test failure.
double frequencyChi2PValue(const std::vector<double>& count, const std::vector<double>& pmf,
                           const char* name);

}  // namespace strata::test
