#include "strata/geometry/interaction.h"

#include <algorithm>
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

void sphereInteraction(const Sphere& sphere, const Ray& ray, float t, SurfaceInteraction& s) {
  // Re-project o + t·d onto the sphere: removes the error of t along the radius (pbrt-v4 §6.8.5).
  const Vec3 center = sphere.centerAt(ray.time);
  const Vec3 radial = normalize(ray.origin + ray.direction * t - center);
  s.p = center + radial * sphere.radius;
  s.pError = (abs(s.p) + abs(center)) * kSphereErrorScale;
  s.ng = s.ns = radial;
  // u = φ / 2π around +z, v = θ / π from +z.
  const float phi = std::atan2(radial.y, radial.x);
  s.uv = TexCoords({(phi < 0 ? phi + 2 * kPi : phi) / (2 * kPi),
                    std::acos(std::clamp(radial.z, -1.0f, 1.0f)) / kPi});
}

// The normal map turns ns within the tangent frame (T, B, ns) of glTF §3.7.2.1: T the mesh's
// tangent (interpolated) or else ∂p/∂u, made orthogonal to ns; B = cross(ns, T) · w. Without
// mesh tangents w makes B point towards −∂p/∂v: glTF's v runs down the image, and a normal
// map's +y is up (glTF §3.9.3), as in the tangents Blender's exporter writes. ∂p/∂u is that of
// the uv set the normal map reads (glTF §3.7.2.1: tangents are computed "with the texture
// coordinates associated with the normal texture"); the file's TANGENT, when given, is taken as
// the frame of whichever set the map reads.
void applyNormalMap(const TriangleMesh& mesh, uint32_t tri, const std::array<Vec3, 3>& p,
                    const float (&b)[3], const Vec3& mapped, int uvSet, SurfaceInteraction& s) {
  const TriangleTangents uvTangents = triangleTangents(p, mesh.cornerUvs(tri, uvSet));
  Vec3 tangent = uvTangents.dpdu;
  float handedness = 1;
  if (mesh.hasTangents(tri)) {
    const auto& ti = mesh.tangentIndices[tri];
    tangent = Vec3(0.0f);
    for (int k = 0; k < 3; ++k) {
      const auto& t = mesh.tangents[ti[k]];
      tangent += Vec3(t[0], t[1], t[2]) * b[k];
    }
    handedness = mesh.tangents[ti[0]][3] < 0 ? -1.0f : 1.0f;
  } else if (uvTangents.fromUvs) {
    handedness = dot(cross(s.ns, uvTangents.dpdu), uvTangents.dpdv) > 0 ? -1.0f : 1.0f;
  }
  const Vec3 t = tangent - s.ns * dot(s.ns, tangent);
  if (!(length(t) > 0) || !isFinite(t)) return;
  const Vec3 tn = normalize(t), bn = cross(s.ns, tn) * handedness;
  const Vec3 n = normalize(tn * mapped.x + bn * mapped.y + s.ns * mapped.z);
  // A mapped normal below the geometric surface would break ns's invariant (ng's side): keep the
  // interpolated one there.
  if (isFinite(n) && dot(n, s.ng) > 0) s.ns = n;
}

// Bump mapping (pbrt-v4 §10.5.1, BumpMap): the surface displaced along ns by d(u, v) has
// ∂p'/∂u = ∂p/∂u + ∂d/∂u · ns, likewise in v, and ns' = ∂p'/∂u × ∂p'/∂v turned to ns's side.
// ∂p/∂u and ∂p/∂v are the triangle's for the map's uv set, made orthogonal to ns first (so that a
// flat height keeps an interpolated ns); pbrt's d · ∂ns/∂u term is left out (zero on flat-shaded
// triangles, and small beside a bump's slope where ns turns slowly across a smooth mesh).
void applyBumpMap(const TriangleMesh& mesh, uint32_t tri, const std::array<Vec3, 3>& p,
                  Point2 slope, int uvSet, SurfaceInteraction& s) {
  const TriangleTangents t = triangleTangents(p, mesh.cornerUvs(tri, uvSet));
  if (!t.fromUvs) return;
  const Vec3 dpdu = t.dpdu - s.ns * dot(s.ns, t.dpdu) + s.ns * slope.x;
  const Vec3 dpdv = t.dpdv - s.ns * dot(s.ns, t.dpdv) + s.ns * slope.y;
  Vec3 n = normalize(cross(dpdu, dpdv));
  if (dot(n, s.ns) < 0) n = -n;
  if (isFinite(n) && dot(n, s.ng) > 0) s.ns = n;
}

// Everything the integrator reads of every hit, and no more: the normal map's tangent frame is
// only built where a material has one.
void triangleInteraction(const TriangleMesh& mesh, uint32_t tri, const Hit& hit, float time,
                         const Material& material, TextureList textures, SurfaceInteraction& s) {
  const TriangleMesh::Corners& c = mesh.triangles[tri];
  // Three locals, not an array: an array lives on the stack, and reading it back in other widths
  // than it was written stalls store forwarding (perf: 16 % of this function's time).
  Vec3 p0 = mesh.positions[c[0]], p1 = mesh.positions[c[1]], p2 = mesh.positions[c[2]];
  if (mesh.moves()) {
    const Vec3 shift = mesh.motions[c[0]] * time;
    p0 = p0 + shift;
    p1 = p1 + shift;
    p2 = p2 + shift;
  }
  const float b[3] = {1.0f - hit.u - hit.v, hit.u, hit.v};
  s.p = p0 * b[0] + p1 * b[1] + p2 * b[2];
  s.pError = triangleErrorBound(p0, p1, p2, b);
  s.ng = normalize(cross(p1 - p0, p2 - p0));

  s.ns = s.ng;
  if (mesh.hasNormals(tri)) {
    const auto& ni = mesh.normalIndices[tri];
    const Vec3 n =
        mesh.normals[ni[0]] * b[0] + mesh.normals[ni[1]] * b[1] + mesh.normals[ni[2]] * b[2];
    const float len = length(n);
    if (len > 0 && std::isfinite(len)) s.ns = dot(n, s.ng) < 0 ? -(n / len) : n / len;
  }
  const Point2 uv0 = interpolateUv(mesh.cornerUvs(tri), b[1], b[2]);
  s.uv = mesh.hasUvs1(tri) ? TexCoords(uv0, interpolateUv(mesh.cornerUvs(tri, 1), b[1], b[2]))
                           : TexCoords(uv0);
  if (mesh.hasColors(tri)) {
    const auto& ci = mesh.colorIndices[tri];
    s.vertexColor =
        mesh.colors[ci[0]] * b[0] + mesh.colors[ci[1]] * b[1] + mesh.colors[ci[2]] * b[2];
  }

  const MaterialTextures& maps = material.textures;
  if (maps.normal != MaterialTextures::kNone) {
    const Vec3 mapped = tangentSpaceNormal(material, textures, s.uv);
    if (mapped != Vec3(0, 0, 1))
      applyNormalMap(mesh, tri, {p0, p1, p2}, b, mapped, maps.normalUv.texCoord, s);
  } else if (maps.bump != MaterialTextures::kNone) {
    const Point2 slope = bumpSlope(material, textures, s.uv);
    if (slope.x != 0 || slope.y != 0)
      applyBumpMap(mesh, tri, {p0, p1, p2}, slope, maps.bumpUv.texCoord, s);
  }
}

}  // namespace

Vec3 triangleErrorBound(const Vec3& p0, const Vec3& p1, const Vec3& p2, const float (&b)[3]) {
  return (abs(p0 * b[0]) + abs(p1 * b[1]) + abs(p2 * b[2])) * kTriangleErrorScale;
}

TriangleTangents triangleTangents(const std::array<Vec3, 3>& p, const CornerUvs& uv) {
  // From the two edges and their uv differences (pbrt-v4 §6.5.3).
  const float du02 = uv[0].x - uv[2].x, du12 = uv[1].x - uv[2].x;
  const float dv02 = uv[0].y - uv[2].y, dv12 = uv[1].y - uv[2].y;
  const float determinant = du02 * dv12 - dv02 * du12;
  const Vec3 dp02 = p[0] - p[2], dp12 = p[1] - p[2];
  TriangleTangents t;
  if (determinant != 0) {
    t.dpdu = (dp02 * dv12 - dp12 * dv02) / determinant;
    t.dpdv = (dp12 * du02 - dp02 * du12) / determinant;
  }
  t.fromUvs = determinant != 0;
  if (!(length(t.dpdu) > 0) || !isFinite(t.dpdu)) {
    const Vec3 ng = normalize(cross(p[1] - p[0], p[2] - p[0]));
    t.dpdu = Frame(ng).s;  // any unit vector in the plane
  }
  return t;
}

Vec3 validReflectionNormal(const Vec3& g, const Vec3& n, const Vec3& wo) {
  const float height = std::min(0.01f, 0.9f * dot(wo, g));
  const Vec3 r = n * (2 * dot(n, wo)) - wo;
  if (dot(r, g) >= height) return n;
  // The reflection's direction along the surface; where r runs along −g, that of wo's mirror image.
  Vec3 along = r - g * dot(r, g);
  if (!(length(along) > 1e-6f)) along = g * dot(wo, g) - wo;
  if (!(length(along) > 1e-6f)) return g;  // wo along g: g reflects it onto itself
  const Vec3 raised = normalize(along) * std::sqrt(1 - height * height) + g * height;
  return normalize(wo + raised);
}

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
  // Only lobes that reflect like a mirror go black there: a Lambertian surface loses part of its
  // hemisphere to the leak rule, never all of it, so its shading stays view-independent.
  if (s.ns != s.ng && !s.material->as<DiffuseMaterial>()) {
    const float side = s.frontFace ? 1.0f : -1.0f;
    const Vec3 bent = validReflectionNormal(s.ng * side, s.ns * side, -normalize(ray.direction));
    if (isFinite(bent)) s.ns = bent * side;
  }
  return s;
}

}  // namespace strata
