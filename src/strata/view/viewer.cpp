#include "strata/view/viewer.h"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <sstream>

#include "strata/cli/signals.h"
#include "strata/core/error.h"
#include "strata/image/compare.h"
#include "strata/lights/light_samplers.h"
#include "strata/samplers/registry.h"
#include "strata/scene/loader.h"
#include "strata/view/camera_control.h"
#include "strata/view/view_session.h"
#include "strata/view/window.h"

namespace strata {

namespace {

using Clock = std::chrono::steady_clock;

constexpr const char* kHelp =
    "keys: 1-4 preset (reference bsdf nee mis) | n NEE | m MIS | l light selection | q sampler | "
    "+/- max depth | r roulette | v env sampling | u directions | s split (Tab: side keys "
    "change) | e error map | [ ] exposure | t tone curve | p print camera | F12/Ctrl-S save | "
    "mouse: left orbit, right pan, wheel zoom, drag the split line | Esc quit";

// The viewer's settings for a technique: render's (resolveSettings) with the viewer's spp — the
// given --spp, else no end; a sampler that fixes its spp in advance then needs --spp.
Settings viewSettings(const Scene& scene, const ViewArgs& args, const TechniqueArgs& technique) {
  RenderArgs r = args.render;
  r.technique = technique;
  if (!r.spp) {
    const std::string sampler = withTechnique(scene, technique).sampler;
    if (samplerNeedsFixedSpp(sampler))
      throw InputError("strata view", "",
                       fmt::format("the {} sampler fixes its spp in advance: start the viewer "
                                   "with --spp N to use it",
                                   sampler));
    r.spp = kMaxSpp;
  }
  return resolveSettings(scene, r);
}

TechniqueArgs parseSplit(const std::string& flags) {
  std::istringstream in(flags);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  TechniqueArgs t;
  parseTechniqueFlags(words, t, "--split '" + flags + "'");
  return t;
}

template <class T>
T nextAfter(const std::vector<T>& list, const T& current) {
  const auto it = std::find(list.begin(), list.end(), current);
  return it == list.end() || it + 1 == list.end() ? list.front() : *(it + 1);
}

// A switch given as its flag pair (--nee / --no-nee).
void setSwitch(bool& on, bool& off, bool value) {
  on = value;
  off = !value;
}

template <class Infos>
std::vector<std::string> namesOf(const Infos& infos) {
  std::vector<std::string> names;
  for (const auto& info : infos) names.emplace_back(info.name);
  return names;
}

// The technique after key `key` on a side whose settings are `s`, or none for a key that is not
// a technique switch.
std::optional<TechniqueArgs> switched(int key, TechniqueArgs t, const Settings& s) {
  switch (key) {
    case '1':
    case '2':
    case '3':
    case '4': {
      static const char* kPresets[] = {"reference", "bsdf", "nee", "mis"};
      TechniqueArgs preset;  // the preset's own switches; the depth is no part of a preset
      preset.integrator = kPresets[key - '1'];
      preset.maxDepth = t.maxDepth;
      return preset;
    }
    case 'n':
      setSwitch(t.nee, t.noNee, !s.nee);
      return t;
    case 'm':
      t.mis = nextAfter<MisMode>({MisMode::None, MisMode::Balance, MisMode::Power}, s.mis);
      return t;
    case 'l': {
      std::vector<std::string> names = namesOf(lightSamplerInfos());
      names.emplace_back(kRisLightSelect);
      t.lightSelect = nextAfter(names, s.lightSelect);
      return t;
    }
    case 'q':
      t.sampler = nextAfter(namesOf(samplerInfos()), s.sampler);
      return t;
    case '+':
    case '-':
      t.maxDepth = std::clamp(s.maxDepth + (key == '+' ? 1 : -1), 0, kMaxDepth);
      return t;
    case 'r':
      setSwitch(t.russianRoulette, t.noRussianRoulette, !s.russianRoulette);
      return t;
    case 'v':
      t.envSampling = s.envSampling == EnvironmentSampling::Importance
                          ? EnvironmentSampling::Uniform
                          : EnvironmentSampling::Importance;
      return t;
    case 'u':
      t.directions = s.directions == DirectionSampling::Bsdf ? DirectionSampling::Uniform
                                                             : DirectionSampling::Bsdf;
      return t;
    default:
      return std::nullopt;
  }
}

struct Side {
  TechniqueArgs technique;
  Settings settings;
};

class Viewer {
 public:
  explicit Viewer(ViewArgs& args)
      : args_(args),
        loaded_(loadSceneByPathOrName(args.render.scene)),
        sides_(initialSides(args, loaded_)),
        scene_(std::move(loaded_), sides_[0].settings) {}

  int run();

 private:
  static std::vector<Side> initialSides(const ViewArgs& args, const Scene& scene) {
    std::vector<Side> sides = {
        {args.render.technique, viewSettings(scene, args, args.render.technique)}};
    if (!args.split.empty()) {
      const TechniqueArgs b = parseSplit(args.split);
      sides.push_back({b, viewSettings(scene, args, b)});
    }
    return sides;
  }
  const Settings& film() const { return sides_[0].settings; }
  void restart(const InputEvent* cause);
  void onKey(const InputEvent& e);
  void onPointer(const InputEvent& e);
  void save();
  std::vector<uint8_t> compose(const std::vector<std::shared_ptr<const ViewFrame>>& frames) const;
  std::string title(const std::vector<std::shared_ptr<const ViewFrame>>& frames) const;

  ViewArgs& args_;
  Scene loaded_;  // moved into scene_; only its settings' defaults are read before
  std::vector<Side> sides_;
  RenderScene scene_;
  std::optional<Image> reference_;
  std::unique_ptr<ViewSession> session_;
  CameraDesc camera_;
  bool cameraMoved_ = false;
  size_t active_ = 0;  // the side keys change
  DisplayTransform display_;
  bool errorMap_ = false, help_ = false, displayDirty_ = true;
  int splitX_ = 0;
  bool draggingSplit_ = false;
  uint64_t generation_ = 0;
  Clock::time_point causeTime_;  // of the input that made generation_
  bool timingPending_ = false, announced_ = false;
  std::optional<double> firstTilesMs_;  // of the restart timingPending_ waits for
  std::string message_;  // a refused switch, shown in the title until the next change
};

void Viewer::restart(const InputEvent* cause) {
  std::vector<Settings> settings;
  for (const Side& s : sides_) settings.push_back(s.settings);
  generation_ = session_->restart(settings, camera_);
  announced_ = false;
  timingPending_ = cause != nullptr && args_.timings;
  firstTilesMs_.reset();
  if (cause) causeTime_ = cause->time;
}

void Viewer::onKey(const InputEvent& e) {
  if (e.key == keys::kF12 || (e.ctrl && e.key == 's')) {
    save();
    std::fflush(stdout);
    return;
  }
  Side& side = sides_[active_];
  if (const std::optional<TechniqueArgs> t = switched(e.key, side.technique, side.settings)) {
    try {
      const Settings s = viewSettings(scene_.scene(), args_, *t);
      side = {*t, s};
      message_.clear();
      restart(&e);
    } catch (const InputError& error) {
      message_ = error.what();
      fmt::print(stderr, "strata: {}\n", message_);
    }
    displayDirty_ = true;
    return;
  }
  switch (e.key) {
    case 's':
      if (sides_.size() == 2) {
        sides_.pop_back();
        active_ = 0;
      } else {
        sides_.push_back(sides_[0]);
        splitX_ = film().width / 2;
      }
      restart(&e);
      break;
    case keys::kTab:
      active_ = (active_ + 1) % sides_.size();
      break;
    case 'e':
      if (reference_)
        errorMap_ = !errorMap_;
      else
        message_ = "no error map without --reference";
      break;
    case ']':
      display_.exposure = std::min(display_.exposure + 0.5, 30.0);
      break;
    case '[':
      display_.exposure = std::max(display_.exposure - 0.5, -30.0);
      break;
    case 't':
      display_.curve = display_.curve == ToneCurve::Clamp ? ToneCurve::Aces : ToneCurve::Clamp;
      break;
    case 'h':
      help_ = !help_;
      if (help_) fmt::print("{}\n", kHelp);
      break;
    case 'p':
      fmt::print("{}\n", cameraJson(camera_));
      break;
    default:
      break;
  }
  std::fflush(stdout);
  displayDirty_ = true;
}

void Viewer::onPointer(const InputEvent& e) {
  constexpr int kLeft = 1, kMiddle = 2, kRight = 3;
  if (e.kind == InputEvent::Kind::Press && e.button == kLeft && sides_.size() == 2 &&
      std::abs(e.x - splitX_) <= 6)
    draggingSplit_ = true;
  if (e.kind == InputEvent::Kind::Release && e.button == kLeft) draggingSplit_ = false;
  if (e.kind == InputEvent::Kind::Move && draggingSplit_) {
    splitX_ = std::clamp(e.x, 0, film().width);
    displayDirty_ = true;
    return;
  }
  bool moved = false;
  if (e.kind == InputEvent::Kind::Move && (e.buttons & (1u << (kLeft - 1)))) {
    orbitCamera(camera_, -0.005f * float(e.dx), -0.005f * float(e.dy));
    moved = true;
  } else if (e.kind == InputEvent::Kind::Move &&
             (e.buttons & ((1u << (kRight - 1)) | (1u << (kMiddle - 1))))) {
    panCamera(camera_, float(e.dx), float(e.dy), film().height);
    moved = true;
  } else if (e.kind == InputEvent::Kind::Wheel && e.wheel != 0) {
    dollyCamera(camera_, std::pow(0.9f, e.wheel));
    moved = true;
  }
  if (moved) {
    cameraMoved_ = true;
    restart(&e);
  }
}

// path with `suffix` before its extension: out/box.exr, "-b" → out/box-b.exr.
std::string withSuffix(const std::string& path, const std::string& suffix) {
  const std::filesystem::path p(path);
  return (p.parent_path() / (p.stem().string() + suffix + p.extension().string())).string();
}

void Viewer::save() {
  const auto frames = session_->frames();
  std::vector<std::string> outputs = args_.render.outputs;
  if (outputs.empty()) {
    const std::string base = "out/" + sceneBaseName(scene_.scene().name) + "-view";
    outputs = {base + ".exr", base + ".png"};
    std::filesystem::create_directories("out");
  }
  for (size_t k = 0; k < frames.size(); ++k) {
    if (!frames[k] || frames[k]->partial) {
      fmt::print(stderr, "strata: view: nothing to save yet: the first pass is not finished\n");
      continue;
    }
    const ViewFrame& f = *frames[k];
    RenderStats stats;
    stats.spp = stats.sppMax = f.spp;
    stats.seconds = f.seconds;
    stats.interrupted = !f.done;
    Image image = f.image;
    image.metadata = imageMetadata(scene_.scene(), sides_[k].settings, stats, 1, args_.render.spp);
    if (cameraMoved_) image.metadata["camera"] = "{" + cameraJson(camera_) + "}";
    std::string written;
    try {
      for (const std::string& out : outputs) {
        const std::string path = k == 0 ? out : withSuffix(out, "-b");
        writeImage(image, path, display_);
        written += (written.empty() ? "" : ", ") + path;
      }
      fmt::print("strata view: wrote {} ({} spp)\n", written, f.spp);
    } catch (const InputError& error) {
      message_ = error.what();
      fmt::print(stderr, "strata: error: {}\n", message_);
    }
  }
}

std::vector<uint8_t> Viewer::compose(
    const std::vector<std::shared_ptr<const ViewFrame>>& frames) const {
  const int w = film().width, h = film().height;
  std::vector<uint8_t> out(size_t(w) * h * 3, 0);
  auto bytesOf = [&](const ViewFrame& f) {
    return errorMap_ ? displayBytes(relMseHeatmap(f.image, *reference_))
                     : displayBytes(f.image, display_);
  };
  for (size_t k = 0; k < frames.size(); ++k) {
    if (!frames[k]) continue;
    const std::vector<uint8_t> bytes = bytesOf(*frames[k]);
    const int from = k == 0 ? 0 : splitX_, to = k == 0 && frames.size() == 2 ? splitX_ : w;
    for (int y = 0; y < h; ++y)
      std::copy(bytes.begin() + (size_t(y) * w + from) * 3,
                bytes.begin() + (size_t(y) * w + to) * 3, out.begin() + (size_t(y) * w + from) * 3);
  }
  if (frames.size() == 2 && splitX_ < w)
    for (int y = 0; y < h; ++y) std::fill_n(out.begin() + (size_t(y) * w + splitX_) * 3, 3, 255);
  if (errorMap_) {
    // The colour bar: relMSE 1e-4 (left) to 10 (right) on the heat map's log scale, a white tick
    // at each decade.
    const int barHeight = std::min(12, h / 8);
    Image bar;
    bar.width = w;
    bar.height = 1;
    for (int x = 0; x < w; ++x) {
      const double decades = 5.0 * x / std::max(1, w - 1);
      const std::array<float, 3> c = relMseColour(std::pow(10.0, decades - 4));
      bar.rgb.insert(bar.rgb.end(), c.begin(), c.end());
    }
    std::vector<uint8_t> row = displayBytes(bar);
    for (int d = 0; d <= 5; ++d)
      std::fill_n(row.begin() + std::min(w - 1, d * (w - 1) / 5) * 3, 3, 255);
    for (int y = h - barHeight; y < h; ++y)
      std::copy(row.begin(), row.end(), out.begin() + size_t(y) * w * 3);
  }
  return out;
}

std::string Viewer::title(const std::vector<std::shared_ptr<const ViewFrame>>& frames) const {
  if (help_) return kHelp;
  std::string t = "strata view " + scene_.scene().name;
  for (size_t k = 0; k < sides_.size(); ++k) {
    t += sides_.size() == 2 ? (k == 0 ? " | A" : " | B") : " |";
    if (sides_.size() == 2 && k == active_) t += "*";
    t += ": " + flagsLabel(techniqueFlags(sides_[k].technique));
    if (k < frames.size() && frames[k] && frames[k]->partial) t += " | first pass: tiles";
    if (k < frames.size() && frames[k] && !frames[k]->partial) {
      const ViewFrame& f = *frames[k];
      t += fmt::format(" | {} spp{}, {:.2f} M samples/s, {:.1f} s", f.spp, f.done ? " (done)" : "",
                       f.seconds > 0 ? f.samples() / f.seconds * 1e-6 : 0.0, f.seconds);
      if (reference_)
        t += fmt::format(", relMSE {:.4g}", compareImages(f.image, *reference_).relMse);
    }
  }
  t += fmt::format(" | EV {:+.1f} {}", display_.exposure, nameOf(kToneCurveNames, display_.curve));
  if (errorMap_) t += " | error map: relMSE 1e-4 (left of the bar) to 10, a tick a decade";
  if (!message_.empty()) t += " | " + message_;
  return t + " | h: keys";
}

int Viewer::run() {
  const Settings& s = film();
  camera_ = scene_.scene().camera;
  display_ = args_.render.display;
  splitX_ = s.width / 2;
  if (!args_.reference.empty()) {
    reference_ = readExr(args_.reference);
    if (reference_->width != s.width || reference_->height != s.height)
      throw InputError(args_.reference, "",
                       fmt::format("the reference is {}x{}, the film {}x{} (--size, --width, "
                                   "--height)",
                                   reference_->width, reference_->height, s.width, s.height));
  }
  Window window("strata view " + scene_.scene().name, s.width, s.height);
  const SignalGuard signals;
  session_ = std::make_unique<ViewSession>(scene_, args_.render.threads.value_or(0));
  restart(nullptr);
  std::vector<std::shared_ptr<const ViewFrame>> shown;
  for (;;) {
    InputEvent e;
    for (int wait = 15; window.nextEvent(e, wait); wait = 0) {
      if (e.kind == InputEvent::Kind::Quit ||
          (e.kind == InputEvent::Kind::Key && e.key == keys::kEscape))
        return kExitOk;
      if (e.kind == InputEvent::Kind::Key)
        onKey(e);
      else
        onPointer(e);
    }
    if (gStopRequested) return kExitInterrupted;
    const auto frames = session_->frames();
    if (frames == shown && !displayDirty_) continue;
    window.show(compose(frames));
    window.setTitle(title(frames));
    shown = frames;
    displayDirty_ = false;
    const auto ms = [&] {
      return std::chrono::duration<double, std::milli>(Clock::now() - causeTime_).count();
    };
    if (timingPending_ && !firstTilesMs_ &&
        std::any_of(frames.begin(), frames.end(),
                    [&](const auto& f) { return f && f->generation == generation_; }))
      firstTilesMs_ = ms();
    const bool complete = std::all_of(frames.begin(), frames.end(), [&](const auto& f) {
      return f && f->generation == generation_ && !f->partial;
    });
    if (complete && timingPending_) {
      fmt::print(
          "strata view: {:.0f} ms from the input to the first tiles of the new settings on "
          "screen, {:.0f} ms to the first full frame\n",
          firstTilesMs_.value_or(ms()), ms());
      timingPending_ = false;
    }
    if (complete && !announced_ &&
        std::all_of(frames.begin(), frames.end(), [](const auto& f) { return f->done; })) {
      std::string what, rates;
      for (size_t k = 0; k < frames.size(); ++k) {
        const ViewFrame& f = *frames[k];
        what += fmt::format("{}{}", k ? "; " : "", flagsLabel(techniqueFlags(sides_[k].technique)));
        rates += fmt::format("{}{:.2f} s, {:.3f} M samples/s", k ? "; " : "", f.seconds,
                             f.samples() / f.seconds * 1e-6);
      }
      fmt::print("strata view: reached {} spp: {} ({})\n", frames[0]->spp, what, rates);
      announced_ = true;
    }
    std::fflush(stdout);
  }
}

}  // namespace

int runViewer(ViewArgs& args) {
  Viewer viewer(args);
  return viewer.run();
}

}  // namespace strata
