// Generated built-in scenes for the many-lights techniques (issue 9): `many-lights:N` — a room
// lit by N small emissive quads whose powers span three decades (log-uniform Le 0.1…100 over
// sizes 0.02…0.08), a quarter coloured, a tenth pressed close to the walls (1–2.7 cm away, each
// light in a plane of its own), a fifth hidden inside an open box that only lets light out through
// its top — the cases where area × brightness is a poor guess of a light's contribution at a given
// point. `many-lights-sun:N` adds one large, bright quad among them. N from 1 to 65536; the layout
// is a fixed function of N.
#pragma once

#include <optional>
#include <string>

#include "strata/scene/scene.h"

namespace strata {

// The generated scene `name` names, or nullopt if it names none; throws InputError for a
// malformed count ("many-lights:0", "many-lights:abc").
std::optional<Scene> generatedScene(const std::string& name);

// The generator's building blocks, for tests that build their own rooms: a diffuse material
// (emitting `emission` from the front, or both sides), its index; a parallelogram p, p + a,
// p + a + b, p + b as two triangles, facing (and, as a light, emitting towards) a × b.
uint32_t addDiffuseMaterial(Scene& scene, const std::string& name, const Color& albedo,
                            const Color& emission, bool twoSided = false);
void addQuad(Scene& scene, const Vec3& p, const Vec3& a, const Vec3& b, uint32_t material);

}  // namespace strata
