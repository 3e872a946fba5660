#include "strata/geometry/interaction.h"

#include <cmath>
#include <limits>

#include "strata/materials/textured.h"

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

// Any unit vector perpendicular to n (where the parameterisation gives no tangent).
Vec3 someTangent(const Vec3& n) { return Frame(n).s; }

void sphereInteraction(const Sphere& sphere, const Ray& ray, float t, SurfaceInteraction& s) {
  // Re-project o + t·d onto the sphere: removes the error of t along the radius (pbrt-v4 §6.8.5).
  const Vec3 center = sphere.centerAt(ray.time);
  const Vec3 radial = normalize(ray.origin + ray.direction * t - center);
  s.p = center + radial * sphere.radius;
  s.pError = (abs(s.p) + abs(center)) * kSphereErrorScale;
  s.ng = s.ns = radial;
  // u = φ / 2π around +z, v = θ / π from +z; ∂p/∂u = 2π r (−sin φ sin θ, cos φ sin θ, 0).
  const float phi = std::atan2(radial.y, radial.x);
  s.uv = {(phi < 0 ? phi + 2 * kPi : phi) / (2 * kPi),
          std::acos(std::clamp(radial.z, -1.0f, 1.0f)) / kPi};
  s.dpdu = Vec3(-radial.y, radial.x, 0) * (2 * kPi * sphere.radius);
  if (!(length(s.dpdu) > 0)) s.dpdu = someTangent(radial);
}

void triangleInteraction(const TriangleMesh& mesh, uint32_t tri, const Hit& hit, float time,
                         const Material& material, TextureList textures, SurfaceInteraction& s) {
  const Vec3 p0 = mesh.vertexAt(tri, 0, time), p1 = mesh.vertexAt(tri, 1, time),
             p2 = mesh.vertexAt(tri, 2, time);
  const float b0 = 1.0f - hit.u - hit.v, b1 = hit.u, b2 = hit.v;
  s.p = p0 * b0 + p1 * b1 + p2 * b2;
  s.pError = (abs(p0 * b0) + abs(p1 * b1) + abs(p2 * b2)) * kTriangleErrorScale;
  s.ng = normalize(cross(p1 - p0, p2 - p0));

  s.ns = s.ng;
  if (mesh.hasNormals(tri)) {
    const auto& ni = mesh.normalIndices[tri];
    const Vec3 n = mesh.normals[ni[0]] * b0 + mesh.normals[ni[1]] * b1 + mesh.normals[ni[2]] * b2;
    const float len = length(n);
    if (len > 0 && std::isfinite(len)) s.ns = dot(n, s.ng) < 0 ? -(n / len) : n / len;
  }

  const CornerUvs uv = mesh.cornerUvs(tri);
  s.uv = interpolateUv(uv, b1, b2);
  // ∂p/∂u from the two edges and their uv differences (pbrt-v4 §6.5.3).
  const float du02 = uv[0].x - uv[2].x, du12 = uv[1].x - uv[2].x;
  const float dv02 = uv[0].y - uv[2].y, dv12 = uv[1].y - uv[2].y;
  const float determinant = du02 * dv12 - dv02 * du12;
  const Vec3 dp02 = p0 - p2, dp12 = p1 - p2;
  s.dpdu = determinant != 0 ? (dp02 * dv12 - dp12 * dv02) / determinant : Vec3(0.0f);
  if (!(length(s.dpdu) > 0) || !isFinite(s.dpdu)) s.dpdu = someTangent(s.ng);

  // The normal map turns ns within the tangent frame (T, B, ns) of glTF §3.7.2.1: T the mesh's
  // tangent (interpolated) or else ∂p/∂u, made orthogonal to ns; B = cross(ns, T) · w. Without
  // mesh tangents w makes B point towards −∂p/∂v: glTF's v runs down the image, and a normal
  // map's +y is up (glTF §3.9.3), as in the tangents Blender's exporter writes.
  const Vec3 mapped = tangentSpaceNormal(material, textures, s.uv);
  if (mapped == Vec3(0, 0, 1)) return;
  Vec3 tangent = s.dpdu;
  float handedness = 1;
  if (mesh.hasTangents(tri)) {
    const auto& ti = mesh.tangentIndices[tri];
    const float bs[3] = {b0, b1, b2};
    tangent = Vec3(0.0f);
    for (int k = 0; k < 3; ++k) {
      const auto& t = mesh.tangents[ti[k]];
      tangent += Vec3(t[0], t[1], t[2]) * bs[k];
    }
    handedness = mesh.tangents[ti[0]][3] < 0 ? -1.0f : 1.0f;
  } else if (determinant != 0) {
    const Vec3 dpdv = (dp12 * du02 - dp02 * du12) / determinant;
    handedness = dot(cross(s.ns, s.dpdu), dpdv) > 0 ? -1.0f : 1.0f;
  }
  const Vec3 t = tangent - s.ns * dot(s.ns, tangent);
  if (!(length(t) > 0) || !isFinite(t)) return;
  const Vec3 tn = normalize(t), bn = cross(s.ns, tn) * handedness;
  const Vec3 n = normalize(tn * mapped.x + bn * mapped.y + s.ns * mapped.z);
  // A mapped normal below the geometric surface would break ns's invariant (ng's side): keep the
  // interpolated one there.
  if (isFinite(n) && dot(n, s.ng) > 0) s.ns = n;
}

}  // namespace

SurfaceInteraction makeSurfaceInteraction(const Scene& scene, const Ray& ray, const Hit& hit) {
  SurfaceInteraction s;
  if (hit.shape == Shape::Sphere) {
    const Sphere& sphere = scene.spheres[hit.index];
    sphereInteraction(sphere, ray, hit.t, s);
    s.material = &scene.materials[sphere.materialId];
  } else {
    s.material = &scene.materials[scene.mesh.materialIds[hit.index]];
    triangleInteraction(scene.mesh, hit.index, hit, ray.time, *s.material, scene.textures, s);
  }
  s.time = ray.time;
  s.frontFace = dot(s.ng, ray.direction) < 0;
  return s;
}

}  // namespace strata
