// `diffuse` — Lambertian reflection, f = albedo / π, sampled cosine-weighted (the cosine of the
// rendering equation cancels exactly: the weight is the albedo).
//   albedo [r, g, b] in [0, 1]
#pragma once

#include <array>

#include "strata/materials/scattering.h"
#include "strata/sampling/warps.h"

namespace strata {

struct DiffuseMaterial {
  static constexpr std::string_view kName = "diffuse";
  static constexpr std::array<const char*, 1> kFields = {"albedo"};
  static constexpr bool kSpecular = false;
  static constexpr bool kReflectsOnly = true;  // eval is 0 wherever wi.z ≤ 0 (scattering.h)
  static DiffuseMaterial read(const ParameterReader& r) { return {r.color("albedo", 0, 1)}; }

  Color albedo{0.0f};

  void applyTextures(const TextureValues& t) { albedo = albedo * t.baseColor; }
  // albedo 0 makes eval 0 · 1/π = 0 everywhere (no infinity to meet: the factor is a constant).
  bool reflectsNothing() const { return isBlack(albedo); }

  Color eval(const Vec3& wo, const Vec3& wi, bool) const {
    return wo.z > 0 && wi.z > 0 ? albedo * kInvPi : Color(0.0f);
  }
  float pdf(const Vec3& wo, const Vec3& wi, bool) const {
    return wo.z > 0 ? pdfCosineHemisphere(wi) : 0.0f;
  }
  std::optional<BsdfSample> sample(const Vec3&, Point2 u, float, bool) const {
    const Vec3 wi = sampleCosineHemisphere(u);
    if (wi.z <= 0) return std::nullopt;
    return BsdfSample{wi, albedo, pdfCosineHemisphere(wi), false};
  }
};

}  // namespace strata
