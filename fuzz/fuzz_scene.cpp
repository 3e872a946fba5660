// libFuzzer harness for the scene loader: loadScene() on hostile bytes must either return a
// well-formed Scene or throw InputError with one printable line. Anything else — a crash, an
// ASan/UBSan report, another exception, a multi-line or empty message, a Scene that breaks its
// own invariants — is a finding (abort).
//
// Input format: the bytes are split into up to three files at separator lines, a line that is
// exactly "----" (LF-terminated, or at the very end):
//
//   { "camera": …, "shapes": [{"type": "obj", "file": "mesh.obj"}] }     → scene.json
//   ----
//   mtllib mesh.mtl / v … / f …                                           → mesh.obj
//   ----
//   newmtl red / Kd …                                                     → mesh.mtl
//
// Part 1 is scene.json (the file loaded) — or, when the input begins with the line "pbrt", the rest
// of that part is scene.pbrt, a pbrt-v4 file (scene/pbrt_scene.h), whose PLY meshes (".ply") and
// included files (any other ".pbrt") are part 2. Part 2, when present, is served for mesh.obj and
// for any other path ending in ".obj", ".gltf" or ".glb"; part 3 likewise for ".mtl", ".bin",
// ".png" and ".hdr" (so the built-in scenes, whose meshes have other names, are seeds as they are,
// and a glTF's buffer or image is part 3). Separators after the second belong to the MTL. A file
// whose part is absent does not exist ("no such file"); a path ending in "/" or "." is a directory.
// Seeds: scripts/fuzz-smoke.sh assembles them from scenes/ and tests/corpus*.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "strata/core/error.h"
#include "strata/scene/camera.h"
#include "strata/scene/file_source.h"
#include "strata/scene/loader.h"

namespace {

using strata::InputError;

class MemoryFileSource : public strata::FileSource {
 public:
  std::string scene;
  bool pbrt = false;
  std::optional<std::string> obj, mtl;

  std::string read(const std::string& path) const override {
    const std::string normal = std::filesystem::path(path).lexically_normal().generic_string();
    if (normal.empty() || normal.back() == '/' || normal == "." || normal == "..")
      throw InputError(path, "", "is a directory, not a file");
    auto endsWith = [&](std::string_view suffix) {
      return normal.size() >= suffix.size() &&
             normal.compare(normal.size() - suffix.size(), suffix.size(), suffix) == 0;
    };
    if (normal == (pbrt ? "scene.pbrt" : "scene.json")) return scene;
    if ((endsWith(".obj") || endsWith(".gltf") || endsWith(".glb") || endsWith(".ply") ||
         endsWith(".pbrt")) &&
        obj)
      return *obj;
    if ((endsWith(".mtl") || endsWith(".bin") || endsWith(".png") || endsWith(".hdr")) && mtl)
      return *mtl;
    throw InputError(path, "", "no such file");
  }
};

MemoryFileSource split(std::string_view data) {
  std::vector<std::string> parts;
  size_t start = 0;
  for (size_t lineStart = 0; parts.size() < 2 && lineStart <= data.size();) {
    const size_t end = data.find('\n', lineStart);
    const std::string_view line = data.substr(
        lineStart, end == std::string_view::npos ? std::string_view::npos : end - lineStart);
    if (line == "----") {
      parts.emplace_back(data.substr(start, lineStart - start));
      start = end == std::string_view::npos ? data.size() : end + 1;
    }
    if (end == std::string_view::npos) break;
    lineStart = end + 1;
  }
  parts.emplace_back(data.substr(start));
  MemoryFileSource files;
  files.scene = parts[0];
  if (files.scene.starts_with("pbrt\n")) {
    files.pbrt = true;
    files.scene.erase(0, 5);
  }
  if (parts.size() > 1) files.obj = parts[1];
  if (parts.size() > 2) files.mtl = parts[2];
  return files;
}

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz_scene: FINDING: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

void check(bool ok, const char* what) {
  if (!ok) finding(std::string("scene invariant broken: ") + what);
}

bool finite(const strata::Vec3& v) { return strata::isFinite(v); }
bool inRange(const strata::Vec3& v) {
  return finite(v) && strata::maxComponent(strata::abs(v)) <= strata::kMaxCoordinate;
}

// What the renderer relies on once loadScene has returned.
void checkScene(const strata::Scene& scene) {
  const strata::Settings& s = scene.settings;
  check(s.width >= 1 && s.width <= strata::kMaxFilmSide, "film width");
  check(s.height >= 1 && s.height <= strata::kMaxFilmSide, "film height");
  check(static_cast<long long>(s.width) * s.height <= strata::kMaxFilmPixels, "film pixels");
  check(s.spp >= 1 && s.spp <= strata::kMaxSpp, "spp");
  check(s.maxDepth >= 0 && s.maxDepth <= strata::kMaxDepth, "max_depth");
  auto unit = [](const strata::Color& c) {
    return finite(c) && strata::minComponent(c) >= 0 && strata::maxComponent(c) <= 1;
  };
  for (const strata::Material& m : scene.materials) {
    if (const auto* d = m.as<strata::DiffuseMaterial>()) check(unit(d->albedo), "albedo");
    if (const auto* r = m.as<strata::MirrorMaterial>()) check(unit(r->reflectance), "reflectance");
    if (const auto* g = m.as<strata::GlossyMaterial>()) {
      check(unit(g->reflectance), "reflectance");
      check(g->roughness > 0 && g->roughness <= 1, "roughness");
    }
    if (const auto* d = m.as<strata::DielectricMaterial>())
      check(d->ior >= 1 && d->ior <= 4, "ior");
    if (const auto* p = m.as<strata::MetallicRoughnessMaterial>()) {
      check(unit(p->baseColor), "base colour");
      check(p->metallic >= 0 && p->metallic <= 1, "metallic");
      check(p->roughness >= 0 && p->roughness <= 1, "roughness");
    }
    check(finite(m.emission) && strata::minComponent(m.emission) >= 0, "emission");
    const strata::MaterialTextures& t = m.textures;
    for (int index : {t.baseColor, t.metallicRoughness, t.normal, t.emission})
      check(index == strata::MaterialTextures::kNone ||
                (index >= 0 && size_t(index) < scene.textures.size()),
            "texture index");
    check(std::isfinite(t.normalScale) && std::isfinite(t.alphaCutoff), "texture factors");
  }
  for (const auto& texture : scene.textures)
    check(texture && texture->width() > 0 && texture->height() > 0, "texture size");
  for (const strata::LightDesc& desc : scene.lights)
    std::visit(
        [&](const auto& light) {
          if constexpr (requires { light.emitter; }) {
            const strata::PunctualEmitter& e = light.emitter;
            check(inRange(e.position), "light position");
            check(finite(e.direction) && std::abs(strata::length(e.direction) - 1) < 1e-3f,
                  "light direction");
            check(finite(e.intensity) && strata::minComponent(e.intensity) >= 0, "intensity");
          } else {
            check(finite(light.radiance) && strata::minComponent(light.radiance) >= 0 &&
                      std::isfinite(light.scale) && light.scale >= 0,
                  "sky radiance");
          }
        },
        desc);
  const strata::TriangleMesh& mesh = scene.mesh;
  check(mesh.materialIds.size() == mesh.triangles.size(), "one material per triangle");
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    check(mesh.materialIds[t] < scene.materials.size(), "triangle material id");
    for (int k = 0; k < 3; ++k) {
      check(mesh.triangles[t][k] < mesh.positions.size(), "vertex index");
      check(inRange(mesh.vertex(t, k)), "vertex of a kept triangle");
    }
    const strata::Vec3 n =
        strata::cross(mesh.vertex(t, 1) - mesh.vertex(t, 0), mesh.vertex(t, 2) - mesh.vertex(t, 0));
    check(strata::length(n) > 0 && std::isfinite(strata::length(n)), "triangle area");
  }
  for (const strata::Sphere& sphere : scene.spheres) {
    check(inRange(sphere.center), "sphere centre");
    check(sphere.radius > 0 && sphere.radius <= strata::kMaxCoordinate, "sphere radius");
    check(sphere.materialId < scene.materials.size(), "sphere material id");
  }
  // Every camera ray must be one Embree accepts: finite, origin in range, unit direction.
  const strata::Camera camera(scene.camera, s.width, s.height);
  for (const auto& [x, y] : {std::pair{0, 0}, std::pair{s.width - 1, s.height - 1}}) {
    const strata::Ray ray = camera.generateRay({x, y}, {{0.5f, 0.5f}, {}, 0});
    check(inRange(ray.origin), "camera ray origin");
    check(finite(ray.direction) && std::abs(strata::length(ray.direction) - 1) < 1e-3f,
          "camera ray direction");
  }
}

void checkMessage(const std::string& what) {
  if (what.empty()) finding("InputError with an empty message");
  for (const char c : what)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      finding("InputError message with a control character (not one printable line): " + what);
  if (what.find(": ") == std::string::npos) finding("InputError message without FILE: — " + what);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const MemoryFileSource files = split(std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    const strata::Scene scene = strata::loadScene(files, files.pbrt ? "scene.pbrt" : "scene.json");
    checkScene(scene);
  } catch (const InputError& e) {
    checkMessage(e.what());  // expected: bad input, reported as one line
  } catch (const std::exception& e) {
    finding(std::string("unexpected exception: ") + e.what());
  }
  return 0;
}
