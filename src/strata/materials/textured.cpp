#include "strata/materials/textured.h"

#include <cmath>

namespace strata {

namespace {
const Texture* find(TextureList textures, int index) {
  return index >= 0 && size_t(index) < textures.size() ? textures[size_t(index)].get() : nullptr;
}
// A slot without a texture multiplies by 1: the factor alone.
Rgba lookup(TextureList textures, int index, const UvTransform& transform, const TexCoords& uv) {
  const Texture* t = find(textures, index);
  return t ? t->lookup(transform.apply(uv.set[size_t(transform.texCoord)]))
           : Rgba{Color(1.0f), 1.0f};
}
}  // namespace

MaterialKind scatteringAt(const Material& material, TextureList textures, const TexCoords& uv,
                          const Color& vertexColor) {
  const MaterialTextures& maps = material.textures;
  if (maps.baseColor == MaterialTextures::kNone &&
      maps.metallicRoughness == MaterialTextures::kNone &&
      maps.specular == MaterialTextures::kNone && maps.specularColor == MaterialTextures::kNone &&
      vertexColor == Color(1.0f))
    return material.kind;
  const Color mr = lookup(textures, maps.metallicRoughness, maps.metallicRoughnessUv, uv).rgb;
  const TextureValues values{
      lookup(textures, maps.baseColor, maps.baseColorUv, uv).rgb * vertexColor, mr.z, mr.y,
      lookup(textures, maps.specularColor, maps.specularColorUv, uv).rgb,
      lookup(textures, maps.specular, maps.specularUv, uv).a};
  MaterialKind kind = material.kind;
  std::visit(
      [&](auto& k) {
        if constexpr (requires { k.applyTextures(values); }) k.applyTextures(values);
      },
      kind);
  return kind;
}

Color emissionAt(const Material& material, TextureList textures, const TexCoords& uv) {
  if (!alphaKeeps(material, textures, uv)) return Color(0.0f);
  if (material.textures.emission == MaterialTextures::kNone) return material.emission;
  return material.emission *
         lookup(textures, material.textures.emission, material.textures.emissionUv, uv).rgb;
}

bool alphaKeeps(const Material& material, TextureList textures, const TexCoords& uv) {
  const MaterialTextures& maps = material.textures;
  if (maps.alphaCutoff < 0) return true;
  return maps.alpha * lookup(textures, maps.baseColor, maps.baseColorUv, uv).a *
             lookup(textures, maps.alphaMap, maps.alphaMapUv, uv).a >=
         maps.alphaCutoff;
}

Vec3 tangentSpaceNormal(const Material& material, TextureList textures, const TexCoords& uv) {
  if (!find(textures, material.textures.normal)) return {0, 0, 1};
  // glTF §3.9.3: the texel maps [0, 1] to [−1, 1]; x and y are scaled, then the vector is
  // normalised. A map that points below the surface (z ≤ 0 after scaling) is kept at the horizon
  // by the caller's orthonormalisation; a zero vector falls back to the unperturbed normal.
  const Color c = lookup(textures, material.textures.normal, material.textures.normalUv, uv).rgb;
  const float s = material.textures.normalScale;
  const Vec3 n((2 * c.x - 1) * s, (2 * c.y - 1) * s, 2 * c.z - 1);
  const float len = length(n);
  return len > 0 && std::isfinite(len) ? n / len : Vec3(0, 0, 1);
}

Point2 bumpSlope(const Material& material, TextureList textures, const TexCoords& uv) {
  const MaterialTextures& maps = material.textures;
  const Texture* map = find(textures, maps.bump);
  if (!map) return {0, 0};
  const Point2 at = uv.set[size_t(maps.bumpUv.texCoord)];
  const float du = 1.0f / float(map->width()), dv = 1.0f / float(map->height());
  auto height = [&](float u, float v) { return map->lookup(maps.bumpUv.apply({u, v})).rgb.x; };
  return {maps.bumpScale * (height(at.x + du / 2, at.y) - height(at.x - du / 2, at.y)) / du,
          maps.bumpScale * (height(at.x, at.y + dv / 2) - height(at.x, at.y - dv / 2)) / dv};
}

}  // namespace strata
