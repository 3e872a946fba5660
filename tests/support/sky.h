// Scenes lit by the environment alone, and the check their closed forms allow. A convex diffuse
// object with nothing else in the scene sees only sky over the hemisphere of each surface point,
// and no scattered ray meets it again: under a sky of radiance Le over that hemisphere it reflects
// L = albedo · Le at every point, for every max_depth ≥ 1 (integrators/environment_test.cpp,
// lights/environment_map_test.cpp).
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "strata/image/film.h"
#include "strata/scene/scene.h"

namespace strata::test {

// A sky of a map, its scale and its rotation in degrees about +y.
EnvironmentDesc mapSky(std::shared_ptr<const Texture> map, float scale = 1, float rotation = 0);

// No geometry yet: one diffuse material "white" (id 0) of `albedo`, an 8 × 8 film, the sky.
Scene skyScene(const EnvironmentDesc& sky, float albedo);
// A 20 × 20 quad in the plane y = 0, facing +y, seen from straight above so that it fills the
// film; its vertex normals (when tilt is given) lean by `tilt` radians towards +x.
Scene skyPlaneScene(const EnvironmentDesc& sky, float albedo,
                    std::optional<float> tilt = std::nullopt);
// A unit sphere seen from 3 units away through a field of view narrower than its silhouette.
Scene skySphereScene(const EnvironmentDesc& sky, float albedo);

// How a render disagrees with an image of the one colour `expected`, or "" when it agrees: every
// pixel and channel z-tested on the film's own variance (Šidák-corrected over all of them, plus a
// float-rounding allowance of 1e-5 relative where a pixel has no variance), and the image mean of
// each channel (Šidák over the three). Family-wise false-alarm rate 2α.
std::string disagreementWithConstant(const Film& film, const Color& expected, double alpha);
// Whether the image means would reveal a relative error `relative` of every channel of `expected`
// at false-alarm rate α: the power of the check above.
bool resolvesRelativeError(const Film& film, const Color& expected, double relative, double alpha);

}  // namespace strata::test
