// Surface materials as plain data; the scattering functions that use them live in bsdf.h.
// Any material may emit: emission is the radiance leaving the front face (the side its
// counter-clockwise winding faces). Reflection is two-sided.
#pragma once

#include <string>

#include "strata/core/vec.h"

namespace strata {

enum class MaterialType { Diffuse };

struct Material {
  std::string name;
  MaterialType type = MaterialType::Diffuse;
  Color albedo{0.0f};    // diffuse reflectance in [0, 1]
  Color emission{0.0f};  // emitted radiance, W·sr⁻¹·m⁻² per channel

  bool isEmissive() const { return !isBlack(emission); }
};

}  // namespace strata
