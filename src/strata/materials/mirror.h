// `mirror` — perfect specular reflection, scaled by the reflectance (a delta lobe).
//   reflectance [r, g, b] in [0, 1]
#pragma once

#include <array>

#include "strata/materials/scattering.h"

namespace strata {

struct MirrorMaterial {
  static constexpr std::string_view kName = "mirror";
  static constexpr std::array<const char*, 1> kFields = {"reflectance"};
  static constexpr bool kSpecular = true;
  static MirrorMaterial read(const ParameterReader& r) { return {r.color("reflectance", 0, 1)}; }

  Color reflectance{1.0f};

  Color eval(const Vec3&, const Vec3&, bool) const { return Color(0.0f); }
  float pdf(const Vec3&, const Vec3&, bool) const { return 0.0f; }
  std::optional<BsdfSample> sample(const Vec3& wo, Point2, float, bool) const {
    return BsdfSample{{-wo.x, -wo.y, wo.z}, reflectance, 0.0f, true};
  }
};

}  // namespace strata
