// What every material kind's scattering functions share: the sample they return. Kinds read their
// scene-file parameters through core/parameter_reader.h.
//
// Conventions (χ²-tested in bsdf_test.cpp). All directions are unit vectors in the LOCAL shading
// frame, z = shading normal, which faces the side the path arrives from (two-sided shading); wo
// points away from the surface. A kind K provides
// - `K::kName`, `K::kFields` (its scene-file fields besides "type" and "emission"),
//   `static K read(const ParameterReader&)`, `K::kSpecular` (only delta lobes);
// - eval(wo, wi, entering): f(wo, wi) WITHOUT the cosine; 0 for delta lobes;
// - pdf(wo, wi, entering): the solid-angle density sample() draws wi with; 0 for delta lobes;
// - sample(wo, u, uLobe, entering): weight = f·|cos θi| / pdf (the throughput factor); for delta
//   lobes the lobe's reflectance/transmittance over its selection probability, pdf = 0,
//   `specular` = true. u picks the direction, uLobe the lobe.
// and optionally
// - applyTextures(const TextureValues&): scales its parameters by the texture values at a point
//   (materials/textured.h looks them up); a kind without it takes no texture;
// - glossyLobeAlpha(cos θo): the GGX α of the lobe the light BVH should weigh its nodes by
//   (lights/light_bounds.h) when a glossy lobe dominates the kind's sampling at cos θo; nullopt
//   (or no member) where none does;
// - reflectsNothing(): true only where eval is exactly 0 for every wo, wi (a black diffuse): NEE
//   skips the light pick there (integrators/path_integrator.cpp); no member means false;
// - kReflectsOnly = true: eval is 0 wherever wi.z ≤ 0 (no transmission), so a light wholly behind
//   the shading point's plane cannot light it and the light BVH culls it (lights/light_bounds.h);
//   no member means false: lights on both sides are weighed, as a transmitting kind needs.
// `entering`: wo is on the outside of the surface (its front face), as a dielectric needs.
#pragma once

#include <optional>
#include <string_view>

#include "strata/core/parameter_reader.h"
#include "strata/core/vec.h"

namespace strata {

struct BsdfSample {
  Vec3 wi;
  Color weight;  // f·|cos θi| / pdf
  float pdf;     // solid angle; 0 for a delta lobe
  bool specular;
  float eta = 1;  // relative index of refraction of a transmission (1 for reflection)
};

// The textures' values at a surface point, each 1 where the material has no such texture (glTF
// §3.9: factor × texture): the base colour (sRGB-decoded), and metallic and roughness (the
// metallic-roughness texture's blue and green channels).
struct TextureValues {
  Color baseColor{1.0f};
  float metallic = 1, roughness = 1;
  // KHR_materials_specular: specularColorTexture's RGB (sRGB-decoded), specularTexture's alpha.
  Color specularColor{1.0f};
  float specular = 1;
};

// Mirror reflection of w about the normal m (both pointing away from the surface).
inline Vec3 reflect(const Vec3& w, const Vec3& m) { return 2.0f * dot(w, m) * m - w; }

}  // namespace strata
