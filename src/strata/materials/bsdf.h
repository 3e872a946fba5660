// Scattering at a surface point: the material kind's eval, sample and pdf (which agree with each
// other: χ²-tested in bsdf_test.cpp), for a path arriving on the outside (`entering`) or the
// inside. Conventions: materials/scattering.h.
#pragma once

#include <optional>

#include "strata/core/vec.h"
#include "strata/materials/material.h"

namespace strata {

class Bsdf {
 public:
  // `kind`: the material's scattering parameters at the point (textures applied:
  // materials/textured.h).
  Bsdf(const MaterialKind& kind, bool entering) : kind_(kind), entering_(entering) {}
  // An untextured material's BSDF.
  Bsdf(const Material& material, bool entering) : Bsdf(material.kind, entering) {}

  Color eval(const Vec3& wo, const Vec3& wi) const {
    return std::visit([&](const auto& k) { return k.eval(wo, wi, entering_); }, kind_);
  }
  float pdf(const Vec3& wo, const Vec3& wi) const {
    return std::visit([&](const auto& k) { return k.pdf(wo, wi, entering_); }, kind_);
  }
  // u picks the direction, uLobe the lobe (reflection or refraction of a dielectric).
  std::optional<BsdfSample> sample(const Vec3& wo, Point2 u, float uLobe) const {
    // The frame faces wo, so wo.z ≤ 0 only at (or rounding past) the horizon: nothing to scatter.
    if (wo.z <= 0) return std::nullopt;
    return std::visit([&](const auto& k) { return k.sample(wo, u, uLobe, entering_); }, kind_);
  }
  bool isSpecular() const {
    return std::visit([](const auto& k) { return k.kSpecular; }, kind_);
  }
  // eval is 0 wherever wi.z ≤ 0 (materials/scattering.h).
  bool reflectsOnly() const {
    return std::visit(
        [](const auto& k) {
          if constexpr (requires { k.kReflectsOnly; })
            return k.kReflectsOnly;
          else
            return false;
        },
        kind_);
  }
  // eval is 0 for every pair of directions (materials/scattering.h).
  bool reflectsNothing() const {
    return std::visit(
        [](const auto& k) {
          if constexpr (requires { k.reflectsNothing(); })
            return k.reflectsNothing();
          else
            return false;
        },
        kind_);
  }

 private:
  MaterialKind kind_;  // a copy (a few floats), so a Bsdf (and a path vertex) can be reassigned
  bool entering_;
};

}  // namespace strata
