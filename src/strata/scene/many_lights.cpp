#include "strata/scene/many_lights.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <unordered_map>
#include <vector>

#include "strata/core/error.h"
#include "strata/core/hash.h"

namespace strata {

namespace {

constexpr int kMaxLights = 65536;

// Where each emitter quad lies out from its surface: 1 cm, plus 1 mm for every layer of the
// earlier quads on the same surface it overlaps. Overlapping emitters must not be coplanar — NEE
// would add the emission of both where a ray can only ever hit one — and 1 mm is more than a
// shadow ray's slack (1e-4 of its length) across the room. A grid of 10 cm cells finds them.
class Layers {
 public:
  // Quad [u, u + du] × [v, v + dv] on surface `surface`: its distance out from it.
  float place(int surface, float u, float v, float du, float dv) {
    const Rect r{u, v, u + du, v + dv, 0};
    int layer = 0;
    forEachCell(surface, r, [&](std::vector<uint32_t>& cell) {
      for (uint32_t other : cell) {
        const Rect& o = placed_[other];
        if (r.u0 < o.u1 && o.u0 < r.u1 && r.v0 < o.v1 && o.v0 < r.v1)
          layer = std::max(layer, o.layer + 1);
      }
    });
    placed_.push_back({r.u0, r.v0, r.u1, r.v1, layer});
    forEachCell(surface, r,
                [&](std::vector<uint32_t>& cell) { cell.push_back(uint32_t(placed_.size() - 1)); });
    return 0.01f + 0.001f * float(layer);
  }

 private:
  struct Rect {
    float u0, v0, u1, v1;
    int layer;
  };
  template <class F>
  void forEachCell(int surface, const Rect& r, F&& f) {
    constexpr float kCell = 0.1f;
    for (auto cu = int64_t(std::floor(r.u0 / kCell)); cu <= int64_t(std::floor(r.u1 / kCell)); ++cu)
      for (auto cv = int64_t(std::floor(r.v0 / kCell)); cv <= int64_t(std::floor(r.v1 / kCell));
           ++cv)
        f(cells_[hashCombine(hashCombine(uint64_t(surface), uint64_t(cu)), uint64_t(cv))]);
  }
  std::unordered_map<uint64_t, std::vector<uint32_t>> cells_;
  std::vector<Rect> placed_;
};

Scene manyLights(int count, bool sun) {
  Scene scene;
  scene.camera = {{0, 1.5f, 4.2f}, {0, 1.0f, 0}, {0, 1, 0}, 55};
  scene.settings.width = 320;
  scene.settings.height = 240;
  scene.settings.spp = 64;
  scene.settings.maxDepth = 8;
  const uint32_t wall = addDiffuseMaterial(scene, "wall", Color(0.6f), Color(0.0f));
  // Room: floor y = 0, back wall z = −2, side walls x = ±3, ceiling y = 3 (all facing inwards).
  addQuad(scene, {-3, 0, -2}, {0, 0, 5}, {6, 0, 0}, wall);  // floor
  addQuad(scene, {-3, 0, -2}, {6, 0, 0}, {0, 3, 0}, wall);  // back
  addQuad(scene, {-3, 0, -2}, {0, 3, 0}, {0, 0, 5}, wall);  // left
  addQuad(scene, {3, 0, -2}, {0, 0, 5}, {0, 3, 0}, wall);   // right
  addQuad(scene, {-3, 3, -2}, {6, 0, 0}, {0, 0, 5}, wall);  // ceiling
  // An open box (no top) on the floor: lights inside it reach the room only through its opening.
  const Vec3 lo(0.8f, 0, -1.2f);
  constexpr float kBox = 0.8f, kBoxHeight = 0.6f;
  addQuad(scene, lo, {kBox, 0, 0}, {0, kBoxHeight, 0}, wall);
  addQuad(scene, lo + Vec3(0, 0, kBox), {0, kBoxHeight, 0}, {kBox, 0, 0}, wall);
  addQuad(scene, lo, {0, kBoxHeight, 0}, {0, 0, kBox}, wall);
  addQuad(scene, lo + Vec3(kBox, 0, 0), {0, 0, kBox}, {0, kBoxHeight, 0}, wall);
  scene.spheres.push_back({{-1.0f, 0.5f, -0.6f}, 0.5f, wall});

  const uint64_t seed = hashBytes("many-lights");
  auto uniform = [&](int light, int k) {
    return toUnitFloat(counterBits(hashCombine(seed, uint64_t(light)), uint64_t(k)));
  };
  Layers layers;
  for (int i = 0; i < count; ++i) {
    const float size = 0.02f + 0.06f * uniform(i, 0);
    const float le = std::pow(10.0f, -1.0f + 3.0f * uniform(i, 1));
    Color colour(le);
    if (uniform(i, 2) < 0.25f) {  // a quarter coloured: one primary channel dominates
      const int c = int(uniform(i, 3) * 3);
      colour = Color(0.1f * le);
      (c == 0 ? colour.x : c == 1 ? colour.y : colour.z) = le;
    }
    const uint32_t m = addDiffuseMaterial(scene, "light" + std::to_string(i), Color(0.0f), colour);
    const float kind = uniform(i, 4), u = uniform(i, 5), v = uniform(i, 6);
    if (kind < 0.1f) {  // close to the back wall, facing the room
      const float x = -2.9f + 5.8f * u, y = 0.1f + 2.7f * v;
      addQuad(scene, {x, y, -2 + layers.place(0, x, y, size, size)}, {size, 0, 0}, {0, size, 0}, m);
    } else if (kind < 0.3f) {  // inside the open box, on its floor, facing up
      const float x = lo.x + 0.05f + 0.65f * u, z = lo.z + 0.05f + 0.65f * v;
      addQuad(scene, {x, lo.y + layers.place(1, x, z, size, size), z}, {0, 0, size}, {size, 0, 0},
              m);
    } else {  // under the ceiling, facing down
      const float x = -2.9f + 5.8f * u, z = -1.9f + 4.7f * v;
      addQuad(scene, {x, 3 - layers.place(2, x, z, size, size), z}, {size, 0, 0}, {0, 0, size}, m);
    }
  }
  if (sun) {
    const uint32_t m = addDiffuseMaterial(scene, "sun", Color(0.0f), Color(30.0f, 28.0f, 24.0f));
    // Below the small lights it overlaps, as they are below one another.
    addQuad(scene, {-0.5f, 3 - layers.place(2, -0.5f, -0.5f, 1, 1), -0.5f}, {1, 0, 0}, {0, 0, 1},
            m);
  }
  return scene;
}

}  // namespace

uint32_t addDiffuseMaterial(Scene& scene, const std::string& name, const Color& albedo,
                            const Color& emission, bool twoSided) {
  Material m;
  m.name = name;
  m.kind = DiffuseMaterial{albedo};
  m.emission = emission;
  m.emissionTwoSided = twoSided;
  scene.materials.push_back(m);
  return uint32_t(scene.materials.size() - 1);
}

void addQuad(Scene& scene, const Vec3& p, const Vec3& a, const Vec3& b, uint32_t material) {
  TriangleMesh& mesh = scene.mesh;
  const auto base = uint32_t(mesh.positions.size());
  mesh.positions.insert(mesh.positions.end(), {p, p + a, p + a + b, p + b});
  mesh.triangles.push_back({base, base + 1, base + 2});
  mesh.triangles.push_back({base, base + 2, base + 3});
  mesh.materialIds.insert(mesh.materialIds.end(), {material, material});
}

std::optional<Scene> generatedScene(const std::string& name) {
  for (const auto& [prefix, sun] : {std::pair{"many-lights:", false}, {"many-lights-sun:", true}}) {
    const std::string p = prefix;
    if (name.rfind(p, 0) != 0) continue;
    const std::string digits = name.substr(p.size());
    int count = 0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), count);
    if (ec != std::errc() || end != digits.data() + digits.size() || count < 1 ||
        count > kMaxLights)
      throw InputError(
          name, "",
          "the light count must be a whole number from 1 to " + std::to_string(kMaxLights));
    Scene scene = manyLights(count, sun);
    scene.name = name;
    scene.contentHash = hashBytes(name);
    return scene;
  }
  return std::nullopt;
}

}  // namespace strata
