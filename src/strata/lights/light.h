// Area lights: every emissive triangle and every emissive sphere of the scene is one Light.
// Each offers sample() (a point on the light seen from a shading point, pdf in solid angle at the
// shading point), pdf() for a direction that reaches the light (what MIS needs for a
// BSDF-sampled hit), and power() (the flux the light array weighs lights by).
// χ²-tested against each other in light_test.cpp from several shading points.
//
// Triangles: `Area` sampling is uniform on the triangle, converted to solid angle by
// pdf_ω = pdf_A · d² / |cos θ_light|; `SphericalTriangle` (Arvo 1995, "Stratified sampling of
// spherical triangles") samples the solid angle the triangle subtends uniformly, removing the 1/d²
// variance near large lights. Emitters are one-sided: seen from behind they give nothing and their
// pdf is 0.
// Spheres: uniform sampling of the cone of directions the sphere subtends (pbrt-v4 §6.2.4);
// from inside the sphere, uniform area sampling.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "strata/core/vec.h"
#include "strata/samplers/sampler.h"
#include "strata/scene/scene.h"

namespace strata {

enum class TriangleSampling { Area, SphericalTriangle };

struct LightSample {
  Vec3 p;          // the point on the light
  Vec3 n;          // the light's unit geometric normal at p (its emitting side)
  Vec3 wi;         // unit direction from the shading point to p
  float distance;  // from the shading point to p
  Color radiance;  // emitted radiance towards the shading point (0 when seen from behind)
  float pdf;       // solid-angle density of wi at the shading point
};

struct Light {
  enum class Shape { Triangle, Sphere } shape;
  uint32_t primitive;  // index into Scene::mesh.triangles or Scene::spheres
  Vec3 p0, p1, p2;     // triangle corners (counter-clockwise: the emitting side)
  Vec3 center;         // sphere
  float radius = 0;
  Color emission;
  float area = 0;

  // Total emitted flux of a one-sided Lambertian emitter: Φ = π · A · Le (per channel).
  Color power() const { return emission * (kPi * area); }

  std::optional<LightSample> sample(const Vec3& ref, Point2 u, TriangleSampling mode) const;
  // Density sample() would give to the direction from `ref` that reaches the light at point
  // `pOnLight` (with light normal `nOnLight`); 0 if that side does not emit.
  float pdf(const Vec3& ref, const Vec3& pOnLight, const Vec3& nOnLight,
            TriangleSampling mode) const;
};

// Every emissive triangle and sphere of the scene, in primitive order.
std::vector<Light> collectLights(const Scene& scene);

}  // namespace strata
