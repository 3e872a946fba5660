// Surface materials as plain data; the scattering functions that use them live in bsdf.h.
// Any material may emit: emission is the radiance leaving the front face (the side its
// counter-clockwise winding faces; a sphere's outside). Reflection is two-sided.
#pragma once

#include <string>

#include "strata/core/vec.h"

namespace strata {

enum class MaterialType {
  Diffuse,     // Lambertian: f = albedo / π
  Mirror,      // perfect specular reflection, scaled by reflectance
  Dielectric,  // smooth glass: Fresnel-weighted specular reflection and refraction
  Glossy,      // GGX microfacet reflection, α = roughness, constant Fresnel = reflectance
};

struct Material {
  std::string name;
  MaterialType type = MaterialType::Diffuse;
  Color albedo{0.0f};       // Diffuse: reflectance in [0, 1]
  Color reflectance{1.0f};  // Mirror, Glossy: reflectance in [0, 1]
  float ior = 1.5f;         // Dielectric: index of refraction inside (outside is 1)
  float roughness = 0.1f;   // Glossy: GGX α in (0, 1]
  Color emission{0.0f};     // emitted radiance, W·sr⁻¹·m⁻² per channel

  bool isEmissive() const { return !isBlack(emission); }
  bool isSpecular() const {
    return type == MaterialType::Mirror || type == MaterialType::Dielectric;
  }
};

}  // namespace strata
