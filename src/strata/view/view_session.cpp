#include "strata/view/view_session.h"

#include <algorithm>
#include <chrono>

#include "strata/driver/renderer.h"

namespace strata {

namespace {

using Clock = std::chrono::steady_clock;

double secondsBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

ViewSession::ViewSession(const RenderScene& base, int threads)
    : base_(base), threads_(threads), worker_([this] { work(); }) {}

ViewSession::~ViewSession() {
  {
    std::lock_guard lock(mutex_);
    quit_ = true;
    stop_ = true;
  }
  wake_.notify_all();
  worker_.join();
}

uint64_t ViewSession::restart(const std::vector<Settings>& sides, const CameraDesc& camera) {
  uint64_t generation;
  {
    std::lock_guard lock(mutex_);
    sides_ = sides;
    camera_ = camera;
    generation = ++generation_;
    frames_.assign(sides.size(), nullptr);
    stop_ = true;
  }
  wake_.notify_all();
  return generation;
}

std::vector<std::shared_ptr<const ViewFrame>> ViewSession::frames() const {
  std::lock_guard lock(mutex_);
  return frames_;
}

void ViewSession::work() {
  struct Side {
    std::unique_ptr<RenderScene> scene;
    Film film;
    double seconds = 0;  // render time since the restart
    bool shown = false;  // a frame of it is published
  };
  // Per side: the last full frame published, the ground the next restart's tiles cover.
  std::vector<std::shared_ptr<const ViewFrame>> lastFrames;
  std::vector<Side> sides;
  std::vector<double> secondsPerSpp;  // per side, kept across restarts: the next pass's size
  uint64_t built = 0;
  auto unfinished = [&](const Side& s) {
    return s.film.minSamples() < uint64_t(s.scene->settings().spp);
  };
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] {
      return quit_ || generation_ != built || std::any_of(sides.begin(), sides.end(), unfinished);
    });
    if (quit_) return;
    if (generation_ != built) {
      built = generation_;
      sides.clear();
      for (const Settings& s : sides_)
        sides.push_back(
            {std::make_unique<RenderScene>(base_, s, camera_), Film(s.width, s.height)});
      secondsPerSpp.resize(std::max(secondsPerSpp.size(), sides.size()), 0.0);
      lastFrames.resize(std::max(lastFrames.size(), sides.size()));
      continue;  // the restart may have finished nothing: wait for work again
    }
    stop_ = false;
    size_t k = sides.size();
    for (size_t i = 0; i < sides.size(); ++i)
      if (unfinished(sides[i]) && (k == sides.size() || sides[i].seconds < sides[k].seconds)) k = i;
    lock.unlock();

    Side& side = sides[k];
    const Settings& settings = side.scene->settings();
    RenderControl control;
    control.threads = threads_;
    control.stop = &stop_;
    control.maxSamplesPerPass =
        secondsPerSpp[k] > 0 ? std::clamp(int(kPassSeconds / secondsPerSpp[k]), 1, 64) : 1;
    const Clock::time_point sliceStart = Clock::now();
    Clock::time_point lastFrame = sliceStart, passStart = sliceStart;
    uint64_t sppBefore = side.film.minSamples();
    std::mutex tileMutex;  // tiles finish concurrently
    Image tiles;
    Clock::time_point lastTiles = sliceStart;
    control.afterPass = [&](const Film& film) {
      const Clock::time_point now = Clock::now();
      const uint64_t spp = film.minSamples();
      if (spp > sppBefore)
        secondsPerSpp[k] = secondsBetween(passStart, now) / double(spp - sppBefore);
      const bool sliceOver = secondsBetween(sliceStart, now) >= kSliceSeconds;
      const bool done = spp >= uint64_t(settings.spp);
      // Every pass ending a slice publishes, so the other side's turn starts from a shown frame.
      if (sliceOver || done || !side.shown || secondsBetween(lastFrame, now) >= kFrameSeconds) {
        auto frame = std::make_shared<ViewFrame>();
        frame->image = imageFromFilm(film);
        frame->spp = int(spp);
        frame->seconds = side.seconds + secondsBetween(sliceStart, now);
        frame->generation = built;
        frame->done = done;
        std::lock_guard tileLock(tileMutex);
        std::lock_guard guard(mutex_);
        lastFrames[k] = frame;
        if (generation_ == built) frames_[k] = std::move(frame);
        side.shown = true;
        lastFrame = Clock::now();
      }
      if (sliceOver) stop_ = true;
      sppBefore = spp;
      passStart = Clock::now();
    };
    // Until a full frame of this restart is shown, finished tiles are shown over the last image.
    if (!side.shown) {
      if (lastFrames[k]) {
        tiles.rgb = lastFrames[k]->image.rgb;
      } else {
        tiles.rgb.assign(size_t(settings.width) * settings.height * 3, 0.0f);
      }
      tiles.width = settings.width;
      tiles.height = settings.height;
      control.afterTile = [&](const Film& film, int x0, int y0, int x1, int y1) {
        std::lock_guard tileLock(tileMutex);
        if (side.shown) return;
        for (int y = y0; y < y1; ++y)
          for (int x = x0; x < x1; ++x)
            for (int c = 0; c < 3; ++c)
              tiles.rgb[3 * (size_t(y) * settings.width + x) + c] = float(film.at(x, y).mean[c]);
        const Clock::time_point now = Clock::now();
        if (secondsBetween(lastTiles, now) < kTileFrameSeconds) return;
        lastTiles = now;
        auto frame = std::make_shared<ViewFrame>();
        frame->image = tiles;
        frame->seconds = side.seconds + secondsBetween(sliceStart, now);
        frame->generation = built;
        frame->partial = true;
        std::lock_guard guard(mutex_);
        if (generation_ == built) frames_[k] = std::move(frame);
      };
    }
    render(*side.scene, side.film, control);
    side.seconds += secondsBetween(sliceStart, Clock::now());
    lock.lock();
  }
}

}  // namespace strata
