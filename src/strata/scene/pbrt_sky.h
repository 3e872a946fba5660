// pbrt-v4's infinite-light image maps, resampled into strata's equirectangular sky
// (lights/environment_light.h's mapping, +y up). pbrt-v4 stores them as square equal-area
// octahedral maps (Clarberg 2008, "Fast Equal-Area Mapping of the (Hemi)Sphere using SIMD";
// pbrt-v4's EqualAreaSphereToSquare), pbrt-v3 as lat-long maps about the light's +z
// (θ = acos z, φ = atan2(y, x) ∈ [0, 2π), (s, t) = (φ / 2π, θ / π)); both are looked up, as pbrt
// looks them up, in the light's own space, which the light's transform places in the world.
// Each texel of the result takes the nearest source texel in its centre's direction (pbrt reads
// these maps by nearest texel too), so no texel is blurred; the result is 2N × N for an N × N
// equal-area map and the source's size for a lat-long one.
#pragma once

#include "strata/core/vec.h"
#include "strata/scene/pbrt_transform.h"
#include "strata/textures/texture.h"

namespace strata {

// pbrt-v4's EqualAreaSphereToSquare: a unit direction to [0, 1]², +z at the centre, −z at the
// corners, +x at (1, 1/2), +y at (1/2, 1).
Point2 equalAreaSphereToSquare(const Vec3& d);

// `source` square: equal-area; otherwise lat-long. `worldFromLight`: the light's transform.
TextureImage pbrtSkyToEquirectangular(const TextureImage& source, const PbrtMatrix& worldFromLight);

}  // namespace strata
