// A triangle of an emissive mesh as a light. Emits from its counter-clockwise side only, or from
// both (Material::emissionTwoSided: sampled alike from either side, twice the power).
//
// `Area` sampling is uniform on the triangle, converted to solid angle by
// pdf_ω = pdf_A · d² / |cos θ_light|; `Spherical` (Arvo 1995, "Stratified sampling of spherical
// triangles") samples the solid angle the triangle subtends uniformly, removing the 1/d² variance
// near large lights. Seen from behind or edge-on, sampleLi gives nullopt and pdfLi 0.
//
// A textured emitter (materials/textured.h) is still sampled uniformly (by area or solid angle,
// not by its texture); the radiance of each sample is looked up at its uv, and the power the
// light array and BVH weigh it by is the texture's mean over the triangle (a 16 × 16 grid of
// sub-triangle centroids), floored at 1e-4 of the untextured power: selection must never give a
// light that emits somewhere probability 0.
//
// pdfLi does not trust a normal from outside: the triangle's normal is
// normalize(cross(p1 − p0, p2 − p0)), bit for bit what SurfaceInteraction::ng is, so pdfLi
// evaluates exactly the expression sampleLi evaluated for the same point.
#pragma once

#include "strata/lights/light.h"
#include "strata/settings/settings.h"
#include "strata/textures/texture.h"

namespace strata {

class TriangleLight : public AreaLight {
 public:
  // The corners' texture coordinates (both sets), as SurfaceInteraction interpolates them.
  using Uvs = CornerTexCoords;
  TriangleLight(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Material& material,
                TriangleSampling mode, uint32_t index = 0, TextureList textures = {},
                const Uvs& uvs = {});

  std::optional<LightLiSample> sampleLi(const LightSampleContext& ctx, Point2 u) const override;
  float pdfLi(const LightSampleContext& ctx, const Vec3& wi, const Vec3& pLight) const override;
  // Φ = π · A · Le (per channel) a side: a Lambertian emitter; Le the mean over the triangle.
  Color power() const override { return meanEmission_ * (kPi * area_ * (twoSided() ? 2 : 1)); }
  // The triangle, its normal (a cone of angle 0), Lambertian emission.
  std::optional<LightBounds> bounds() const override {
    LightBounds b;
    b.lo = min(p0_, min(p1_, p2_));
    b.hi = max(p0_, max(p1_, p2_));
    b.w = n_;
    b.normalTilt = 0;
    b.twoSided = twoSided();
    b.phi = luminance(power());
    return b;
  }

  // The solid angle the triangle subtends at `ref` (Van Oosterom & Strackee 1983), in double.
  double solidAngle(const Vec3& ref) const;

 private:
  bool inFront(const Vec3& ref) const;
  double sphericalSolidAngle(const Vec3& ref) const;
  std::optional<LightLiSample> finish(const Vec3& ref, const Vec3& p, float pdf) const;
  std::optional<LightLiSample> sampleArea(const Vec3& ref, Point2 u) const;
  std::optional<LightLiSample> sampleSpherical(const Vec3& ref, Point2 u, double omega) const;

  Color emissionAtPoint(const Vec3& p) const;

  Vec3 p0_, p1_, p2_, n_;
  float area_;
  Uvs uvs_;
  Color meanEmission_;
  TriangleSampling mode_;
};

}  // namespace strata
