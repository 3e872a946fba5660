#include "strata/scene/loader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <memory>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "strata/core/error.h"
#include "strata/core/hash.h"
#include "strata/samplers/registry.h"
#include "strata/scene/builtin_scenes.h"
#include "strata/scene/camera.h"
#include "strata/scene/gltf_scene.h"
#include "strata/scene/json_reader.h"
#include "strata/scene/many_lights.h"
#include "strata/scene/obj_mesh.h"
#include "strata/scene/pbrt_scene.h"
#include "strata/scene/printable.h"
#include "strata/textures/texture.h"

namespace strata {

namespace {

CameraPose parsePose(const JsonNode& node) {
  return {node.at("position").vec3(-kMaxCoordinate, kMaxCoordinate),
          node.at("look_at").vec3(-kMaxCoordinate, kMaxCoordinate),
          node.at("up").vec3(-kMaxCoordinate, kMaxCoordinate)};
}

// Checked by the camera itself, so the loader refuses exactly what the camera cannot build.
void checkPose(const JsonNode& node, CameraProblem problem, const char* when) {
  switch (problem) {
    case CameraProblem::LookAtEqualsPosition:
      node.at("look_at").fail(std::string("must differ from the camera position") + when);
    case CameraProblem::UpParallel:
      node.at("up").fail(std::string("must not be zero or parallel to the viewing direction") +
                         when);
    case CameraProblem::None:
      break;
  }
}

CameraDesc parseCamera(const JsonNode& node) {
  node.allowOnly({"type", "position", "look_at", "up", "fov_y", "aperture_radius", "focus_distance",
                  "shutter", "end"});
  const JsonNode type = node.at("type");
  if (type.string() != "perspective") type.fail("unknown camera type (expected \"perspective\")");
  CameraDesc camera;
  const CameraPose start = parsePose(node);
  camera.position = start.position;
  camera.lookAt = start.lookAt;
  camera.up = start.up;
  camera.fovYDegrees = static_cast<float>(node.at("fov_y").number(1e-3, 179.0));
  if (auto a = node.find("aperture_radius"))
    camera.apertureRadius = static_cast<float>(a->number(0, kMaxCoordinate));
  if (auto f = node.find("focus_distance"))
    camera.focusDistance = static_cast<float>(f->number(1e-6, kMaxCoordinate));
  checkPose(node, cameraProblem(start), "");
  if (auto shutter = node.find("shutter")) {
    const std::vector<JsonNode> ends =
        shutter->isArray() ? shutter->elements() : std::vector<JsonNode>{};
    if (ends.size() != 2) shutter->fail("must be [open, close], two times within [0, 1]");
    camera.shutterOpen = static_cast<float>(ends[0].number(0, 1));
    camera.shutterClose = static_cast<float>(ends[1].number(camera.shutterOpen, 1));
  }
  if (auto end = node.find("end")) {
    end->allowOnly({"position", "look_at", "up"});
    camera.end = parsePose(*end);
    checkPose(*end, cameraMotionProblem(start, *camera.end),
              " at every time of the camera's motion");
  }
  return camera;
}

// A shape's optional "motion": {"translate": [x, y, z]}, its displacement from time 0 to 1.
Vec3 parseMotion(const JsonNode& shape) {
  const std::optional<JsonNode> motion = shape.find("motion");
  if (!motion) return Vec3(0.0f);
  motion->allowOnly({"translate"});
  return motion->at("translate").vec3(-kMaxCoordinate, kMaxCoordinate);
}

void parseFilm(const JsonNode& node, Settings& settings) {
  node.allowOnly({"width", "height"});
  settings.width = static_cast<int>(node.at("width").integer(1, kMaxFilmSide));
  settings.height = static_cast<int>(node.at("height").integer(1, kMaxFilmSide));
  if (static_cast<long long>(settings.width) * settings.height > kMaxFilmPixels)
    node.fail("film of " + std::to_string(settings.width) + "x" + std::to_string(settings.height) +
              " pixels exceeds the limit of " + std::to_string(kMaxFilmPixels) + " pixels");
}

void parseRender(const JsonNode& node, Scene& scene) {
  node.allowOnly({"spp", "max_depth", "seed", "sampler"});
  Settings& settings = scene.settings;
  settings.spp = static_cast<int>(node.at("spp").integer(1, kMaxSpp));
  settings.maxDepth = static_cast<int>(node.at("max_depth").integer(0, kMaxDepth));
  if (auto seed = node.find("seed")) settings.seed = seed->integer(0, kMaxSeed);
  if (auto sampler = node.find("sampler")) {
    const std::string name = sampler->string();
    if (!isSamplerName(name)) {
      std::string names;
      for (const SamplerInfo& info : samplerInfos())
        names += (names.empty() ? "" : ", ") + std::string(info.name);
      sampler->fail("unknown sampler \"" + name + "\" (expected " + names + ")");
    }
    if (const auto problem =
            samplerConfigProblem(name, {0, settings.spp, {settings.width, settings.height}}))
      node.at("spp").fail("the " + name + " sampler " + *problem);
    scene.sampler = name;
  }
}

// A kind's parameters (core/parameter_reader.h), read from its JSON object; files are relative to
// the scene file.
class JsonParameterReader : public ParameterReader {
 public:
  JsonParameterReader(const JsonNode& node, const FileSource& files, const std::string& scenePath)
      : node_(node), files_(files), scenePath_(scenePath) {}
  bool has(std::string_view field) const override { return node_.has(std::string(field)); }
  Color color(std::string_view field, float min, float max) const override {
    return node_.at(std::string(field)).vec3(min, max);
  }
  Vec3 vector(std::string_view field, double min, double max) const override {
    return node_.at(std::string(field)).vec3(min, max);
  }
  float number(std::string_view field, double min, double max) const override {
    return static_cast<float>(node_.at(std::string(field)).number(min, max));
  }
  size_t choice(std::string_view field,
                std::initializer_list<std::string_view> options) const override {
    const JsonNode value = node_.at(std::string(field));
    const std::string& chosen = value.string();
    std::string list;
    size_t index = 0;
    for (std::string_view o : options) {
      if (chosen == o) return index;
      list += (list.empty() ? "\"" : ", \"") + std::string(o) + "\"";
      ++index;
    }
    value.fail("must be one of " + list);
  }
  NamedFile file(std::string_view field, std::string_view what) const override {
    const JsonNode name = node_.at(std::string(field));
    if (name.string().empty()) name.fail("must name a file");
    NamedFile file{resolveRelative(scenePath_, name.string()), {}};
    try {
      file.bytes = files_.read(file.path);
    } catch (const InputError& e) {
      name.fail("cannot read " + std::string(what) + ": " + e.what());
    }
    return file;
  }
  [[noreturn]] void fail(std::string_view field, const std::string& message) const override {
    if (field.empty()) node_.fail(message);
    node_.at(std::string(field)).fail(message);
  }

 private:
  const JsonNode& node_;
  const FileSource& files_;
  const std::string& scenePath_;
};

// The alternative of the kind list `Kinds` (a variant: MaterialKind, LightDesc) whose kName is
// `type`, read by its own read() from `node`, which may hold its kFields and `extraFields`.
template <class Kinds, size_t I = 0>
std::optional<Kinds> readKind(const std::string& type, const JsonNode& node,
                              const ParameterReader& reader,
                              std::initializer_list<const char*> extraFields) {
  if constexpr (I == std::variant_size_v<Kinds>) {
    return std::nullopt;
  } else {
    using K = std::variant_alternative_t<I, Kinds>;
    if (type != K::kName) return readKind<Kinds, I + 1>(type, node, reader, extraFields);
    std::vector<const char*> allowed = extraFields;
    allowed.insert(allowed.end(), K::kFields.begin(), K::kFields.end());
    node.allowOnly(allowed);
    return Kinds(K::read(reader));
  }
}

// "a, b or c": the kind names of the kind list `Kinds`.
template <class Kinds>
std::string kindNames() {
  return [&]<size_t... I>(std::index_sequence<I...>) {
    const std::string_view names[] = {std::variant_alternative_t<I, Kinds>::kName...};
    std::string list;
    for (size_t i = 0; i < std::size(names); ++i)
      list += (i == 0 ? "" : i + 1 == std::size(names) ? " or " : ", ") + std::string(names[i]);
    return list;
  }
  (std::make_index_sequence<std::variant_size_v<Kinds>>());
}

// The kind named by the node's "type", or an error listing the kinds there are.
template <class Kinds>
Kinds readTypedKind(const JsonNode& node, const ParameterReader& reader, std::string_view what,
                    std::initializer_list<const char*> extraFields) {
  const JsonNode type = node.at("type");
  const std::string t = type.string();
  const std::optional<Kinds> kind = readKind<Kinds>(t, node, reader, extraFields);
  if (!kind)
    type.fail("unknown " + std::string(what) + " type \"" + t + "\" (expected " +
              kindNames<Kinds>() + ")");
  return *kind;
}

Material parseMaterial(const FileSource& files, const std::string& scenePath,
                       const std::string& name, const JsonNode& node) {
  Material m;
  m.name = name;
  m.kind = readTypedKind<MaterialKind>(node, JsonParameterReader(node, files, scenePath),
                                       "material", {"type", "emission"});
  if (auto emission = node.find("emission")) m.emission = emission->vec3(0.0f, kMaxSceneValue);
  return m;
}

std::optional<uint32_t> findMaterial(const Scene& scene, const std::string& name) {
  for (uint32_t i = 0; i < scene.materials.size(); ++i)
    if (scene.materials[i].name == name) return i;
  return std::nullopt;
}

uint32_t requireMaterial(const Scene& scene, const JsonNode& node, size_t sceneMaterialCount) {
  const std::optional<uint32_t> id = findMaterial(scene, node.string());
  if (!id || *id >= sceneMaterialCount)
    node.fail("no material named \"" + node.string() + "\" in materials");
  return *id;
}

void parseSphere(const JsonNode& node, size_t sceneMaterialCount, Scene& scene) {
  node.allowOnly({"type", "center", "radius", "material", "motion"});
  Sphere sphere;
  sphere.center = node.at("center").vec3(-kMaxCoordinate, kMaxCoordinate);
  sphere.motion = parseMotion(node);
  sphere.radius = static_cast<float>(node.at("radius").number(1e-20, kMaxCoordinate));
  sphere.materialId = requireMaterial(scene, node.at("material"), sceneMaterialCount);
  scene.spheres.push_back(sphere);
}

// {"type": "gltf", "file": F}: the glTF's meshes, materials, textures and punctual lights; its
// first camera is kept in case the scene file gives none.
void parseGltfShape(const FileSource& files, const std::string& scenePath, const JsonNode& node,
                    Scene& scene, std::optional<GltfCamera>& camera) {
  node.allowOnly({"type", "file"});
  const JsonNode file = node.at("file");
  if (file.string().empty()) file.fail("must name a file");
  const std::string path = resolveRelative(scenePath, file.string());
  std::string content;
  try {
    content = files.read(path);
  } catch (const InputError& e) {
    file.fail(std::string("cannot read the glTF file: ") + e.what());
  }
  const std::optional<GltfCamera> found = appendGltf(files, path, content, scene);
  if (!camera) camera = found;
  // Earlier shapes moved: this one stands still (one motion per position).
  if (scene.mesh.moves()) scene.mesh.motions.resize(scene.mesh.positions.size(), Vec3(0.0f));
}

void parseShape(const FileSource& files, const std::string& scenePath, const JsonNode& node,
                size_t sceneMaterialCount, Scene& scene, std::optional<GltfCamera>& gltfCamera) {
  const JsonNode type = node.at("type");
  const std::string t = type.string();
  if (t == "sphere") return parseSphere(node, sceneMaterialCount, scene);
  if (t == "gltf") return parseGltfShape(files, scenePath, node, scene, gltfCamera);
  if (t != "obj")
    type.fail("unknown shape type \"" + t + "\" (expected \"obj\", \"gltf\" or \"sphere\")");
  node.allowOnly({"type", "file", "material", "motion"});
  const Vec3 motion = parseMotion(node);

  std::optional<uint32_t> material;
  if (auto m = node.find("material")) material = requireMaterial(scene, *m, sceneMaterialCount);
  const JsonNode file = node.at("file");
  const std::string relative = file.string();
  if (relative.empty()) file.fail("must name a file");
  const std::string objPath = resolveRelative(scenePath, relative);

  ObjMaterialResolver resolver;
  resolver.fromScene = [&](const std::string& name) -> std::optional<uint32_t> {
    auto id = findMaterial(scene, name);
    return id && *id < sceneMaterialCount ? id : std::nullopt;
  };
  resolver.addMtlMaterial = [&](const Material& m) {
    scene.materials.push_back(m);
    return static_cast<uint32_t>(scene.materials.size() - 1);
  };
  std::string content;
  try {
    content = files.read(objPath);
  } catch (const InputError& e) {
    file.fail(std::string("cannot read the mesh: ") + e.what());
  }
  const size_t firstPosition = scene.mesh.positions.size();
  appendObjMesh(files, objPath, content, material, resolver, scene);
  // Each OBJ appends its own positions, so a translation moves exactly this shape.
  if (motion != Vec3(0.0f) || scene.mesh.moves())
    scene.mesh.motions.resize(scene.mesh.positions.size(), Vec3(0.0f));
  if (motion != Vec3(0.0f))
    std::fill(scene.mesh.motions.begin() + long(firstPosition), scene.mesh.motions.end(), motion);
}

// The camera fields every scene may give that change nothing in this one: a focus distance
// without a lens, a shutter while nothing moves. (Every other field the loader accepts has an
// effect: allowOnly refuses the rest.)
void warnIneffectiveCameraFields(const std::string& path, const JsonNode& camera, Scene& scene) {
  if (camera.has("focus_distance") && !(scene.camera.apertureRadius > 0))
    scene.warnings.push_back(path +
                             ": camera.focus_distance: has no effect without "
                             "camera.aperture_radius > 0 (a pinhole camera is sharp at every "
                             "distance)");
  const bool moves = scene.camera.end || scene.mesh.moves() ||
                     std::any_of(scene.spheres.begin(), scene.spheres.end(),
                                 [](const Sphere& s) { return s.motion != Vec3(0.0f); });
  if (camera.has("shutter") && !moves)
    scene.warnings.push_back(path +
                             ": camera.shutter: has no effect, nothing in the scene moves (no "
                             "camera.end, no shape's motion)");
}

Scene loadSceneUnchecked(const FileSource& files, const std::string& path) {
  const JsonNode root = JsonNode::parse(files.read(path), path);
  if (!root.isObject()) root.fail("a scene file must be a JSON object");
  root.allowOnly({"camera", "film", "render", "materials", "shapes", "environment", "lights"});

  Scene scene;
  scene.name = path;
  if (root.has("camera")) scene.camera = parseCamera(root.at("camera"));
  parseFilm(root.at("film"), scene.settings);
  parseRender(root.at("render"), scene);
  // "environment": {…} is the sky alone, an environment light without its "type".
  if (auto environment = root.find("environment")) {
    const JsonParameterReader reader(*environment, files, path);
    scene.lights.push_back(
        *readKind<LightDesc>(std::string(EnvironmentDesc::kName), *environment, reader, {}));
  }
  if (auto lights = root.find("lights"))
    for (const JsonNode& light : lights->elements())
      scene.lights.push_back(readTypedKind<LightDesc>(
          light, JsonParameterReader(light, files, path), "light", {"type"}));
  if (auto materials = root.find("materials"))
    for (const auto& [name, node] : materials->members())
      scene.materials.push_back(parseMaterial(files, path, name, node));
  const size_t sceneMaterialCount = scene.materials.size();
  std::optional<GltfCamera> gltfCamera;
  if (auto shapes = root.find("shapes"))
    for (const JsonNode& shape : shapes->elements())
      parseShape(files, path, shape, sceneMaterialCount, scene, gltfCamera);
  if (!root.has("camera")) {
    if (!gltfCamera) root.at("camera");  // fails: "missing camera" (no glTF gave one)
    scene.camera = gltfCamera->camera;
  } else {
    warnIneffectiveCameraFields(path, root.at("camera"), scene);
  }
  return scene;
}

bool isGltfPath(const std::string& path) {
  auto endsWith = [&](std::string_view ext) {
    return path.size() >= ext.size() &&
           std::equal(ext.rbegin(), ext.rend(), path.rbegin(),
                      [](char a, char b) { return a == std::tolower((unsigned char)b); });
  };
  return endsWith(".gltf") || endsWith(".glb");
}

// A glTF file given as the scene: its first camera (or one framing its bounds from +z), a film
// 512 pixels wide at the camera's aspect ratio, the default render settings, and — when the file
// has no punctual light (glTF has no environment) — a white sky of radiance 1, even where some
// material emits, so that the model is seen (with a warning).
Scene loadGltfAsScene(const FileSource& files, const std::string& path) {
  Scene scene;
  scene.name = path;
  const std::optional<GltfCamera> camera = appendGltf(files, path, files.read(path), scene);
  if (camera) {
    scene.camera = camera->camera;
  } else {
    Vec3 lo(std::numeric_limits<float>::infinity()), hi(-lo);
    for (const Vec3& p : scene.mesh.positions) lo = min(lo, p), hi = max(hi, p);
    if (!(lo.x <= hi.x)) lo = hi = Vec3(0.0f);
    const Vec3 center = (lo + hi) * 0.5f;
    const float radius = std::max(0.5f * length(hi - lo), 1e-3f);
    scene.camera.fovYDegrees = 40;
    scene.camera.lookAt = center;
    scene.camera.position = center + Vec3(0, 0, radius / std::tan(20 * kPi / 180) * 1.1f);
    scene.warnings.push_back(path + ": no camera: looking at the model from +z");
  }
  const float aspect = camera && camera->aspect > 0 ? camera->aspect : 1.0f;
  scene.settings.width = 512;
  scene.settings.height = std::clamp(int(std::lround(512 / aspect)), 1, kMaxFilmSide);
  // Emissive materials do not count as the scene's lighting: a glowing label or screen lights
  // little of a model, and renderers light such a file by their default world too. (A glTF's
  // lights are its punctual ones.)
  if (scene.lights.empty()) {
    scene.lights.push_back(EnvironmentDesc{});
    scene.warnings.push_back(path + ": no punctual lights and no environment: lit by a white sky " +
                             "of radiance 1");
  }
  return scene;
}

// Messages quote the input (JSON keys and strings, file names, usemtl names): one with a newline
// or an escape sequence in it must still reach the user as one printable line.
[[noreturn]] void rethrowPrintable(const InputError& e) {
  const std::string what = e.what();
  // InputError joins its parts with ": ", so splitting at the first one and joining the halves
  // again reproduces the message exactly, now escaped.
  const size_t colon = what.find(": ");
  if (colon == std::string::npos) throw InputError(printable(what), "", "invalid input");
  throw InputError(printable(what.substr(0, colon)), "", printable(what.substr(colon + 2)));
}

// Reads through another FileSource and hashes everything read, in order (Scene::contentHash).
class HashingFileSource : public FileSource {
 public:
  explicit HashingFileSource(const FileSource& files) : files_(files) {}
  std::string read(const std::string& path) const override {
    std::string content = files_.read(path);
    hash = hashCombine(hash, hashBytes(content));
    return content;
  }
  mutable uint64_t hash = 0;

 private:
  const FileSource& files_;
};

}  // namespace

Scene loadScene(const FileSource& files, const std::string& path) {
  try {
    const HashingFileSource hashing(files);
    Scene scene = isGltfPath(path)   ? loadGltfAsScene(hashing, path)
                  : isPbrtPath(path) ? loadPbrtScene(hashing, path)
                                     : loadSceneUnchecked(hashing, path);
    scene.contentHash = hashing.hash;
    return scene;
  } catch (const InputError& e) {
    rethrowPrintable(e);
  }
}

Scene loadSceneByPathOrName(const std::string& pathOrName) {
  const bool looksLikePath = pathOrName.find('/') != std::string::npos ||
                             pathOrName.find('.') != std::string::npos ||
                             std::filesystem::exists(pathOrName);
  if (looksLikePath) return loadScene(DiskFileSource(), pathOrName);
  if (std::optional<Scene> generated = generatedScene(pathOrName)) return std::move(*generated);
  for (const std::string& name : builtinSceneNames())
    if (name == pathOrName) {
      Scene scene = loadScene(EmbeddedFileSource(), builtinScenePath(name));
      scene.name = name;
      return scene;
    }
  std::string names;
  for (const std::string& name : builtinSceneNames()) names += (names.empty() ? "" : ", ") + name;
  names += ", many-lights:N, many-lights-sun:N";
  throw InputError(printable(pathOrName), "",
                   "no such scene file or built-in scene (built-ins: " + names + ")");
}

}  // namespace strata
