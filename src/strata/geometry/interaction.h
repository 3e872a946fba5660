// What the integrator knows about a ray's hit: where (with the point's error bound), which way
// the surface faces geometrically and for shading, its surface parameterisation, what it is made
// of, and the area light it belongs to.
//
// Shading normals and light leaks. Where a mesh gives vertex normals, `ns` interpolates them
// (turned to ng's side), and BSDFs are evaluated in the frame of ns. A direction can then be
// above the shading hemisphere but below the geometric surface (or the reverse) and would leak
// light through it. The rule, in one place (PathIntegrator's Vertex::leavesAsSampled): a
// scattered direction counts only when the geometric normal agrees with the BSDF about the side
// it leaves on — reflection stays on the arriving side of ng, transmission crosses it; otherwise
// it contributes nothing. This is stricter than pbrt-v3, which uses ng only to choose between the
// reflection and transmission lobes (and would still let a reflection below the surface count);
// applied to NEE and to the continuation alike, it keeps both strategies integrating the same
// function.
//
// Black rims. Where ns tilts far from ng (a strong normal map, a coarse smooth-shaded mesh), the
// mirror reflection of a grazing view about ns points below the geometric surface, the rule drops
// it, and a smooth metal shows black crescents where Blender Cycles shows reflections. So, as
// Cycles' ensure_valid_reflection does (Schüssler et al. 2017, "Microfacet-based Normal Mapping
// for Robust Monte Carlo Path Tracing", on why shading normals break this), the hit's ns is
// bent (validReflectionNormal) to the normal whose mirror reflection of the view lies just above
// the geometric surface. It is a pure function of (ng, ns, wo), made once per hit, so NEE and the
// continuation see the same BSDF and its pdf; the leak rule stays as it is, and still rejects what
// a rough lobe scatters below the surface. Lambertian (`diffuse`) surfaces are not bent: the rule
// drops part of their hemisphere, never all of it, and their shading stays independent of the view.
#pragma once

#include "strata/geometry/accel.h"
#include "strata/materials/material.h"
#include "strata/scene/scene.h"

namespace strata {

class Light;

struct SurfaceInteraction {
  Vec3 p;        // hit point, interpolated from the vertices (not o + t·d: far more accurate)
  Vec3 pError;   // absolute floating-point error bound of p, per axis
  Vec3 ng;       // unit geometric normal: counter-clockwise side / sphere outside (emitting side)
  Vec3 ns;       // unit shading normal: interpolated vertex normals, on ng's side; ng without them
  TexCoords uv;  // surface parameters: the mesh's uv sets (glTF TEXCOORD_0, _1), else (b1 + b2, b2)
  Color vertexColor{1.0f};  // the mesh's interpolated vertex colour (× base colour), else 1
  float time = 0;
  bool frontFace;  // the ray arrived on the ng side, where emitters emit
  const Material* material = nullptr;
  const Light* areaLight = nullptr;  // the light this primitive is, or null when not emissive

  // Origin for a ray leaving this point in direction w.
  Vec3 spawnOrigin(const Vec3& w) const { return offsetRayOrigin(p, pError, ng, w); }
};

// ∂p/∂u and ∂p/∂v of the triangle with corners p and corner uvs uv (not normalised; the normal
// map's tangent frame where the mesh gives no tangents). Where the uvs are degenerate (`fromUvs`
// false) dpdv is 0 and dpdu some unit vector in the triangle's plane.
struct TriangleTangents {
  Vec3 dpdu{0.0f}, dpdv{0.0f};
  bool fromUvs = false;
};
TriangleTangents triangleTangents(const std::array<Vec3, 3>& p, const CornerUvs& uv);

// The bound on the rounding error of the point b0·p0 + b1·p1 + b2·p2 on a triangle (pbrt-v4
// §6.8.6): what offsetRayOrigin (core/ray.h) moves a ray leaving that point off the triangle by.
Vec3 triangleErrorBound(const Vec3& p0, const Vec3& p1, const Vec3& p2, const float (&b)[3]);

// The shading normal to use for a view from wo (unit, wo·g > 0), given the geometric normal g and
// the shading normal n, both on wo's side (n·g > 0): n itself where the mirror reflection of wo
// about n rises at least t = min(0.01, 0.9 wo·g) above the surface (in cosine), else the normal
// n' = normalize(wo + r') that reflects wo to r' — the reflection turned up, about the surface's
// normal plane through it, to that height t. t is below wo's own height, so a grazing view keeps a
// grazing reflection; n' is continuous in n (n' = n where r·g = t) and n'·g > 0.
Vec3 validReflectionNormal(const Vec3& g, const Vec3& n, const Vec3& wo);

// The interaction at `hit`, with its material; the area light is the render scene's to add.
// Its ns is the mesh's (normal-mapped) shading normal, bent by validReflectionNormal for the view
// from the ray's origin unless the material is `diffuse`.
SurfaceInteraction makeSurfaceInteraction(const Scene& scene, const Ray& ray, const Hit& hit);

}  // namespace strata
