#include "strata/scene/pbrt_scene.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <span>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "strata/core/error.h"
#include "strata/samplers/registry.h"
#include "strata/scene/camera.h"
#include "strata/scene/loader.h"
#include "strata/scene/pbrt_sky.h"
#include "strata/scene/pbrt_spectrum.h"
#include "strata/scene/pbrt_tokenizer.h"
#include "strata/scene/pbrt_transform.h"
#include "strata/scene/ply_mesh.h"
#include "strata/scene/scene_texture.h"

namespace strata {

namespace {

constexpr int kMaxIncludeDepth = 32;
// Flattened instances copy triangles: beyond this many the scene is refused rather than the
// process running out of memory (2^27 triangles take about 6 GiB with their positions).
constexpr size_t kMaxTriangles = size_t(1) << 27;
// Tessellation of disks and cylinders (pbrt's analytic quadrics): segments around the axis.
constexpr int kQuadricSegments = 64;

bool isNumericType(const std::string& t) {
  static const std::set<std::string> kTypes = {"integer", "float", "point2",   "vector2", "point3",
                                               "vector3", "point", "vector",   "normal",  "normal3",
                                               "rgb",     "color", "blackbody"};
  return kTypes.count(t) > 0;
}
bool isKnownType(const std::string& t) {
  return isNumericType(t) || t == "spectrum" || t == "bool" || t == "string" || t == "texture";
}

// A directive's parameter list, read by name; each lookup marks the parameter used, and
// PbrtImporter warns about the ones no lookup touched.
class PbrtParams {
 public:
  PbrtParams() = default;
  explicit PbrtParams(std::vector<PbrtParam> list) : list_(std::move(list)) {}

  const PbrtParam* find(std::string_view name) const {
    for (const PbrtParam& p : list_)
      if (p.name == name) {
        p.used = true;
        return &p;
      }
    return nullptr;
  }
  bool has(std::string_view name) const {
    for (const PbrtParam& p : list_)
      if (p.name == name) return true;
    return false;
  }
  [[noreturn]] static void fail(const PbrtParam& p, const std::string& message) {
    throw InputError(p.file, p.place, "\"" + p.type + " " + p.name + "\": " + message);
  }
  const PbrtParam* numeric(std::string_view name, std::initializer_list<std::string_view> types,
                           size_t multiple) const {
    const PbrtParam* p = find(name);
    if (!p) return nullptr;
    if (std::find(types.begin(), types.end(), p->type) == types.end()) {
      std::string list;
      for (std::string_view t : types) list += (list.empty() ? "" : " or ") + std::string(t);
      fail(*p, "must be of type " + list);
    }
    if (p->numbers.empty() || p->numbers.size() % multiple != 0)
      fail(*p, "expected " + (multiple == 1
                                  ? std::string("numbers")
                                  : "a multiple of " + std::to_string(multiple) + " numbers"));
    return p;
  }
  double number(std::string_view name, double fallback, double min, double max) const {
    const PbrtParam* p = numeric(name, {"float", "integer"}, 1);
    if (!p) return fallback;
    if (p->numbers.size() != 1) fail(*p, "expected one value");
    const double v = p->numbers[0];
    if (!(v >= min && v <= max))
      fail(*p, "must lie in [" + shortNumber(min) + ", " + shortNumber(max) + "]");
    return v;
  }
  int integer(std::string_view name, int fallback, int min, int max) const {
    const PbrtParam* p = numeric(name, {"integer"}, 1);
    if (!p) return fallback;
    if (p->numbers.size() != 1) fail(*p, "expected one value");
    const double v = p->numbers[0];
    if (!(v >= min && v <= max))
      fail(*p, "must lie in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
    return int(v);
  }
  std::optional<std::string> string(std::string_view name) const {
    const PbrtParam* p = find(name);
    if (!p) return std::nullopt;
    if (p->type != "string" || p->strings.size() != 1) fail(*p, "expected one string");
    return p->strings[0];
  }
  bool boolean(std::string_view name, bool fallback) const {
    const PbrtParam* p = find(name);
    if (!p) return fallback;
    if (p->type != "bool" || p->bools.size() != 1) fail(*p, "expected one bool");
    return p->bools[0];
  }
  std::vector<Vec3> points(std::string_view name,
                           std::initializer_list<std::string_view> types) const {
    const PbrtParam* p = numeric(name, types, 3);
    std::vector<Vec3> out;
    if (!p) return out;
    out.reserve(p->numbers.size() / 3);
    for (size_t i = 0; i < p->numbers.size(); i += 3) out.push_back(checkedVec(*p, i));
    return out;
  }
  Vec3 point(std::string_view name, Vec3 fallback) const {
    const PbrtParam* p = numeric(name, {"point3", "point", "vector3", "vector", "normal"}, 3);
    if (!p) return fallback;
    if (p->numbers.size() != 3) fail(*p, "expected one point (3 numbers)");
    return checkedVec(*p, 0);
  }
  std::vector<uint32_t> indices(std::string_view name, size_t vertexCount) const {
    const PbrtParam* p = numeric(name, {"integer"}, 1);
    std::vector<uint32_t> out;
    if (!p) return out;
    out.reserve(p->numbers.size());
    for (double v : p->numbers) {
      if (!(v >= 0 && v < double(vertexCount)))
        fail(*p, "index " + shortNumber(v) + " is out of range (" + std::to_string(vertexCount) +
                     " vertices)");
      out.push_back(uint32_t(v));
    }
    return out;
  }
  const std::vector<PbrtParam>& list() const { return list_; }
  void addDefaults(const std::vector<PbrtParam>& defaults) {
    for (const PbrtParam& d : defaults)
      if (!has(d.name)) list_.push_back(d);
  }

  static std::string shortNumber(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%g", v);
    return buffer;
  }

 private:
  static Vec3 checkedVec(const PbrtParam& p, size_t i) {
    for (size_t k = 0; k < 3; ++k)
      if (!(std::fabs(p.numbers[i + k]) <= kMaxCoordinate))
        fail(p, "value " + shortNumber(p.numbers[i + k]) + " beyond ±1e17");
    return {float(p.numbers[i]), float(p.numbers[i + 1]), float(p.numbers[i + 2])};
  }
  std::vector<PbrtParam> list_;
};

// Every radiance, intensity and irradiance stays within ±kMaxSceneValue (scale × power × colour
// could overflow a float; a NaN can only be 0 × ∞, a channel of colour 0).
Color bounded(const Color& c) {
  auto one = [](float x) { return std::isnan(x) ? 0.0f : std::min(x, float(kMaxSceneValue)); };
  return {one(c.x), one(c.y), one(c.z)};
}

// A named spectrum texture, reduced to what a strata material can take: a constant colour times
// an optional image (Scene::textures) with its uv transform.
struct ColorTexture {
  Color value{1.0f};
  int image = MaterialTextures::kNone;
  UvTransform uv;
};

struct AreaLight {
  Color L{1.0f};
  float scale = 1;
  float power = -1;  // pbrt-v4's `power`: the shape emits this many watts (when > 0)
  bool twoSided = false;
};

struct GraphicsState {
  PbrtMatrix ctm;
  bool activeStart = true, activeEnd = true;  // ActiveTransform
  bool reverseOrientation = false;
  std::string materialName;  // a named material, or empty: `material`
  int material = -1;         // an anonymous Material directive's index; -1: the default
  std::optional<AreaLight> areaLight;
  std::vector<PbrtParam> shapeDefaults, lightDefaults, materialDefaults;
};

struct ShapeRecord {
  std::string type;
  PbrtParams params;
  GraphicsState state;
  std::string file, place;
};

struct Source {
  std::string path, text;
  std::unique_ptr<PbrtTokenizer> tokens;
};

class PbrtImporter {
 public:
  PbrtImporter(const FileSource& files, const std::string& path, Scene& scene)
      : files_(files), mainPath_(path), scene_(scene) {}

  void run() {
    open(mainPath_, nullptr);
    while (auto t = next()) directive(*t);
    if (!attributeStack_.empty() || !transformStack_.empty())
      warn("unclosed", mainPath_, "end of file",
           "AttributeBegin or TransformBegin without its End at the end of the file");
    if (currentObject_)
      warn("unclosed-object", mainPath_, "end of file", "ObjectBegin without ObjectEnd");
    finishCamera();
  }

 private:
  // ---- Tokens ---------------------------------------------------------------------------------

  void open(const std::string& path, const PbrtToken* from) {
    if (sources_.size() >= size_t(kMaxIncludeDepth))
      fail(*from, "Include nested more than " + std::to_string(kMaxIncludeDepth) + " levels deep");
    for (const auto& s : sources_)
      if (s->path == path) fail(*from, "Include of '" + path + "' includes itself");
    auto source = std::make_unique<Source>();
    source->path = path;
    if (from) {
      try {
        source->text = files_.read(path);
      } catch (const InputError& e) {
        fail(*from, std::string("cannot read the included file: ") + e.what());
      }
    } else {
      source->text = files_.read(path);
    }
    source->tokens = std::make_unique<PbrtTokenizer>(source->text, path);
    sources_.push_back(std::move(source));
  }
  const PbrtToken* peek() {
    while (!peeked_ && !sources_.empty()) {
      if (auto t = sources_.back()->tokens->next()) {
        peeked_ = std::make_pair(*t, sources_.back()->path);
      } else {
        sources_.pop_back();
      }
    }
    return peeked_ ? &peeked_->first : nullptr;
  }
  std::optional<PbrtToken> next() {
    if (!peek()) return std::nullopt;
    tokenFile_ = peeked_->second;
    const PbrtToken t = peeked_->first;
    peeked_.reset();
    return t;
  }
  PbrtToken take() {
    std::optional<PbrtToken> t = next();
    if (!t) throw InputError(tokenFile_, "end of file", "the file ends inside a directive");
    return *t;
  }
  [[noreturn]] void fail(const PbrtToken& t, const std::string& message) const {
    throw InputError(tokenFile_, pbrtPlace(t), message);
  }
  double number(const PbrtToken& directive) {
    const PbrtToken t = take();
    if (t.kind != PbrtToken::Kind::Number) fail(t, directive.text + ": expected a number");
    return t.number;
  }
  std::string quoted(const PbrtToken& directive) {
    const PbrtToken t = take();
    if (t.kind != PbrtToken::Kind::String) fail(t, directive.text + ": expected a quoted string");
    return t.text;
  }
  // `n` numbers, bracketed or not (Transform [ … ] and Transform … are both seen in files).
  std::vector<double> numbers(const PbrtToken& directive, size_t n) {
    const bool bracketed = peek() && peek()->kind == PbrtToken::Kind::Open;
    if (bracketed) take();
    std::vector<double> v;
    for (size_t i = 0; i < n; ++i) v.push_back(number(directive));
    if (bracketed) {
      const PbrtToken close = take();
      if (close.kind != PbrtToken::Kind::Close)
        fail(close, directive.text + ": expected ] after " + std::to_string(n) + " numbers");
    }
    return v;
  }

  PbrtParams params() {
    std::vector<PbrtParam> list;
    while (peek() && peek()->kind == PbrtToken::Kind::String) {
      const PbrtToken decl = take();
      PbrtParam p;
      p.file = tokenFile_;
      p.place = pbrtPlace(decl);
      std::vector<std::string> words;
      for (size_t i = 0; i < decl.text.size();) {
        while (i < decl.text.size() && std::isspace(static_cast<unsigned char>(decl.text[i]))) ++i;
        const size_t start = i;
        while (i < decl.text.size() && !std::isspace(static_cast<unsigned char>(decl.text[i]))) ++i;
        if (i > start) words.push_back(decl.text.substr(start, i - start));
      }
      if (words.size() != 2)
        fail(decl, "expected a parameter declaration \"TYPE NAME\", got \"" + decl.text + "\"");
      p.type = words[0];
      p.name = words[1];
      if (!isKnownType(p.type)) fail(decl, "unknown parameter type '" + p.type + "'");
      const bool bracketed = peek() && peek()->kind == PbrtToken::Kind::Open;
      if (bracketed) take();
      for (;;) {
        const PbrtToken* v = peek();
        if (!v) throw InputError(tokenFile_, p.place, "the file ends inside a parameter list");
        if (bracketed && v->kind == PbrtToken::Kind::Close) {
          take();
          break;
        }
        const PbrtToken value = take();
        value1(p, value);
        if (!bracketed) break;
      }
      if (p.numbers.empty() && p.strings.empty() && p.bools.empty())
        throw InputError(p.file, p.place, "\"" + decl.text + "\": no value");
      list.push_back(std::move(p));
    }
    return PbrtParams(std::move(list));
  }
  void value1(PbrtParam& p, const PbrtToken& v) {
    const bool isBoolWord =
        (v.kind == PbrtToken::Kind::Word || v.kind == PbrtToken::Kind::String) &&
        (v.text == "true" || v.text == "false");
    if (p.type == "bool") {
      if (!isBoolWord) fail(v, "\"" + p.type + " " + p.name + "\": expected true or false");
      p.bools.push_back(v.text == "true");
    } else if (v.kind == PbrtToken::Kind::Number) {
      if (p.type == "string" || p.type == "texture")
        fail(v, "\"" + p.type + " " + p.name + "\": expected a quoted string");
      if (p.type == "integer" && v.number != std::floor(v.number))
        fail(v, "\"" + p.type + " " + p.name + "\": expected an integer");
      if (!p.strings.empty()) fail(v, "\"" + p.type + " " + p.name + "\": mixes names and numbers");
      p.numbers.push_back(v.number);
    } else if (v.kind == PbrtToken::Kind::String) {
      if (isNumericType(p.type)) fail(v, "\"" + p.type + " " + p.name + "\": expected a number");
      if (!p.numbers.empty()) fail(v, "\"" + p.type + " " + p.name + "\": mixes names and numbers");
      p.strings.push_back(v.text);
    } else {
      fail(v, "\"" + p.type + " " + p.name + "\": unexpected " +
                  (v.kind == PbrtToken::Kind::Open ? std::string("[") : "'" + v.text + "'"));
    }
  }

  // ---- Messages ---------------------------------------------------------------------------------

  void warn(const std::string& key, const std::string& file, const std::string& place,
            const std::string& message) {
    if (!warned_.insert(key).second) return;
    scene_.warnings.push_back(file + ": " + place + ": " + message);
  }
  void warnAt(const PbrtParam& p, const std::string& message) {
    warn(message, p.file, p.place, "\"" + p.type + " " + p.name + "\": " + message);
  }
  void warnUnused(const std::string& what, const PbrtParams& params) {
    for (const PbrtParam& p : params.list())
      if (!p.used)
        warn(what + "/" + p.name, p.file, p.place,
             what + ": \"" + p.type + " " + p.name + "\" is not read by strata (ignored)");
  }

  // ---- Directives -------------------------------------------------------------------------------

  void applyTransform(const PbrtMatrix& t) {
    if (!state_.activeStart) {
      warn("end-transform", tokenFile_, directivePlace_,
           "ActiveTransform EndTime: transforms of the shutter's end are not read (no motion "
           "blur of transforms)");
      return;
    }
    state_.ctm = state_.ctm * t;
  }
  void setTransform(const PbrtMatrix& t) {
    if (state_.activeStart) state_.ctm = t;
  }

  void directive(const PbrtToken& t) {
    if (t.kind != PbrtToken::Kind::Word) fail(t, "expected a directive, got '" + t.text + "'");
    directivePlace_ = pbrtPlace(t);
    const std::string& d = t.text;
    if (d == "Identity") return setTransform(PbrtMatrix{});
    if (d == "Translate") {
      const auto v = numbers(t, 3);
      return applyTransform(PbrtMatrix::translate(v[0], v[1], v[2]));
    }
    if (d == "Scale") {
      const auto v = numbers(t, 3);
      return applyTransform(PbrtMatrix::scale(v[0], v[1], v[2]));
    }
    if (d == "Rotate") {
      const auto v = numbers(t, 4);
      if (!(v[1] * v[1] + v[2] * v[2] + v[3] * v[3] > 0)) fail(t, "Rotate: the axis is zero");
      return applyTransform(PbrtMatrix::rotate(v[0], v[1], v[2], v[3]));
    }
    if (d == "LookAt") {
      const auto v = numbers(t, 9);
      const auto m = pbrtLookAt({v[0], v[1], v[2]}, {v[3], v[4], v[5]}, {v[6], v[7], v[8]});
      if (!m) fail(t, "LookAt: the eye equals the look-at point, or up is zero or along the view");
      return applyTransform(*m);
    }
    if (d == "Transform" || d == "ConcatTransform") {
      const auto v = numbers(t, 16);
      double a[16];
      std::copy(v.begin(), v.end(), a);
      const PbrtMatrix m = PbrtMatrix::fromColumns(a);
      return d == "Transform" ? setTransform(m) : applyTransform(m);
    }
    if (d == "CoordinateSystem") {
      namedSystems_[quoted(t)] = state_.ctm;
      return;
    }
    if (d == "CoordSysTransform") {
      const std::string name = quoted(t);
      const auto it = namedSystems_.find(name);
      if (it == namedSystems_.end())
        return warn("coordsys/" + name, tokenFile_, directivePlace_,
                    "CoordSysTransform: no coordinate system named \"" + name +
                        "\" (the transform is left as it is)");
      return setTransform(it->second);
    }
    if (d == "ActiveTransform") {
      const PbrtToken which = take();
      if (which.text == "StartTime")
        state_.activeStart = true, state_.activeEnd = false;
      else if (which.text == "EndTime")
        state_.activeStart = false, state_.activeEnd = true;
      else if (which.text == "All")
        state_.activeStart = state_.activeEnd = true;
      else
        fail(which, "ActiveTransform: expected StartTime, EndTime or All");
      return;
    }
    if (d == "TransformTimes") {
      numbers(t, 2);
      return warn("TransformTimes", tokenFile_, directivePlace_,
                  "TransformTimes: animated transforms are not read (no motion blur)");
    }
    if (d == "ReverseOrientation") {
      state_.reverseOrientation = !state_.reverseOrientation;
      return;
    }
    if (d == "AttributeBegin" || d == "TransformBegin") {
      if (d == "TransformBegin")
        warn("TransformBegin", tokenFile_, directivePlace_,
             "TransformBegin is deprecated in pbrt-v4 (read as pbrt-v3 did: it saves the "
             "transform only)");
      (d == "AttributeBegin" ? attributeStack_ : transformStack_).push_back(state_);
      return;
    }
    if (d == "AttributeEnd" || d == "TransformEnd") {
      auto& stack = d == "AttributeEnd" ? attributeStack_ : transformStack_;
      if (stack.empty())
        fail(t, d + " without " + (d == "AttributeEnd" ? "AttributeBegin" : "TransformBegin"));
      if (d == "AttributeEnd") {
        state_ = stack.back();
      } else {
        state_.ctm = stack.back().ctm;
        state_.activeStart = stack.back().activeStart;
        state_.activeEnd = stack.back().activeEnd;
      }
      stack.pop_back();
      return;
    }
    if (d == "WorldBegin") {
      state_.ctm = PbrtMatrix{};
      namedSystems_["world"] = state_.ctm;
      return;
    }
    if (d == "WorldEnd") return;
    if (d == "Include" || d == "Import") {
      const PbrtToken name = take();
      if (name.kind != PbrtToken::Kind::String) fail(name, d + ": expected a quoted file name");
      return open(resolveRelative(mainPath_, name.text), &name);
    }
    if (d == "Option") {
      const PbrtParams p = params();
      for (const PbrtParam& o : p.list())
        warn("Option/" + o.name, o.file, o.place,
             "Option \"" + o.name + "\": pbrt-v4's options are not read (ignored)");
      return;
    }
    if (d == "ColorSpace") {
      const std::string name = quoted(t);
      if (name != "srgb")
        warn("ColorSpace", tokenFile_, directivePlace_,
             "ColorSpace \"" + name + "\": strata's colours are linear sRGB (values read as sRGB)");
      return;
    }
    if (d == "Camera" || d == "Film" || d == "Sampler" || d == "Integrator" || d == "PixelFilter" ||
        d == "Accelerator") {
      const std::string type = quoted(t);
      Setup s{type, params(), tokenFile_, directivePlace_};
      if (d == "Camera") {
        cameraFromWorld_ = state_.ctm;
        const auto inverse = state_.ctm.inverse();
        if (!inverse) fail(t, "Camera: the current transform is singular");
        namedSystems_["camera"] = *inverse;
        camera_ = std::move(s);
      } else if (d == "Film") {
        film_ = std::move(s);
      } else if (d == "Sampler") {
        sampler_ = std::move(s);
      } else if (d == "Integrator") {
        integrator_ = std::move(s);
      } else if (d == "PixelFilter") {
        filter_ = std::move(s);
      } else {
        // The acceleration structure is strata's own (Embree): no effect on the image.
      }
      return;
    }
    if (d == "MakeNamedMedium" || d == "MediumInterface") {
      quoted(t);
      if (d == "MediumInterface" && peek() && peek()->kind == PbrtToken::Kind::String &&
          peek()->text.find(' ') == std::string::npos)
        take();
      if (d == "MakeNamedMedium") params();
      return warn("media", tokenFile_, directivePlace_,
                  d + ": participating media are not rendered (surfaces only)");
    }
    if (d == "Attribute") {
      const std::string target = quoted(t);
      PbrtParams p = params();
      std::vector<PbrtParam>* defaults = target == "shape"      ? &state_.shapeDefaults
                                         : target == "light"    ? &state_.lightDefaults
                                         : target == "material" ? &state_.materialDefaults
                                                                : nullptr;
      if (!defaults) {
        if (target != "medium" && target != "texture")
          fail(t, "Attribute: unknown target \"" + target +
                      "\" (expected shape, light, material, medium or texture)");
        return warn("Attribute/" + target, tokenFile_, directivePlace_,
                    "Attribute \"" + target + "\": not read (ignored)");
      }
      for (const PbrtParam& param : p.list()) {
        std::erase_if(*defaults, [&](const PbrtParam& o) { return o.name == param.name; });
        defaults->push_back(param);
      }
      return;
    }
    if (d == "Material") {
      const std::string type = quoted(t);
      PbrtParams p = params();
      p.addDefaults(state_.materialDefaults);
      scene_.materials.push_back(
          makeMaterial(type, p, "pbrt-material-" + std::to_string(scene_.materials.size())));
      state_.material = int(scene_.materials.size() - 1);
      state_.materialName.clear();
      return;
    }
    if (d == "MakeNamedMaterial") {
      const std::string name = quoted(t);
      PbrtParams p = params();
      p.addDefaults(state_.materialDefaults);
      const auto type = p.string("type");
      if (!type) fail(t, "MakeNamedMaterial \"" + name + "\": no \"string type\"");
      Material m = makeMaterial(*type, p, name);
      namedMaterials_[name] = int(scene_.materials.size());
      scene_.materials.push_back(std::move(m));
      return;
    }
    if (d == "NamedMaterial") {
      const std::string name = quoted(t);
      if (!namedMaterials_.count(name))
        fail(t, "NamedMaterial: no material named \"" + name + "\"");
      state_.materialName = name;
      return;
    }
    if (d == "Texture") {
      const std::string name = quoted(t), kind = quoted(t), type = quoted(t);
      PbrtParams p = params();
      makeTexture(name, kind, type, p);
      warnUnused("Texture \"" + type + "\"", p);
      return;
    }
    if (d == "LightSource") {
      const std::string type = quoted(t);
      PbrtParams p = params();
      p.addDefaults(state_.lightDefaults);
      makeLight(t, type, p);
      warnUnused("LightSource \"" + type + "\"", p);
      return;
    }
    if (d == "AreaLightSource") {
      const std::string type = quoted(t);
      PbrtParams p = params();
      p.addDefaults(state_.lightDefaults);
      if (type != "diffuse")
        fail(t, "AreaLightSource \"" + type + "\": unknown (expected diffuse)");
      AreaLight a;
      a.L = color(p, "L", Color(1.0f), ColorUse::Emission);
      a.scale = float(p.number("scale", 1, 0, kMaxSceneValue));
      a.power = float(p.number("power", -1, -1, kMaxSceneValue));
      a.twoSided = p.boolean("twosided", false);
      state_.areaLight = a;
      warnUnused("AreaLightSource \"diffuse\"", p);
      return;
    }
    if (d == "Shape") {
      const std::string type = quoted(t);
      ShapeRecord r{type, params(), state_, tokenFile_, directivePlace_};
      r.params.addDefaults(state_.shapeDefaults);
      if (currentObject_) {
        objects_[*currentObject_].push_back(std::move(r));
        return;
      }
      shape(r);
      return;
    }
    if (d == "ObjectBegin") {
      const std::string name = quoted(t);
      if (currentObject_) fail(t, "ObjectBegin inside ObjectBegin \"" + *currentObject_ + "\"");
      attributeStack_.push_back(state_);
      currentObject_ = name;
      objects_[name];
      return;
    }
    if (d == "ObjectEnd") {
      if (!currentObject_) fail(t, "ObjectEnd without ObjectBegin");
      currentObject_.reset();
      if (!attributeStack_.empty()) {
        state_ = attributeStack_.back();
        attributeStack_.pop_back();
      }
      return;
    }
    if (d == "ObjectInstance") {
      const std::string name = quoted(t);
      const auto it = objects_.find(name);
      if (it == objects_.end()) fail(t, "ObjectInstance: no object named \"" + name + "\"");
      warn("instances", tokenFile_, directivePlace_,
           "ObjectInstance: instances are flattened (their triangles copied into the scene)");
      for (const ShapeRecord& r : it->second) {
        ShapeRecord copy = r;
        copy.state.ctm = state_.ctm * r.state.ctm;
        shape(copy);
      }
      return;
    }
    fail(t, "unknown directive '" + d + "'");
  }

  // ---- Colours and textures ---------------------------------------------------------------------

  enum class ColorUse { Reflectance, Emission, Unbounded };

  Color color(const PbrtParams& params, std::string_view name, Color fallback, ColorUse use) {
    const PbrtParam* p = params.find(name);
    if (!p) return fallback;
    Color c;
    if (p->type == "rgb" || p->type == "color") {
      if (p->numbers.size() != 3) PbrtParams::fail(*p, "expected 3 numbers (r g b)");
      c = {float(p->numbers[0]), float(p->numbers[1]), float(p->numbers[2])};
    } else if (p->type == "blackbody") {
      if (p->numbers.empty() || !(p->numbers[0] > 0 && p->numbers[0] < 1e6))
        PbrtParams::fail(*p, "expected a temperature in kelvin in (0, 1e6)");
      c = blackbodyToRgb(p->numbers[0]);
      warnAt(*p, "blackbody converted to linear sRGB of luminance 1 (strata renders RGB)");
    } else if (p->type == "spectrum") {
      if (!p->strings.empty()) {
        const auto named = namedSpectrum(p->strings[0]);
        if (!named)
          PbrtParams::fail(
              *p, "unknown named spectrum \"" + p->strings[0] + "\" (spectrum files are not read)");
        c = named->rgb;
      } else {
        if (p->numbers.size() != 1 && p->numbers.size() % 2 != 0)
          PbrtParams::fail(*p, "expected wavelength, value pairs");
        for (size_t i = 2; i < p->numbers.size(); i += 2)
          if (!(p->numbers[i] > p->numbers[i - 2]))
            PbrtParams::fail(*p, "wavelengths must increase");
        if (p->numbers.size() == 1) {
          c = Color(float(p->numbers[0]));
        } else {
          c = use == ColorUse::Emission ? emissionSpectrumToRgb(p->numbers)
                                        : reflectanceSpectrumToRgb(p->numbers);
          warnAt(*p, "spectrum converted to linear sRGB (strata renders RGB)");
        }
      }
    } else if (p->type == "float") {
      if (p->numbers.size() != 1) PbrtParams::fail(*p, "expected one value");
      c = Color(float(p->numbers[0]));
    } else if (p->type == "texture") {
      return textureColor(*p).value;
    } else {
      PbrtParams::fail(*p, "must be of type rgb, spectrum, blackbody or texture");
    }
    const float max = use == ColorUse::Reflectance ? 1.0f : float(kMaxSceneValue);
    for (int k = 0; k < 3; ++k)
      if (!(c[k] >= 0 && c[k] <= max))
        PbrtParams::fail(*p, "components must lie in [0, " + PbrtParams::shortNumber(max) + "]");
    return c;
  }
  ColorTexture textureColor(const PbrtParam& p) {
    if (p.strings.size() != 1) PbrtParams::fail(p, "expected one texture name");
    const auto it = colorTextures_.find(p.strings[0]);
    if (it == colorTextures_.end())
      PbrtParams::fail(p, "no spectrum texture named \"" + p.strings[0] + "\"");
    return it->second;
  }
  // A reflectance: a colour, or a named texture (an image times a colour).
  ColorTexture reflectance(const PbrtParams& params, std::string_view name, Color fallback) {
    const PbrtParam* p = params.find(name);
    if (p && p->type == "texture") {
      ColorTexture t = textureColor(*p);
      t.value = min(t.value, Color(1.0f));
      return t;
    }
    return {color(params, name, fallback, ColorUse::Reflectance), MaterialTextures::kNone, {}};
  }
  float floatValue(const PbrtParams& params, std::string_view name, float fallback, double lo,
                   double hi) {
    const PbrtParam* p = params.find(name);
    if (p && p->type == "texture") {
      if (p->strings.size() != 1) PbrtParams::fail(*p, "expected one texture name");
      const auto it = floatTextures_.find(p->strings[0]);
      if (it == floatTextures_.end())
        PbrtParams::fail(*p, "no float texture named \"" + p->strings[0] + "\"");
      return std::clamp(it->second, float(lo), float(hi));
    }
    return float(params.number(name, fallback, lo, hi));
  }

  void makeTexture(const std::string& name, const std::string& kind, const std::string& type,
                   const PbrtParams& p) {
    const bool isFloat = kind == "float";
    if (!isFloat && kind != "spectrum" && kind != "color")
      throw InputError(
          tokenFile_, directivePlace_,
          "Texture \"" + name + "\": unknown kind \"" + kind + "\" (expected spectrum or float)");
    if (auto mapping = p.string("mapping"); mapping && *mapping != "uv")
      warn("mapping", tokenFile_, directivePlace_,
           "Texture \"" + name + "\": mapping \"" + *mapping + "\" read as uv");
    auto value = [&](std::string_view param, float fallback) -> ColorTexture {
      const PbrtParam* q = p.find(param);
      if (!q) return {Color(fallback), MaterialTextures::kNone, {}};
      if (q->type == "texture") {
        if (isFloat) {
          const auto it = floatTextures_.find(q->strings.empty() ? "" : q->strings[0]);
          if (it == floatTextures_.end()) PbrtParams::fail(*q, "no float texture of that name");
          return {Color(it->second), MaterialTextures::kNone, {}};
        }
        return textureColor(*q);
      }
      return {color(p, param, Color(fallback), ColorUse::Unbounded), MaterialTextures::kNone, {}};
    };
    ColorTexture out;
    if (type == "constant") {
      out = value("value", 1);
    } else if (type == "scale") {
      const ColorTexture a = value("tex", 1), b = value("scale", 1);
      out = a.image != MaterialTextures::kNone ? a : b;
      out.value = a.value * b.value;
      if (a.image != MaterialTextures::kNone && b.image != MaterialTextures::kNone)
        warn("scale2", tokenFile_, directivePlace_,
             "Texture \"scale\" of two images: the second image is left out");
    } else if (type == "mix" || type == "checkerboard") {
      const bool checker = type == "checkerboard";
      const ColorTexture a = value("tex1", 1), b = value("tex2", 0);
      const float amount = checker ? 0.5f : floatValue(p, "amount", 0.5f, 0, 1);
      out.value = a.value * (1 - amount) + b.value * amount;
      if (checker) p.find("dimension");
      warn("texture/" + type, tokenFile_, directivePlace_,
           "Texture \"" + type + "\": approximated by the average of its textures (" +
               (checker ? "strata has no procedural textures" : "constant blend") + ")");
    } else if (type == "imagemap") {
      out = imageTexture(name, p, isFloat);
    } else {
      warn("texture/" + type, tokenFile_, directivePlace_,
           "Texture \"" + type + "\": not supported, a constant 0.5 instead");
      out.value = Color(0.5f);
    }
    if (isFloat) {
      if (out.image != MaterialTextures::kNone)
        warn("float-image", tokenFile_, directivePlace_,
             "a float imagemap texture: strata's scalar parameters are not textured (its mean "
             "scale 1 is used)");
      floatTextures_[name] = out.value[0];
    } else {
      colorTextures_[name] = out;
    }
  }

  ColorTexture imageTexture(const std::string& name, const PbrtParams& p, bool isFloat) {
    const auto filename = p.string("filename");
    if (!filename || filename->empty())
      throw InputError(tokenFile_, directivePlace_,
                       "Texture \"" + name + "\": imagemap needs a \"string filename\"");
    const std::string encoding = p.string("encoding").value_or("sRGB");
    if (encoding != "sRGB" && encoding != "linear")
      warn("encoding", tokenFile_, directivePlace_,
           "Texture \"" + name + "\": encoding \"" + encoding + "\" read as sRGB");
    if (p.boolean("invert", false))
      warn("invert", tokenFile_, directivePlace_, "imagemap \"invert\" is not supported (ignored)");
    if (auto wrap = p.string("wrap"); wrap && *wrap != "repeat")
      warn("wrap", tokenFile_, directivePlace_, "imagemap wrap \"" + *wrap + "\" read as repeat");
    const std::string path = resolveRelative(mainPath_, *filename);
    std::string bytes;
    try {
      bytes = files_.read(path);
    } catch (const InputError& e) {
      throw InputError(tokenFile_, directivePlace_,
                       "Texture \"" + name + "\": cannot read the image: " + e.what());
    }
    ColorTexture out;
    out.value = Color(float(p.number("scale", 1, 0, kMaxSceneValue)));
    if (isFloat) return out;
    TextureImage image = decodeSceneTexture(
        std::span(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()), path,
        encoding != "linear", true, texels_);
    scene_.textures.push_back(std::make_shared<const Texture>(std::move(image), TextureWrap::Repeat,
                                                              TextureWrap::Repeat));
    out.image = int(scene_.textures.size() - 1);
    // pbrt-v4's uv mapping is (su u + du, sv v + dv) and its image lookup flips t (v = 0 is the
    // image's bottom row); strata's row 0 is the top: v' = 1 − (sv v + dv).
    const float su = float(p.number("uscale", 1, -1e6, 1e6)),
                sv = float(p.number("vscale", 1, -1e6, 1e6));
    const float du = float(p.number("udelta", 0, -1e6, 1e6)),
                dv = float(p.number("vdelta", 0, -1e6, 1e6));
    out.uv = UvTransform{{su, 0, du, 0, -sv, 1 - dv}, false};
    p.find("filter");
    p.find("maxanisotropy");
    return out;
  }

  // ---- Materials --------------------------------------------------------------------------------

  // pbrt-v4's roughness → GGX α: with remaproughness (the default) α = √roughness
  // (TrowbridgeReitzDistribution::RoughnessToAlpha), else roughness itself. uroughness and
  // vroughness (anisotropic) are averaged, with a warning.
  float alphaOf(const PbrtParams& p, const std::string& prefix, float fallback) {
    float r = fallback;
    if (p.has(prefix + "uroughness") || p.has(prefix + "vroughness")) {
      const float u = floatValue(p, prefix + "uroughness", fallback, 0, 1e3);
      const float v = floatValue(p, prefix + "vroughness", fallback, 0, 1e3);
      if (u != v)
        warn("aniso", tokenFile_, directivePlace_,
             "anisotropic roughness: strata's GGX is isotropic (the mean of u and v is used)");
      r = 0.5f * (u + v);
      p.find(prefix + "roughness");
    } else {
      r = floatValue(p, prefix + "roughness", fallback, 0, 1e3);
    }
    const float alpha = p.boolean("remaproughness", true) ? std::sqrt(r) : r;
    if (alpha > 1) warn("alpha>1", tokenFile_, directivePlace_, "GGX α above 1 clamped to 1");
    return std::min(alpha, 1.0f);
  }
  // A conductor's normal-incidence reflectance: `reflectance` if given, else from η and k,
  // F0 = ((η − 1)² + k²) / ((η + 1)² + k²) per channel. strata's glossy lobe has a constant Fresnel
  // term: exact for reflectance 1, otherwise grazing angles reflect less than pbrt's conductor.
  ColorTexture conductorF0(const PbrtParams& p, const std::string& prefix) {
    if (p.has(prefix + "reflectance")) {
      p.find(prefix + "eta");
      p.find(prefix + "k");
      return reflectance(p, prefix + "reflectance", Color(1.0f));
    }
    const Color eta =
        color(p, prefix + "eta", *namedSpectrumRgb("metal-Cu-eta"), ColorUse::Unbounded);
    const Color k = color(p, prefix + "k", *namedSpectrumRgb("metal-Cu-k"), ColorUse::Unbounded);
    const Color f0 = ((eta - Color(1.0f)) * (eta - Color(1.0f)) + k * k) /
                     ((eta + Color(1.0f)) * (eta + Color(1.0f)) + k * k);
    return {min(f0, Color(1.0f)), MaterialTextures::kNone, {}};
  }
  static std::optional<Color> namedSpectrumRgb(std::string_view name) {
    const auto s = namedSpectrum(name);
    return s ? std::optional(s->rgb) : std::nullopt;
  }
  float eta(const PbrtParams& p) {
    const PbrtParam* q = p.find("eta");
    float e = 1.5f;
    if (q && q->type == "spectrum" && !q->strings.empty()) {
      const auto named = namedSpectrum(q->strings[0]);
      if (!named || named->kind != NamedSpectrum::Kind::DielectricEta)
        PbrtParams::fail(*q, "unknown glass \"" + q->strings[0] + "\"");
      e = named->rgb[0];
      warnAt(*q, "dispersion is not rendered: the glass's index at the d line (587.6 nm) is used");
    } else if (q && q->type == "spectrum") {
      e = float(q->numbers.size() == 1 ? q->numbers[0] : spectrumAt(q->numbers, 587.6));
      if (q->numbers.size() > 1)
        warnAt(*q, "dispersion is not rendered: the index at 587.6 nm is used");
    } else if (q) {
      e = float(p.number("eta", 1.5, 1e-3, 1e3));
    }
    if (e < 1) {
      warn("eta<1", tokenFile_, directivePlace_,
           "a dielectric of eta < 1 read as its reciprocal (strata's ior is the inside's, ≥ 1)");
      e = 1 / e;
    }
    if (e > 4) {
      warn("eta>4", tokenFile_, directivePlace_, "a dielectric's eta above 4 clamped to 4");
      e = 4;
    }
    return e;
  }
  void texture(Material& m, const ColorTexture& t) {
    m.textures.baseColor = t.image;
    m.textures.baseColorUv = t.uv;
  }

  Material makeMaterial(const std::string& type, const PbrtParams& p, const std::string& name) {
    Material m;
    m.name = name;
    const std::string what = "Material \"" + type + "\"";
    auto approximate = [&](const std::string& how) {
      warn("material/" + type, tokenFile_, directivePlace_, what + ": " + how);
    };
    if (type == "diffuse") {
      const ColorTexture r = reflectance(p, "reflectance", Color(0.5f));
      m.kind = DiffuseMaterial{r.value};
      texture(m, r);
    } else if (type == "conductor") {
      const ColorTexture f0 = conductorF0(p, "");
      const float alpha = alphaOf(p, "", 0);
      if (!(f0.value == Color(1.0f)))
        approximate(
            "a GGX lobe with the constant Fresnel term F(0°) (pbrt-v4's conductor Fresnel "
            "rises to 1 at grazing angles)");
      if (alpha < kMinGgxAlpha && f0.image == MaterialTextures::kNone) {
        m.kind = MirrorMaterial{f0.value};
      } else {
        m.kind = GlossyMaterial{f0.value, std::max(alpha, kMinGgxAlpha)};
        texture(m, f0);
      }
    } else if (type == "dielectric" || type == "thindielectric") {
      const float e = eta(p);
      if (type == "thindielectric") {
        approximate(
            "a pass-through surface (strata's dielectric of ior 1: light goes straight "
            "through, the slab's reflection is left out)");
        m.kind = DielectricMaterial{1.0f};
      } else {
        const float alpha = alphaOf(p, "", 0);
        if (alpha > 1)
          approximate("GGX α above 1 clamped to 1 (strata's rough dielectric's range)");
        // Below kMinGgxAlpha (and at η = 1, where refraction is a delta) the surface is smooth.
        if (alpha >= kMinGgxAlpha && e != 1)
          m.kind = RoughDielectricMaterial{std::min(alpha, 1.0f), e, Color(1.0f)};
        else
          m.kind = DielectricMaterial{e};
      }
    } else if (type == "coateddiffuse") {
      const ColorTexture r = reflectance(p, "reflectance", Color(0.5f));
      const float alpha = alphaOf(p, "", 0);
      approximate(
          "glTF's metallic-roughness dielectric (a Schlick-weighted GGX coat of F0 0.04 — "
          "ior 1.5 — over the diffuse base; pbrt-v4's layered interreflections and "
          "thickness are not simulated)");
      eta(p);
      m.kind = MetallicRoughnessMaterial{r.value, 0, std::sqrt(alpha)};
      texture(m, r);
    } else if (type == "coatedconductor") {
      const ColorTexture f0 = conductorF0(p, "conductor.");
      const float alpha = alphaOf(p, "conductor.", 0);
      alphaOf(p, "interface.", 0);
      p.find("interface.eta");
      approximate(
          "glTF's metallic-roughness metal of the conductor's F(0°) and roughness (the "
          "dielectric coat is left out)");
      m.kind = MetallicRoughnessMaterial{f0.value, 1, std::sqrt(alpha)};
      texture(m, f0);
    } else if (type == "diffusetransmission") {
      const ColorTexture r = reflectance(p, "reflectance", Color(0.25f));
      reflectance(p, "transmittance", Color(0.25f));
      approximate("diffuse reflection only (the diffuse transmission is left out)");
      m.kind = DiffuseMaterial{r.value};
      texture(m, r);
    } else if (type == "mix") {
      const PbrtParam* names = p.find("materials");
      if (!names || names->type != "string" || names->strings.size() != 2)
        throw InputError(tokenFile_, directivePlace_, what + ": needs \"string materials\" [a b]");
      const float amount = floatValue(p, "amount", 0.5f, 0, 1);
      const std::string& pick = names->strings[amount <= 0.5f ? 0 : 1];
      const auto it = namedMaterials_.find(pick);
      if (it == namedMaterials_.end())
        PbrtParams::fail(*names, "no material named \"" + pick + "\"");
      approximate("the material of the larger weight alone (strata does not mix materials)");
      m = scene_.materials[size_t(it->second)];
      m.name = name;
    } else if (type == "interface" || type == "") {
      approximate("a pass-through surface (strata's dielectric of ior 1; media are not rendered)");
      m.kind = DielectricMaterial{1.0f};
    } else {
      approximate("not supported: diffuse reflectance 0.5 instead");
      m.kind = DiffuseMaterial{Color(0.5f)};
    }
    for (const char* ignored : {"displacement", "normalmap"})
      if (p.has(ignored))
        warn(std::string("material-") + ignored, tokenFile_, directivePlace_,
             what + ": \"" + ignored + "\" is not read (ignored)");
    p.find("type");
    warnUnused(what, p);
    return m;
  }

  // ---- Lights -----------------------------------------------------------------------------------

  void makeLight(const PbrtToken& t, const std::string& type, const PbrtParams& p) {
    const float scale = float(p.number("scale", 1, 0, kMaxSceneValue));
    const float power = float(p.number("power", -1, -1, kMaxSceneValue));
    if (type == "point" || type == "spot") {
      const Color I = color(p, "I", Color(1.0f), ColorUse::Emission) * scale;
      const Vec3 from = state_.ctm.point(p.point("from", Vec3(0.0f)));
      PunctualEmitter e;
      e.position = from;
      if (type == "point") {
        e.kind = PunctualEmitter::Kind::Point;
        // pbrt-v4: power Φ sets the intensity to Φ / 4π (times the spectrum's colour).
        e.intensity = bounded(power > 0 ? I * (power / (4 * kPi)) : I);
        scene_.lights.push_back(PointLightDesc{{e}});
        return;
      }
      const Vec3 to = state_.ctm.point(p.point("to", Vec3(0, 0, 1)));
      if (!(length(to - from) > 0)) fail(t, "LightSource \"spot\": from and to coincide");
      e.kind = PunctualEmitter::Kind::Spot;
      e.direction = normalize(to - from);
      float cone = float(p.number("coneangle", 30, 1e-3, 180));
      const float delta = float(p.number("conedeltaangle", 5, 0, 180));
      if (cone > 90) {
        warn("cone>90", tokenFile_, directivePlace_, "spot coneangle above 90° clamped to 90°");
        cone = 90;
      }
      e.falloff = PunctualEmitter::Falloff::Smoothstep;
      e.outerConeRadians = cone * kPi / 180;
      e.innerConeRadians = std::max(0.0f, cone - delta) * kPi / 180;
      if (power > 0) {
        // pbrt-v4's SpotLight::Create: k_e = 2π ((1 − cos start) + (cos start − cos end) / 2).
        const float cosEnd = std::cos(e.outerConeRadians), cosStart = std::cos(e.innerConeRadians);
        const float ke = 2 * kPi * ((1 - cosStart) + (cosStart - cosEnd) / 2);
        e.intensity = ke > 0 ? bounded(I * (power / ke)) : Color(float(kMaxSceneValue));
      } else {
        e.intensity = I;
      }
      e.intensity = bounded(e.intensity);
      scene_.lights.push_back(SpotLightDesc{{e}});
      return;
    }
    if (type == "distant") {
      const Color L = color(p, "L", Color(1.0f), ColorUse::Emission) * scale;
      const Vec3 from = p.point("from", Vec3(0.0f)), to = p.point("to", Vec3(0, 0, 1));
      const Vec3 d = state_.ctm.vector(to - from);
      if (!(length(d) > 0)) fail(t, "LightSource \"distant\": from and to coincide");
      const float illuminance = float(p.number("illuminance", -1, -1, kMaxSceneValue));
      PunctualEmitter e;
      e.kind = PunctualEmitter::Kind::Directional;
      e.direction = normalize(d);
      e.intensity = bounded(illuminance > 0 ? L * illuminance : L);
      scene_.lights.push_back(DirectionalLightDesc{{e}});
      return;
    }
    if (type == "infinite") {
      if (p.has("portal"))
        warn("portal", tokenFile_, directivePlace_,
             "infinite light portals are not read (ignored)");
      p.find("portal");
      if (p.has("filename")) return imageSky(t, p, scale);
      Color L = color(p, "L", Color(1.0f), ColorUse::Emission) * scale;
      // pbrt-v4: illuminance E sets the constant sky to E / π (the illuminance it gives an
      // unoccluded upward surface).
      const float illuminance = float(p.number("illuminance", -1, -1, kMaxSceneValue));
      if (illuminance > 0) L = L * (illuminance / kPi);
      EnvironmentDesc sky(bounded(L));
      scene_.lights.push_back(sky);
      return;
    }
    fail(t, "LightSource \"" + type +
                "\": not supported (strata reads point, spot, distant and "
                "infinite lights; goniometric and projection lights are "
                "refused)");
  }

  // pbrt-v4's ImageInfiniteLight::Create with "illuminance": the map's illuminance on a surface
  // facing the light's +z, Σ Y(texel) cos θ · 2π/N over its upper half's texels (N texels in all) —
  // pbrt-v4's factor 2π/N is half of an equal-area texel's 4π/N sr, so its maps come out twice as
  // bright as the illuminance asked for, and strata's the same. For a texel centre (u, v) ∈ [−1,
  // 1]² of the equal-area square, cos θ = 1 − (|u| + |v|)² where |u| + |v| < 1
  // (EqualAreaSquareToSphere).
  static double upperIlluminance(const TextureImage& map) {
    double sum = 0;
    const int n = map.width;
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const double u = 2 * (x + 0.5) / n - 1, v = 2 * (y + 0.5) / n - 1;
        const double r = std::fabs(u) + std::fabs(v);
        if (r < 1)
          sum += luminance(map.texels[size_t(y) * size_t(n) + size_t(x)].rgb) * (1 - r * r);
      }
    return sum * 2 * kPi / (double(n) * n);
  }

  // An infinite light's image map (scene/pbrt_sky.h), its scale baked into the texels.
  void imageSky(const PbrtToken& t, const PbrtParams& p, float scale) {
    const std::string path = resolveRelative(mainPath_, *p.string("filename"));
    std::string bytes;
    try {
      bytes = files_.read(path);
    } catch (const InputError& e) {
      fail(t, std::string("LightSource \"infinite\": cannot read the map: ") + e.what());
    }
    const TextureImage source = decodeSceneTexture(
        std::span(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()), path, true,
        false, texels_);
    if (source.width != source.height)
      warn("latlong", tokenFile_, directivePlace_,
           "LightSource \"infinite\": a map that is not square is read as pbrt-v3's lat-long "
           "map (pbrt-v4's are square equal-area maps)");
    const double illuminance = p.number("illuminance", -1, -1, kMaxSceneValue);
    if (illuminance > 0 && source.width != source.height)
      warn("illuminance-map", tokenFile_, directivePlace_,
           "LightSource \"infinite\": \"illuminance\" of a lat-long map is not read (ignored)");
    else if (const double k = upperIlluminance(source); illuminance > 0 && k > 0)
      scale *= float(illuminance / k);
    if (p.has("L"))
      warn("L-map", tokenFile_, directivePlace_,
           "LightSource \"infinite\": \"L\" beside a map is not read (pbrt-v4 refuses both)");
    p.find("L");
    TextureImage sky = pbrtSkyToEquirectangular(source, state_.ctm);
    for (Rgba& texel : sky.texels) texel.rgb = bounded(texel.rgb * scale);
    EnvironmentDesc desc(Color(1.0f));
    // u repeats around the sphere; v stops at the poles (as EnvironmentDesc::read makes maps).
    desc.map = std::make_shared<const Texture>(std::move(sky), TextureWrap::Repeat,
                                               TextureWrap::ClampToEdge);
    scene_.lights.push_back(desc);
  }

  // ---- Shapes -----------------------------------------------------------------------------------

  // The material a shape of this state gets: its named or anonymous material (or pbrt-v4's
  // default, diffuse 0.5), with the area light's emission when there is one (one material per
  // such pair).
  uint32_t materialFor(const GraphicsState& s, const Color& emission, bool twoSided) {
    int base = s.material;
    if (!s.materialName.empty()) base = namedMaterials_.at(s.materialName);
    if (base < 0) {
      if (defaultMaterial_ < 0) {
        scene_.materials.push_back(Material{"pbrt-default", DiffuseMaterial{Color(0.5f)}, {}, {}});
        defaultMaterial_ = int(scene_.materials.size() - 1);
      }
      base = defaultMaterial_;
    }
    if (isBlack(emission)) return uint32_t(base);
    const auto key = std::make_tuple(base, emission.x, emission.y, emission.z, twoSided);
    if (auto it = emissive_.find(key); it != emissive_.end()) return it->second;
    Material m = scene_.materials[size_t(base)];
    m.emission = emission;
    m.emissionTwoSided = twoSided;
    m.name += "+emission";
    scene_.materials.push_back(std::move(m));
    return emissive_[key] = uint32_t(scene_.materials.size() - 1);
  }
  Color emissionOf(const GraphicsState& s, double area) {
    if (!s.areaLight) return Color(0.0f);
    const AreaLight& a = *s.areaLight;
    Color L = a.L * a.scale;
    // pbrt-v4's DiffuseAreaLight::Create: power Φ sets L to Φ / (π · area · sides), area that of
    // one pbrt Shape object: a whole sphere, but each triangle or bilinear patch of a mesh
    // (pbrt-v4's scene.cpp makes one light per triangle or patch), so a mesh of n emits n·Φ.
    if (a.power > 0 && area > 0) L = L * float(a.power / (kPi * area * (a.twoSided ? 2 : 1)));
    return bounded(L);
  }

  // A shape's mesh in object space, as spans of what its reader holds (a PLY file's vertices are
  // not copied again). Quads (corners in cyclic order) become two triangles each.
  struct MeshView {
    std::span<const Vec3> positions, normals;
    std::span<const Point2> uvs;
    std::span<const std::array<uint32_t, 3>> triangles;
    std::span<const std::array<uint32_t, 4>> quads;
  };

  void shape(ShapeRecord& r) {
    directivePlace_ = r.place;
    tokenFile_ = r.file;
    const PbrtParams& p = r.params;
    const std::string what = "Shape \"" + r.type + "\"";
    if (p.has("alpha"))
      warn("alpha", r.file, r.place, what + ": \"alpha\" cut-outs are not read (opaque)");
    p.find("alpha");
    if (r.type == "sphere") {
      sphere(r);
    } else if (r.type == "trianglemesh" || r.type == "bilinearmesh") {
      const std::vector<Vec3> positions = p.points("P", {"point3", "point"});
      if (positions.empty()) throw InputError(r.file, r.place, what + ": no \"point3 P\"");
      const std::vector<Vec3> normals = p.points("N", {"normal", "normal3"});
      if (!normals.empty() && normals.size() != positions.size())
        PbrtParams::fail(*p.find("N"), "must give one normal per point of P");
      std::vector<Point2> uvs;
      if (const PbrtParam* uv = p.numeric("uv", {"point2", "float"}, 2)) {
        if (uv->numbers.size() != 2 * positions.size())
          PbrtParams::fail(*uv, "must give one uv per point of P");
        for (size_t i = 0; i < uv->numbers.size(); i += 2)
          uvs.push_back({float(uv->numbers[i]), float(uv->numbers[i + 1])});
      }
      std::vector<uint32_t> idx = p.indices("indices", positions.size());
      const size_t corners = r.type == "trianglemesh" ? 3 : 4;
      if (idx.empty()) {
        if (positions.size() != corners)
          throw InputError(r.file, r.place,
                           what + ": no \"integer indices\" (allowed only for a single " +
                               (corners == 3 ? "triangle" : "patch") + ")");
        for (uint32_t i = 0; i < corners; ++i) idx.push_back(i);
      }
      if (idx.size() % corners != 0)
        PbrtParams::fail(*p.find("indices"),
                         "must hold a multiple of " + std::to_string(corners) + " indices");
      std::vector<std::array<uint32_t, 3>> triangles;
      std::vector<std::array<uint32_t, 4>> quads;
      for (size_t i = 0; i < idx.size(); i += corners) {
        if (corners == 3)
          triangles.push_back({idx[i], idx[i + 1], idx[i + 2]});
        else  // a bilinear patch p00 p10 p01 p11: its corners in cyclic order
          quads.push_back({idx[i], idx[i + 1], idx[i + 3], idx[i + 2]});
      }
      if (corners == 4) warnNonPlanar(positions, quads, r);
      appendMesh({positions, normals, uvs, triangles, quads}, r);
    } else if (r.type == "plymesh") {
      const auto filename = p.string("filename");
      if (!filename || filename->empty())
        throw InputError(r.file, r.place, what + ": no \"string filename\"");
      const std::string path = resolveRelative(mainPath_, *filename);
      auto cached = plyCache_.find(path);
      if (cached == plyCache_.end()) {
        std::string bytes;
        try {
          bytes = files_.read(path);
        } catch (const InputError& e) {
          throw InputError(r.file, r.place, what + ": cannot read the PLY file: " + e.what());
        }
        cached = plyCache_.emplace(path, readPly(bytes, path)).first;
      }
      const PlyMesh& ply = cached->second;
      if (ply.skippedFaces > 0)
        warn("ply-ngon/" + path, r.file, r.place,
             what + ": " + std::to_string(ply.skippedFaces) +
                 " faces of other than 3 or 4 corners skipped (as pbrt-v4 skips them)");
      appendMesh({ply.positions, ply.normals, ply.uvs, ply.triangles, ply.quads}, r);
    } else if (r.type == "disk" || r.type == "cylinder") {
      quadric(r);
    } else if (r.type == "loopsubdiv") {
      throw InputError(r.file, r.place,
                       what +
                           ": subdivision surfaces are not supported (convert the mesh to a "
                           "trianglemesh or plymesh)");
    } else if (r.type == "curve") {
      warn("curve", r.file, r.place, what + ": curves are not rendered (skipped)");
      for (const PbrtParam& q : p.list()) q.used = true;
    } else {
      throw InputError(r.file, r.place, what + ": unknown shape");
    }
    warnUnused(what, p);
  }

  // Bilinear patches become two triangles each, exact for planar ones: warns at the first patch
  // whose fourth corner lies off the plane of the other three.
  void warnNonPlanar(const std::vector<Vec3>& p, const std::vector<std::array<uint32_t, 4>>& quads,
                     const ShapeRecord& r) {
    for (const auto& q : quads) {
      const Vec3 n = cross(p[q[1]] - p[q[0]], p[q[2]] - p[q[0]]);
      const float size = std::max(length(p[q[1]] - p[q[0]]), length(p[q[2]] - p[q[0]]));
      if (length(n) > 0 && std::fabs(dot(normalize(n), p[q[3]] - p[q[0]])) > 1e-4f * size)
        return warn("nonplanar", r.file, r.place,
                    "bilinearmesh: a non-planar patch approximated by two triangles");
    }
  }

  void quadric(ShapeRecord& r) {
    const PbrtParams& p = r.params;
    const float radius = float(p.number("radius", 1, 1e-20, kMaxCoordinate));
    const float phimax = float(p.number("phimax", 360, 0, 360));
    std::vector<Vec3> positions;
    const int n = kQuadricSegments;
    const float phi = phimax * kPi / 180;
    auto ring = [&](float rad, float z) {
      for (int i = 0; i <= n; ++i) {
        const float a = phi * float(i) / float(n);
        positions.push_back({rad * std::cos(a), rad * std::sin(a), z});
      }
    };
    if (r.type == "disk") {
      const float height = float(p.number("height", 0, -kMaxCoordinate, kMaxCoordinate));
      const float inner = float(p.number("innerradius", 0, 0, radius));
      ring(radius, height);
      ring(inner, height);
    } else {
      const float zmin = float(p.number("zmin", -1, -kMaxCoordinate, kMaxCoordinate));
      const float zmax = float(p.number("zmax", 1, -kMaxCoordinate, kMaxCoordinate));
      ring(radius, zmin);
      ring(radius, zmax);
    }
    // Quads between the two rings, counter-clockwise seen from +z for the disk (pbrt's disk
    // normal) and from outside for the cylinder.
    const uint32_t row = uint32_t(n + 1);
    std::vector<std::array<uint32_t, 4>> quads;
    for (uint32_t i = 0; i < uint32_t(n); ++i)
      quads.push_back(r.type == "disk" ? std::array{row + i, row + i + 1, i + 1, i}
                                       : std::array{i, i + 1, row + i + 1, row + i});
    warn("tessellated/" + r.type, r.file, r.place,
         "Shape \"" + r.type + "\": tessellated into " + std::to_string(2 * n) + " triangles");
    appendMesh({positions, {}, {}, {}, quads}, r);
  }

  void sphere(ShapeRecord& r) {
    const PbrtParams& p = r.params;
    const float radius = float(p.number("radius", 1, 1e-20, kMaxCoordinate));
    const float zmin = float(p.number("zmin", -radius, -kMaxCoordinate, kMaxCoordinate));
    const float zmax = float(p.number("zmax", radius, -kMaxCoordinate, kMaxCoordinate));
    const float phimax = float(p.number("phimax", 360, 0, 360));
    if (zmin > -radius || zmax < radius || phimax < 360)
      throw InputError(r.file, r.place,
                       "Shape \"sphere\": partial spheres (zmin, zmax, phimax) are not supported");
    const PbrtMatrix& m = r.state.ctm;
    const float sx = length(m.vector({1, 0, 0})), sy = length(m.vector({0, 1, 0})),
                sz = length(m.vector({0, 0, 1}));
    const float s = (sx + sy + sz) / 3;
    if (!(std::fabs(sx - s) <= 1e-4f * s && std::fabs(sy - s) <= 1e-4f * s &&
          std::fabs(sz - s) <= 1e-4f * s))
      throw InputError(r.file, r.place,
                       "Shape \"sphere\": under a non-uniform scale (an ellipsoid) it is not "
                       "supported");
    Sphere sphere;
    sphere.center = m.point(Vec3(0.0f));
    sphere.radius = radius * s;
    if (!isFinite(sphere.center) || !(maxComponent(abs(sphere.center)) <= kMaxCoordinate) ||
        !(sphere.radius <= kMaxCoordinate))
      throw InputError(r.file, r.place, "Shape \"sphere\": beyond ±1e17 after its transform");
    const Color emission = emissionOf(r.state, 4 * kPi * double(sphere.radius) * sphere.radius);
    if (!isBlack(emission) && (r.state.reverseOrientation != (m.determinant3() < 0)))
      warn("sphere-inward", r.file, r.place,
           "an emissive sphere with reversed orientation: strata's spheres emit outwards only");
    if (!isBlack(emission) && r.state.areaLight->twoSided)
      warn("sphere-twosided", r.file, r.place,
           "a twosided emissive sphere: strata's spheres emit outwards only (the inside is dark)");
    sphere.materialId = materialFor(r.state, emission, false);
    scene_.spheres.push_back(sphere);
  }

  // Appends a shape's triangles in world space. The front face (where an area light emits) is
  // pbrt-v4's: with per-vertex normals the side they point to, else the counter-clockwise side,
  // turned by ReverseOrientation and by a transform that swaps handedness (pbrt-v4's Triangle).
  void appendMesh(const MeshView& local, const ShapeRecord& r) {
    const PbrtMatrix& m = r.state.ctm;
    TriangleMesh& mesh = scene_.mesh;
    const uint32_t base = uint32_t(mesh.positions.size());
    const uint32_t normalBase = uint32_t(mesh.normals.size()), uvBase = uint32_t(mesh.uvs.size());
    // Reserved up front: a large PLY otherwise spends most of its load in regrowing copies.
    const size_t triangleCount = local.triangles.size() + 2 * local.quads.size();
    mesh.positions.reserve(base + local.positions.size());
    mesh.normals.reserve(normalBase + local.normals.size());
    mesh.uvs.reserve(uvBase + local.uvs.size());
    mesh.triangles.reserve(mesh.size() + triangleCount);
    mesh.materialIds.reserve(mesh.size() + triangleCount);
    if (!local.normals.empty()) mesh.normalIndices.reserve(mesh.size() + triangleCount);
    if (!local.uvs.empty()) mesh.uvIndices.reserve(mesh.size() + triangleCount);
    for (const Vec3& p : local.positions) mesh.positions.push_back(m.point(p));
    for (const Vec3& n : local.normals) {
      const Vec3 w = m.normal(n);
      mesh.normals.push_back(length(w) > 0 ? normalize(w) : Vec3(0.0f));
    }
    for (const Point2& uv : local.uvs) mesh.uvs.push_back(uv);
    std::vector<std::array<uint32_t, 3>> triangles(local.triangles.begin(), local.triangles.end());
    for (const auto& q : local.quads) {
      triangles.push_back({q[0], q[1], q[2]});
      triangles.push_back({q[0], q[2], q[3]});
    }
    const bool twoSided = r.state.areaLight && r.state.areaLight->twoSided;
    const bool perTriangle = r.state.areaLight && r.state.areaLight->power > 0;
    uint32_t material = perTriangle ? 0 : materialFor(r.state, emissionOf(r.state, 0), twoSided);
    const bool flip = r.state.reverseOrientation != (m.determinant3() < 0);
    for (const auto& t : triangles) {
      bool swap = flip;
      if (!local.normals.empty()) {
        const Vec3 a = mesh.positions[base + t[0]], b = mesh.positions[base + t[1]],
                   c = mesh.positions[base + t[2]];
        const Vec3 n = mesh.normals[normalBase + t[0]] + mesh.normals[normalBase + t[1]] +
                       mesh.normals[normalBase + t[2]];
        swap = dot(cross(b - a, c - a), n) < 0;
      }
      if (perTriangle) {
        // pbrt-v4's shape object: the triangle, or the bilinear patch (a quad's two triangles).
        const size_t i = size_t(&t - triangles.data()), first = local.triangles.size();
        const size_t lo = i < first ? i : i - (i - first) % 2, hi = i < first ? i + 1 : lo + 2;
        double area = 0;
        for (size_t k = lo; k < hi; ++k) {
          const auto& q = triangles[k];
          area += 0.5 *
                  double(length(cross(mesh.positions[base + q[1]] - mesh.positions[base + q[0]],
                                      mesh.positions[base + q[2]] - mesh.positions[base + q[0]])));
        }
        material =
            materialFor(r.state, emissionOf(r.state, std::isfinite(area) ? area : 0), twoSided);
      }
      const std::array<int, 3> order = swap ? std::array{0, 2, 1} : std::array{0, 1, 2};
      TriangleMesh::CornerAttributes attributes;
      TriangleMesh::Corners corners;
      for (size_t k = 0; k < 3; ++k) {
        const uint32_t v = t[size_t(order[k])];
        corners[k] = base + v;
        if (!local.normals.empty()) attributes.normals[k] = normalBase + v;
        if (!local.uvs.empty()) attributes.uvs[k] = uvBase + v;
      }
      if (!mesh.addTriangle(corners, material, attributes)) ++scene_.skippedDegenerateTriangles;
    }
    if (mesh.size() > kMaxTriangles)
      throw InputError(r.file, r.place,
                       "the scene exceeds " + std::to_string(kMaxTriangles) +
                           " triangles (instances are flattened)");
  }

  // ---- Camera, film, sampler, integrator --------------------------------------------------------

  struct Setup {
    std::string type;
    PbrtParams params;
    std::string file, place;
  };

  // pbrt-v4's RGBFilm::Create: "cropwindow" [x0 x1 y0 y1] in [0, 1] (clamped, either order) takes
  // the pixels [⌈x0·W⌉, ⌈x1·W⌉) × [⌈y0·H⌉, ⌈y1·H⌉); "pixelbounds" [x0 x1 y0 y1] names them, clipped
  // to the film; the crop window wins when both are given. The image is the window's size, as
  // pbrt-v4 writes it, seen through the whole film's camera (CameraDesc::crop).
  void crop(const PbrtParams& p) {
    Settings& s = scene_.settings;
    int x0 = 0, x1 = s.width, y0 = 0, y1 = s.height;
    const PbrtParam* bounds = p.numeric("pixelbounds", {"integer"}, 4);
    const PbrtParam* window = p.numeric("cropwindow", {"float"}, 4);
    if (bounds && bounds->numbers.size() != 4) PbrtParams::fail(*bounds, "expected 4 values");
    if (window && window->numbers.size() != 4) PbrtParams::fail(*window, "expected 4 values");
    if (window) {
      if (bounds) warnAt(*bounds, "both pixelbounds and cropwindow given: the crop window is used");
      const std::vector<double>& c = window->numbers;
      auto at = [](double a, double b, bool lower, int size) {
        const double v = std::clamp(lower ? std::min(a, b) : std::max(a, b), 0.0, 1.0);
        return int(std::ceil(size * v));
      };
      x0 = at(c[0], c[1], true, s.width);
      x1 = at(c[0], c[1], false, s.width);
      y0 = at(c[2], c[3], true, s.height);
      y1 = at(c[2], c[3], false, s.height);
    } else if (bounds) {
      const std::vector<double>& b = bounds->numbers;
      x0 = int(std::clamp(b[0], 0.0, double(s.width)));
      x1 = int(std::clamp(b[1], 0.0, double(s.width)));
      y0 = int(std::clamp(b[2], 0.0, double(s.height)));
      y1 = int(std::clamp(b[3], 0.0, double(s.height)));
    }
    if (!window && !bounds) return;
    if (!(x1 > x0 && y1 > y0))
      PbrtParams::fail(window ? *window : *bounds, "the window holds no pixel of the film");
    scene_.camera.crop = CameraDesc::Crop{s.width, s.height, x0, y0};
    s.width = x1 - x0;
    s.height = y1 - y0;
  }

  void finishCamera() {
    Settings& s = scene_.settings;
    s.width = 1280;
    s.height = 720;
    if (film_) {
      const PbrtParams& p = film_->params;
      tokenFile_ = film_->file;
      directivePlace_ = film_->place;
      if (film_->type != "rgb" && film_->type != "gbuffer")
        warn("film", film_->file, film_->place,
             "Film \"" + film_->type + "\": read as an RGB film");
      s.width = p.integer("xresolution", 1280, 1, kMaxFilmSide);
      s.height = p.integer("yresolution", 720, 1, kMaxFilmSide);
      if (static_cast<long long>(s.width) * s.height > kMaxFilmPixels)
        throw InputError(film_->file, film_->place,
                         "the film exceeds " + std::to_string(kMaxFilmPixels) + " pixels");
      crop(p);
      if (p.has("filename"))
        warn("filename", film_->file, film_->place,
             "Film \"filename\": strata writes where -o says (ignored)");
      p.find("filename");
      warnUnused("Film \"" + film_->type + "\"", p);
    }
    s.spp = 16;
    s.maxDepth = 5;
    if (sampler_) {
      const PbrtParams& p = sampler_->params;
      std::string name = sampler_->type;
      s.spp = p.integer("pixelsamples", 16, 1, kMaxSpp);
      if (name == "stratified") {
        const int x = p.integer("xsamples", 4, 1, 1 << 12),
                  y = p.integer("ysamples", 4, 1, 1 << 12);
        s.spp = std::min(x * y, kMaxSpp);
        p.find("jitter");
      }
      p.find("seed");
      p.find("randomize");
      const std::string mapped = name == "pmj02bn" || name == "zsobol"           ? "zsobol"
                                 : name == "independent" || name == "stratified" ? name
                                                                                 : "sobol";
      std::string chosen = mapped;
      if (samplerConfigProblem(chosen, {0, s.spp, {s.width, s.height}})) chosen = "sobol";
      if (chosen != name)
        warn("sampler", sampler_->file, sampler_->place,
             "Sampler \"" + name + "\": rendered with strata's " + chosen + " sampler");
      scene_.sampler = chosen;
      warnUnused("Sampler \"" + name + "\"", p);
    }
    if (integrator_) {
      const PbrtParams& p = integrator_->params;
      if (integrator_->type != "path" && integrator_->type != "volpath")
        warn("integrator", integrator_->file, integrator_->place,
             "Integrator \"" + integrator_->type + "\": rendered by strata's path tracer (mis)");
      s.maxDepth = p.integer("maxdepth", 5, 0, kMaxDepth);
      if (p.boolean("regularize", false))
        warn("regularize", integrator_->file, integrator_->place,
             "Integrator \"regularize\" is not read (ignored)");
      if (auto ls = p.string("lightsampler"); ls && *ls != "bvh")
        warn("lightsampler", integrator_->file, integrator_->place,
             "Integrator lightsampler \"" + *ls +
                 "\": strata selects lights with its own bvh "
                 "(--light-select changes it)");
      warnUnused("Integrator \"" + integrator_->type + "\"", p);
    }
    if (!filter_ || filter_->type != "box")
      warn("filter", filter_ ? filter_->file : mainPath_, filter_ ? filter_->place : "PixelFilter",
           "PixelFilter \"" + (filter_ ? filter_->type : std::string("gaussian")) +
               "\" (pbrt-v4's default is gaussian): strata box-filters each pixel");
    if (filter_) {
      filter_->params.find("xradius");
      filter_->params.find("yradius");
      warnUnused("PixelFilter \"" + filter_->type + "\"", filter_->params);
    }

    CameraDesc& c = scene_.camera;
    float fov = 90;
    if (camera_) {
      tokenFile_ = camera_->file;
      directivePlace_ = camera_->place;
      const PbrtParams& p = camera_->params;
      if (camera_->type != "perspective")
        throw InputError(camera_->file, camera_->place,
                         "Camera \"" + camera_->type +
                             "\": not supported (strata's camera is "
                             "perspective)");
      fov = float(p.number("fov", 90, 1e-3, 179));
      c.apertureRadius = float(p.number("lensradius", 0, 0, kMaxCoordinate));
      const float focal = float(p.number("focaldistance", 1e6, 1e-6, kMaxCoordinate));
      if (c.apertureRadius > 0) c.focusDistance = focal;
      if (p.has("screenwindow") || p.has("frameaspectratio"))
        warn("screenwindow", camera_->file, camera_->place,
             "Camera: screenwindow and frameaspectratio are not read");
      p.find("screenwindow");
      p.find("frameaspectratio");
      if (p.has("shutteropen") || p.has("shutterclose")) {
        p.find("shutteropen");
        p.find("shutterclose");
        warn("shutter", camera_->file, camera_->place,
             "Camera: the shutter has no effect (pbrt's animated transforms are not read)");
      }
      warnUnused("Camera \"perspective\"", p);
    }
    // fov spans the shorter axis of the whole film (pbrt-v4's PerspectiveCamera); strata's is
    // vertical.
    const double halfTan = std::tan(0.5 * fov * kPi / 180);
    const int fullWidth = c.crop ? c.crop->fullWidth : s.width;
    const int fullHeight = c.crop ? c.crop->fullHeight : s.height;
    c.fovYDegrees = fullWidth < fullHeight
                        ? float(2 * std::atan(halfTan * fullHeight / fullWidth) * 180 / kPi)
                        : fov;
    if (!(c.fovYDegrees < 179.9f)) c.fovYDegrees = 179.9f;
    const std::string file = camera_ ? camera_->file : mainPath_;
    const std::string place = camera_ ? camera_->place : "Camera";
    const auto worldFromCamera = cameraFromWorld_.inverse();
    if (!worldFromCamera) throw InputError(file, place, "the camera transform is singular");
    const Vec3 position = worldFromCamera->point(Vec3(0.0f));
    const Vec3 forward = worldFromCamera->vector({0, 0, 1});
    const Vec3 up = worldFromCamera->vector({0, 1, 0});
    const Vec3 right = worldFromCamera->vector({1, 0, 0});
    if (!isFinite(position) || !(maxComponent(abs(position)) <= kMaxCoordinate) ||
        !(length(forward) > 0) || !(length(up) > 0))
      throw InputError(file, place, "the camera transform is degenerate");
    c.position = position;
    c.lookAt = position + normalize(forward);
    c.up = normalize(up);
    if (cameraProblem({c.position, c.lookAt, c.up}) != CameraProblem::None)
      throw InputError(file, place, "the camera's up lies along its view direction");
    // strata's image right is forward × up; pbrt's is the camera's +x: where they disagree the
    // file's camera space is left-handed in world terms and pbrt shows the mirror image.
    c.mirrored = dot(cross(forward, up), right) < 0;
  }

  const FileSource& files_;
  std::string mainPath_;
  Scene& scene_;
  std::vector<std::unique_ptr<Source>> sources_;
  std::optional<std::pair<PbrtToken, std::string>> peeked_;  // the token, its file
  std::string tokenFile_, directivePlace_;
  GraphicsState state_;
  std::vector<GraphicsState> attributeStack_, transformStack_;
  std::map<std::string, PbrtMatrix> namedSystems_;
  std::map<std::string, int> namedMaterials_;
  std::map<std::string, ColorTexture> colorTextures_;
  std::map<std::string, float> floatTextures_;
  std::map<std::string, std::vector<ShapeRecord>> objects_;
  std::optional<std::string> currentObject_;
  std::map<std::string, PlyMesh> plyCache_;
  std::map<std::tuple<int, float, float, float, bool>, uint32_t> emissive_;
  int defaultMaterial_ = -1;
  int64_t texels_ = 0;
  std::set<std::string> warned_;
  PbrtMatrix cameraFromWorld_;
  std::optional<Setup> camera_, film_, sampler_, integrator_, filter_;
};

}  // namespace

bool isPbrtPath(const std::string& path) {
  const std::string ext = ".pbrt";
  return path.size() >= ext.size() &&
         std::equal(ext.rbegin(), ext.rend(), path.rbegin(),
                    [](char a, char b) { return a == std::tolower((unsigned char)b); });
}

Scene loadPbrtScene(const FileSource& files, const std::string& path) {
  Scene scene;
  scene.name = path;
  PbrtImporter(files, path, scene).run();
  return scene;
}

}  // namespace strata
