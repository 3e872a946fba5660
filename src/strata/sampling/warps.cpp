#include "strata/sampling/warps.h"

#include <algorithm>
#include <cmath>

namespace strata {

Vec3 sampleUniformHemisphere(Point2 u) {
  const float z = u.x;
  const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
  const float phi = 2.0f * kPi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

float pdfUniformHemisphere(const Vec3& local) { return local.z >= 0 ? 0.5f * kInvPi : 0.0f; }

Point2 sampleConcentricDisk(Point2 u) {
  const float ox = 2.0f * u.x - 1.0f, oy = 2.0f * u.y - 1.0f;
  if (ox == 0 && oy == 0) return {0, 0};
  float r, theta;
  if (std::fabs(ox) > std::fabs(oy)) {
    r = ox;
    theta = (kPi / 4) * (oy / ox);
  } else {
    r = oy;
    theta = kPi / 2 - (kPi / 4) * (ox / oy);
  }
  return {r * std::cos(theta), r * std::sin(theta)};
}

Vec3 sampleCosineHemisphere(Point2 u) {
  const Point2 d = sampleConcentricDisk(u);
  const float z = std::sqrt(std::max(0.0f, 1.0f - d.x * d.x - d.y * d.y));
  return {d.x, d.y, z};
}

float pdfCosineHemisphere(const Vec3& local) { return local.z > 0 ? local.z * kInvPi : 0.0f; }

Vec3 sampleUniformSphere(Point2 u) {
  const float z = 1.0f - 2.0f * u.x;
  const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
  const float phi = 2.0f * kPi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

float pdfUniformSphere(const Vec3&) { return 0.25f * kInvPi; }

Vec3 sampleUniformCone(Point2 u, float cosThetaMax) {
  const float cosTheta = 1.0f - u.x * (1.0f - cosThetaMax);
  const float sinTheta = std::sqrt(std::max(0.0f, 1.0f - cosTheta * cosTheta));
  const float phi = 2.0f * kPi * u.y;
  return {sinTheta * std::cos(phi), sinTheta * std::sin(phi), cosTheta};
}

float pdfUniformCone(float cosThetaMax) { return 1.0f / (2.0f * kPi * (1.0f - cosThetaMax)); }

Point2 sampleUniformTriangle(Point2 u) {
  const float su = std::sqrt(u.x);
  return {1.0f - su, u.y * su};
}

}  // namespace strata
