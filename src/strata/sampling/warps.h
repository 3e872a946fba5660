// Warps from the unit square to the domains a path tracer samples, each as a sample/pdf pair.
// Directions are in a local frame whose +z axis is the surface normal (see Frame in core/vec.h).
// Every pair here is checked against its pdf by a χ² test in warps_test.cpp.
#pragma once

#include "strata/core/vec.h"
#include "strata/samplers/sampler.h"

namespace strata {

// Uniform over the hemisphere z ≥ 0: pdf = 1 / (2π) sr⁻¹. The reference integrator's only warp
// (lecture slide 11): no importance sampling at all.
Vec3 sampleUniformHemisphere(Point2 u);
float pdfUniformHemisphere(const Vec3& local);

// Cosine-weighted over z ≥ 0: pdf = cos θ / π (Malley's method: a uniform disk point lifted to the
// hemisphere). Cancels the cosine of the rendering equation for a Lambertian BRDF exactly.
Vec3 sampleCosineHemisphere(Point2 u);
float pdfCosineHemisphere(const Vec3& local);

// Uniform over the whole sphere: pdf = 1 / (4π).
Vec3 sampleUniformSphere(Point2 u);
float pdfUniformSphere(const Vec3& local);

// Concentric map of Shirley & Chiu (1997) to the unit disk: area-preserving, low distortion.
Point2 sampleConcentricDisk(Point2 u);

// Uniform over the cone of directions within θ_max of +z: pdf = 1 / (2π (1 − cos θ_max)).
Vec3 sampleUniformCone(Point2 u, float cosThetaMax);
float pdfUniformCone(float cosThetaMax);

// Uniform barycentrics (b0, b1) over a triangle (square-root parameterisation; pdf = 1 / area).
Point2 sampleUniformTriangle(Point2 u);

}  // namespace strata
