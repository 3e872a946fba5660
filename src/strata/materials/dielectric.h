// `dielectric` — smooth glass: Fresnel-weighted specular reflection and refraction (delta lobes).
//   ior in [1, 4]: index of refraction inside (outside is 1)
//   tint [r, g, b] in [0, 1] (optional, default white): scales the refracted light only (glTF's
//     KHR_materials_transmission tints by the base colour)
// Entering (wo outside) eta = ior, else 1 / ior; a transmitted wi has wi.z < 0. Radiance (not
// importance) transport: refracted radiance is scaled by 1/eta² (Veach 1997, §5.2).
#pragma once

#include <array>

#include "strata/materials/scattering.h"

namespace strata {

// Unpolarised Fresnel reflectance of a smooth dielectric; cosThetaI > 0 on the side of eta's
// numerator (eta = n_transmitted / n_incident).
float fresnelDielectric(float cosThetaI, float eta);

struct DielectricMaterial {
  static constexpr std::string_view kName = "dielectric";
  static constexpr std::array<const char*, 2> kFields = {"ior", "tint"};
  static constexpr bool kSpecular = true;
  static DielectricMaterial read(const ParameterReader& r) {
    return {r.number("ior", 1.0, 4.0), r.has("tint") ? r.color("tint", 0, 1) : Color(1.0f)};
  }

  float ior = 1.5f;
  Color tint{1.0f};

  void applyTextures(const TextureValues& t) { tint = tint * t.baseColor; }

  Color eval(const Vec3&, const Vec3&, bool) const { return Color(0.0f); }
  float pdf(const Vec3&, const Vec3&, bool) const { return 0.0f; }
  std::optional<BsdfSample> sample(const Vec3& wo, Point2 u, float uLobe, bool entering) const;
};

}  // namespace strata
