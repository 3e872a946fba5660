// Warps from the unit square to the domains a path tracer samples, each as a sample/pdf pair.
// Directions are in a local frame whose +z axis is the surface normal (see Frame in core/vec.h).
// Every pair here is checked against its pdf by a χ² test in warps_test.cpp.
#pragma once

#include <cstdint>

#include "strata/core/vec.h"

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

// A uniform index in [0, n) from 64 random bits (a 64-bit fixed-point number in [0, 1)):
// ⌊bits · n / 2⁶⁴⌋, Lemire's multiply-shift. Each index is drawn by ⌊2⁶⁴/n⌋ or ⌈2⁶⁴/n⌉ of the
// 2⁶⁴ bit patterns, so its probability differs from 1/n by less than 2⁻⁶⁴ — for n ≤ 2³² a
// relative error below 2⁻³², under a float's resolution: the pmf a light sampler reports is the
// probability of its pick (a float u · n, with 24 bits, would be off by up to n · 2⁻²⁴).
// Monotone in bits, so a stratified input stays stratified.
constexpr uint64_t sampleUniformIndex(uint64_t bits, uint64_t n) {
  return uint64_t((static_cast<unsigned __int128>(bits) * n) >> 64);
}

// Uniform barycentrics (b0, b1) over a triangle (square-root parameterisation; pdf = 1 / area).
Point2 sampleUniformTriangle(Point2 u);

}  // namespace strata
