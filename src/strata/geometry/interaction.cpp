#include "strata/geometry/interaction.h"

#include <limits>

namespace strata {

namespace {
// γ(n) of Higham's error analysis, as in pbrt-v4 §6.8: the bound on n rounded float operations.
constexpr float gamma(int n) {
  constexpr float eps = std::numeric_limits<float>::epsilon() * 0.5f;
  return (n * eps) / (1 - n * eps);
}
// pbrt-v4 bounds barycentric interpolation by γ(7)·Σ|bᵢ pᵢ| and a re-projected sphere point by
// γ(5)·|p|; Embree's barycentrics are not computed watertight, so we allow 4× that (tested in
// accel_test.cpp at scene scales from 1e-3 to 1e5).
constexpr float kTriangleErrorScale = 4.0f * gamma(7);
constexpr float kSphereErrorScale = 4.0f * gamma(5);
}  // namespace

SurfaceHit makeSurfaceHit(const Scene& scene, const Ray& ray, const Hit& hit) {
  SurfaceHit s;
  s.primitive = hit.primitive;
  s.materialId = scene.materialOf(hit.primitive);
  if (scene.isSphere(hit.primitive)) {
    // Re-project o + t·d onto the sphere: removes the error of t along the radius (pbrt-v4 §6.8.5).
    const Sphere& sphere = scene.sphere(hit.primitive);
    const Vec3 radial = normalize(ray.origin + ray.direction * hit.t - sphere.center);
    s.p = sphere.center + radial * sphere.radius;
    s.pError = (abs(s.p) + abs(sphere.center)) * kSphereErrorScale;
    s.ng = radial;
  } else {
    const TriangleMesh& mesh = scene.mesh;
    const Vec3 p0 = mesh.vertex(hit.primitive, 0);
    const Vec3 p1 = mesh.vertex(hit.primitive, 1);
    const Vec3 p2 = mesh.vertex(hit.primitive, 2);
    const float b0 = 1.0f - hit.u - hit.v;
    s.p = p0 * b0 + p1 * hit.u + p2 * hit.v;
    s.pError = (abs(p0 * b0) + abs(p1 * hit.u) + abs(p2 * hit.v)) * kTriangleErrorScale;
    s.ng = normalize(cross(p1 - p0, p2 - p0));
  }
  s.frontFace = dot(s.ng, ray.direction) < 0;
  s.n = s.frontFace ? s.ng : -s.ng;
  return s;
}

}  // namespace strata
