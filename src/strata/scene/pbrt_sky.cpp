#include "strata/scene/pbrt_sky.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace strata {

Point2 equalAreaSphereToSquare(const Vec3& d) {
  const float x = std::fabs(d.x), y = std::fabs(d.y), z = std::fabs(d.z);
  const float r = std::sqrt(std::max(0.0f, 1 - z));
  const float a = std::max(x, y), b = a == 0 ? 0 : std::min(x, y) / a;
  float phi = std::atan(b) * 2 / kPi;
  if (x < y) phi = 1 - phi;
  float v = phi * r, u = r - v;
  if (d.z < 0) {
    std::swap(u, v);
    u = 1 - u;
    v = 1 - v;
  }
  u = std::copysign(u, d.x);
  v = std::copysign(v, d.y);
  return {0.5f * (u + 1), 0.5f * (v + 1)};
}

TextureImage pbrtSkyToEquirectangular(const TextureImage& source,
                                      const PbrtMatrix& worldFromLight) {
  const bool equalArea = source.width == source.height;
  TextureImage out;
  out.width = equalArea ? 2 * source.width : source.width;
  out.height = source.height;
  out.texels.resize(size_t(out.width) * size_t(out.height));
  const PbrtMatrix lightFromWorld = worldFromLight.inverse().value_or(PbrtMatrix{});
  auto texel = [&](float s, float t) {
    const int x = std::clamp(int(s * float(source.width)), 0, source.width - 1);
    const int y = std::clamp(int(t * float(source.height)), 0, source.height - 1);
    return source.texels[size_t(y) * size_t(source.width) + size_t(x)];
  };
  for (int j = 0; j < out.height; ++j)
    for (int i = 0; i < out.width; ++i) {
      // The direction of the texel centre in strata's mapping: φ = 2π(u − 1/2), θ = πv.
      const float phi = 2 * kPi * ((float(i) + 0.5f) / float(out.width) - 0.5f);
      const float theta = kPi * (float(j) + 0.5f) / float(out.height);
      const Vec3 world{std::sin(theta) * std::cos(phi), std::cos(theta),
                       std::sin(theta) * std::sin(phi)};
      const Vec3 w = normalize(lightFromWorld.vector(world));
      Rgba value;
      if (equalArea) {
        const Point2 st = equalAreaSphereToSquare(w);
        value = texel(st.x, st.y);
      } else {
        float p = std::atan2(w.y, w.x);
        if (p < 0) p += 2 * kPi;
        value = texel(p / (2 * kPi), std::acos(std::clamp(w.z, -1.0f, 1.0f)) / kPi);
      }
      out.texels[size_t(j) * size_t(out.width) + size_t(i)] = value;
    }
  return out;
}

}  // namespace strata
