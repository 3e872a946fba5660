#include "tests/support/sky.h"

#include <fmt/core.h>

#include <cmath>
#include <utility>

#include "tests/support/render.h"
#include "tests/support/stats.h"

namespace strata::test {

EnvironmentDesc mapSky(std::shared_ptr<const Texture> map, float scale, float rotation) {
  EnvironmentDesc sky;
  sky.map = std::move(map);
  sky.scale = scale;
  sky.rotationDegrees = rotation;
  return sky;
}

Scene skyScene(const EnvironmentDesc& sky, float albedo) {
  Scene scene;
  scene.name = "sky";
  Material white;
  white.name = "white";
  white.kind = DiffuseMaterial{Color(albedo)};
  scene.materials.push_back(white);
  scene.lights = {sky};
  scene.settings.width = scene.settings.height = 8;
  return scene;
}

Scene skyPlaneScene(const EnvironmentDesc& sky, float albedo, std::optional<float> tilt) {
  Scene scene = skyScene(sky, albedo);
  TriangleMesh& mesh = scene.mesh;
  mesh.positions = {{-10, 0, -10}, {10, 0, -10}, {10, 0, 10}, {-10, 0, 10}};
  mesh.triangles = {{0, 2, 1}, {0, 3, 2}};
  mesh.materialIds = {0, 0};
  if (tilt) {
    mesh.normals = {{std::sin(*tilt), std::cos(*tilt), 0}};
    mesh.normalIndices = {{0, 0, 0}, {0, 0, 0}};
  }
  scene.camera = {{0, 5, 0}, {0, 0, 0}, {0, 0, 1}, 30};
  return scene;
}

Scene skySphereScene(const EnvironmentDesc& sky, float albedo) {
  Scene scene = skyScene(sky, albedo);
  scene.spheres.push_back({{0, 0, 0}, 1, 0});
  scene.camera = {{0, 0, -3}, {0, 0, 0}, {0, 1, 0}, 20};
  return scene;
}

std::string disagreementWithConstant(const Film& film, const Color& expected, double alpha) {
  const double z = zThreshold(alpha, film.width() * film.height() * 3);
  for (int y = 0; y < film.height(); ++y)
    for (int x = 0; x < film.width(); ++x)
      for (int c = 0; c < 3; ++c) {
        const PixelStats& p = film.at(x, y);
        const double sigma = std::sqrt(p.varianceOfMean(c));
        if (std::fabs(p.mean[c] - expected[c]) > z * sigma + 1e-5 * std::fabs(expected[c]))
          return fmt::format("pixel ({}, {}) channel {}: {} against {}, σ = {:.3g}, z > {:.2f}", x,
                             y, c, p.mean[c], expected[c], sigma, z);
      }
  const double zMean = zThreshold(alpha, 3);
  for (int c = 0; c < 3; ++c) {
    const Estimate e = imageMean(film, c);
    const double sigma = std::sqrt(e.variance);
    if (std::fabs(e.mean - expected[c]) > zMean * sigma + 1e-5 * std::fabs(expected[c]))
      return fmt::format("image mean of channel {}: {} against {}, σ = {:.3g}, z > {:.2f}", c,
                         e.mean, expected[c], sigma, zMean);
  }
  return "";
}

bool resolvesRelativeError(const Film& film, const Color& expected, double relative, double alpha) {
  const double zMean = zThreshold(alpha, 3);
  for (int c = 0; c < 3; ++c) {
    const Estimate e = imageMean(film, c);
    if (!(std::fabs(e.mean - (1 + relative) * expected[c]) > zMean * std::sqrt(e.variance)))
      return false;
  }
  return true;
}

}  // namespace strata::test
