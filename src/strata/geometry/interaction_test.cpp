// Surface interactions: interpolated shading normals and texture coordinates, a triangle's ∂p/∂u
// and ∂p/∂v, and the geometric normal's orientation (the emitting side) left alone by shading
// normals.
#include "strata/geometry/interaction.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace strata {
namespace {

Scene oneTriangle() {
  Scene scene;
  scene.materials.push_back(Material{});
  TriangleMesh& mesh = scene.mesh;
  mesh.positions = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}};  // counter-clockwise seen from +z
  mesh.triangles = {{0, 1, 2}};
  mesh.materialIds = {0};
  return scene;
}

TEST(Interaction, InterpolatesNormalsAndUvs) {
  Scene scene = oneTriangle();
  scene.mesh.normals = {normalize(Vec3(0, 0, 1)), normalize(Vec3(1, 0, 1)),
                        normalize(Vec3(0, 1, 1))};
  scene.mesh.normalIndices = {{0, 1, 2}};
  scene.mesh.uvs = {{0, 0}, {4, 0}, {0, 1}};
  scene.mesh.uvIndices = {{0, 1, 2}};
  const Ray ray{{0.5f, 0.5f, 1}, {0, 0, -1}};
  const SurfaceInteraction s =
      makeSurfaceInteraction(scene, ray, Hit{1, Shape::Triangle, 0, 0.25f, 0.25f});
  EXPECT_EQ(s.p, Vec3(0.5f, 0.5f, 0));
  EXPECT_EQ(s.ng, Vec3(0, 0, 1));
  EXPECT_TRUE(s.frontFace);
  const Vec3 n = normalize(scene.mesh.normals[0] * 0.5f + scene.mesh.normals[1] * 0.25f +
                           scene.mesh.normals[2] * 0.25f);
  EXPECT_NEAR(length(s.ns - n), 0, 1e-6);
  EXPECT_FLOAT_EQ(s.uv.set[0].x, 1.0f);  // 4 · 0.25
  EXPECT_FLOAT_EQ(s.uv.set[0].y, 0.25f);
  EXPECT_EQ(s.material, &scene.materials[0]);
}

TEST(Interaction, TangentsFromUvs) {
  const std::array<Vec3, 3> p = {Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 0)};
  // u runs along p0 → p1 at 4 uv units per 2 length units, v along p0 → p2 at 1 per 2.
  const TriangleTangents t = triangleTangents(p, {Point2{0, 0}, Point2{4, 0}, Point2{0, 1}});
  EXPECT_TRUE(t.fromUvs);
  EXPECT_NEAR(length(t.dpdu - Vec3(0.5f, 0, 0)), 0, 1e-6);
  EXPECT_NEAR(length(t.dpdv - Vec3(0, 2, 0)), 0, 1e-6);
  // Degenerate uvs: some unit vector in the plane, no ∂p/∂v.
  const TriangleTangents flat = triangleTangents(p, {Point2{1, 1}, Point2{1, 1}, Point2{1, 1}});
  EXPECT_FALSE(flat.fromUvs);
  EXPECT_NEAR(length(flat.dpdu), 1, 1e-6);
  EXPECT_NEAR(flat.dpdu.z, 0, 1e-6);
  EXPECT_EQ(flat.dpdv, Vec3(0.0f));
}

TEST(Interaction, ShadingNormalsAreTurnedToTheGeometricSide) {
  Scene scene = oneTriangle();
  scene.mesh.normals = {Vec3(0, 0, -1)};  // authored facing the other way
  scene.mesh.normalIndices = {{0, 0, 0}};
  const Ray fromBelow{{0.5f, 0.5f, -1}, {0, 0, 1}};
  const SurfaceInteraction s =
      makeSurfaceInteraction(scene, fromBelow, Hit{1, Shape::Triangle, 0, 0.25f, 0.25f});
  EXPECT_EQ(s.ng, Vec3(0, 0, 1));  // the winding still decides the emitting side
  EXPECT_EQ(s.ns, Vec3(0, 0, 1));
  EXPECT_FALSE(s.frontFace);
}

TEST(Interaction, WithoutVertexDataShadingIsFlatAndUvIsBarycentric) {
  const Scene scene = oneTriangle();
  const Ray ray{{0.5f, 0.5f, 1}, {0, 0, -1}};
  const SurfaceInteraction s =
      makeSurfaceInteraction(scene, ray, Hit{1, Shape::Triangle, 0, 0.25f, 0.5f});
  EXPECT_EQ(s.ns, s.ng);
  EXPECT_FLOAT_EQ(s.uv.set[0].x, 0.75f);  // b1 + b2 (pbrt's default parameterisation)
  EXPECT_FLOAT_EQ(s.uv.set[0].y, 0.5f);
}

TEST(Interaction, SphereParameterisation) {
  Scene scene;
  scene.materials.push_back(Material{});
  scene.spheres.push_back({{1, 2, 3}, 2, 0});
  const Ray ray{{1, 6, 3 + 2 * std::sqrt(0.5f)}, normalize(Vec3(0, -1, 0))};  // hits near +y
  const float t = 4 - std::sqrt(2.0f);
  const SurfaceInteraction s = makeSurfaceInteraction(scene, ray, Hit{t, Shape::Sphere, 0, 0, 0});
  EXPECT_NEAR(length(s.p - Vec3(1, 2, 3)), 2, 1e-5);
  EXPECT_NEAR(s.uv.set[0].x, 0.25f, 1e-6);  // φ = 90°: the +y side
  EXPECT_NEAR(s.uv.set[0].y, 0.25f, 1e-5);  // θ = 45° from +z
}

// How many (shading normal, view) pairs `normalFor` leaves with a mirror reflection the light-leak
// rule drops (below the geometric surface, or below the shading hemisphere of the normal given),
// a normal off g's side, or a changed normal where the reflection already cleared the surface.
// The grid: shading normals tilted 0°–88° from g, views 0.5°–89° above the surface, all azimuths.
int invalidReflections(
    const std::function<Vec3(const Vec3&, const Vec3&, const Vec3&)>& normalFor) {
  const Vec3 g(0, 0, 1);
  int invalid = 0;
  auto unit = [](float elevationDegrees, float azimuthDegrees) {
    const float e = elevationDegrees * kPi / 180, a = azimuthDegrees * kPi / 180;
    return Vec3(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
  };
  for (float tilt = 0; tilt <= 88; tilt += 8)
    for (float nAzimuth = 0; nAzimuth < 360; nAzimuth += 45)
      for (float elevation : {0.5f, 2.0f, 5.0f, 10.0f, 30.0f, 60.0f, 89.0f})
        for (float oAzimuth = 0; oAzimuth < 360; oAzimuth += 15) {
          const Vec3 n = unit(90 - tilt, nAzimuth), wo = unit(elevation, oAzimuth);
          const Vec3 bent = normalFor(g, n, wo);
          const Vec3 r = bent * (2 * dot(bent, wo)) - wo;
          const bool clearedBefore =
              dot(n * (2 * dot(n, wo)) - wo, g) >= std::min(0.01f, 0.9f * wo.z);
          if (!(dot(r, g) > 0 && dot(r, bent) > 0 && dot(bent, g) > 0) ||
              (clearedBefore && bent != n))
            ++invalid;
        }
  return invalid;
}

// validReflectionNormal keeps every mirror reflection on the grid; its twin, the shading normal
// unchanged (what the leak rule then discards: the black rims), is rejected.
TEST(Interaction, BentShadingNormalsReflectEveryViewAboveTheSurface) {
  EXPECT_EQ(invalidReflections(validReflectionNormal), 0);
  EXPECT_GT(invalidReflections([](const Vec3&, const Vec3& n, const Vec3&) { return n; }), 100);
}

// The bend is continuous: a normal whose reflection barely misses the height t is barely moved.
TEST(Interaction, BentShadingNormalsAreContinuousAtTheThreshold) {
  const Vec3 g(0, 0, 1), wo = normalize(Vec3(-1, 0, 0.2f));
  // The tilt (about y) where the reflection's height crosses t: r·g = 2 (n·wo) n_z − wo_z.
  const float t = std::min(0.01f, 0.9f * wo.z);
  float lo = 0, hi = 1.5f;  // r·g decreases with the tilt towards +x here
  auto height = [&](float a) {
    const Vec3 n(std::sin(a), 0, std::cos(a));
    return dot(n * (2 * dot(n, wo)) - wo, g);
  };
  for (int i = 0; i < 60; ++i) ((height(0.5f * (lo + hi)) > t) ? lo : hi) = 0.5f * (lo + hi);
  const Vec3 past(std::sin(hi + 1e-4f), 0, std::cos(hi + 1e-4f));
  EXPECT_LT(length(validReflectionNormal(g, past, wo) - past), 1e-3f);
}

}  // namespace
}  // namespace strata
