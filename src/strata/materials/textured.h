// A material's textures applied at a surface point, with glTF 2.0's conventions (§3.9, metallic-
// roughness): factor × texture, base colour and emission sRGB-decoded at load time (the textures
// hold linear values), metallic in the blue and roughness in the green channel, α from the base
// colour's alpha. Materials without textures pass through unchanged.
#pragma once

#include <memory>
#include <span>

#include "strata/core/vec.h"
#include "strata/materials/material.h"
#include "strata/textures/texture.h"

namespace strata {

using TextureList = std::span<const std::shared_ptr<const Texture>>;

// Each texture reads the uv set its UvTransform names (TexCoords).

// The material's scattering parameters at uv: each kind scales its own by the texture values
// (its applyTextures: scattering.h), the base colour also by the vertex colour; kinds without
// applyTextures, and untextured materials without a vertex colour, are unchanged.
MaterialKind scatteringAt(const Material& material, TextureList textures, const TexCoords& uv,
                          const Color& vertexColor = Color(1.0f));
// Emitted radiance at uv: emission × the emission texture (0 where the alpha mask cuts out).
Color emissionAt(const Material& material, TextureList textures, const TexCoords& uv);
// Whether the alpha mask keeps the surface at uv (always, for an opaque material).
bool alphaKeeps(const Material& material, TextureList textures, const TexCoords& uv);
// The normal map's tangent-space normal at uv (x, y scaled by normalScale; unit length), or +z.
Vec3 tangentSpaceNormal(const Material& material, TextureList textures, const TexCoords& uv);
// The bump map's displacement slope (∂d/∂u, ∂d/∂v) at uv, d = bumpScale × the height's red
// channel, in the uv set the map reads; (0, 0) without a bump map. Central differences half a
// texel either side: exact where the bilinear height is linear (between texel centres).
Point2 bumpSlope(const Material& material, TextureList textures, const TexCoords& uv);

}  // namespace strata
