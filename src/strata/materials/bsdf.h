// Scattering at a surface point: eval, sample and pdf that agree with each other (χ²-tested in
// bsdf_test.cpp). All directions are unit vectors in the LOCAL shading frame, z = shading normal,
// which faces the side the path arrives from (two-sided shading); wo points away from the surface.
//
// Conventions
// - eval(wo, wi) is f(wo, wi) WITHOUT the cosine; 0 for delta (specular) lobes.
// - pdf(wo, wi) is the solid-angle density sample() draws wi with; 0 for delta lobes.
// - sample() returns weight = f·|cos θi| / pdf (the throughput factor); for delta lobes the
//   weight is the lobe's reflectance/transmittance over its selection probability, pdf = 0 and
//   `specular` = true.
// - Dielectric: `entering` tells whether wo is on the outside (eta = ior) or the inside
//   (eta = 1/ior); a transmitted wi has wi.z < 0. Radiance (not importance) transport: refracted
//   radiance is scaled by 1/eta² (Veach 1997, §5.2).
#pragma once

#include <optional>

#include "strata/core/vec.h"
#include "strata/materials/material.h"

namespace strata {

struct BsdfSample {
  Vec3 wi;
  Color weight;  // f·|cos θi| / pdf
  float pdf;     // solid angle; 0 for a delta lobe
  bool specular;
  float eta = 1;  // relative index of refraction of a transmission (1 for reflection)
};

class Bsdf {
 public:
  Bsdf(const Material& material, bool entering);

  Color eval(const Vec3& wo, const Vec3& wi) const;
  float pdf(const Vec3& wo, const Vec3& wi) const;
  // u picks the direction, uLobe the lobe (reflection or refraction of a dielectric).
  std::optional<BsdfSample> sample(const Vec3& wo, Point2 u, float uLobe) const;

  bool isSpecular() const { return material_->isSpecular(); }

 private:
  const Material* material_;  // a pointer, so a Bsdf (and a path vertex) can be reassigned
  bool entering_;
};

// GGX (Trowbridge–Reitz) microfacet distribution with isotropic α, in the local frame.
float ggxD(const Vec3& m, float alpha);
float ggxSmithG1(const Vec3& w, float alpha);
// Heitz 2018, "Sampling the GGX Distribution of Visible Normals": a microfacet normal m drawn with
// density D_wo(m) = G1(wo) max(0, wo·m) D(m) / wo.z.
Vec3 sampleGgxVisibleNormal(const Vec3& wo, float alpha, Point2 u);
// Unpolarised Fresnel reflectance of a smooth dielectric; cosThetaI > 0 on the side of eta's
// numerator (eta = n_transmitted / n_incident).
float fresnelDielectric(float cosThetaI, float eta);

}  // namespace strata
