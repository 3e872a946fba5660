// The live viewer's renders: one technique, or two side by side (split view), of one scene under
// one camera, rendered on a worker thread by the one renderer (driver/renderer.h) — the viewer is
// a front-end to it, not a second path tracer. Pixel p's sample i depends only on (seed, p, i),
// so a film brought to N spp in the viewer's passes holds the same numbers as `strata render
// --spp N`'s, whatever the pass sizes and threads.
//
// The worker renders in slices: one render() call of passes sized to about kPassSeconds each,
// ended after the first pass past kSliceSeconds; in split view the side with the less render time
// gets the next slice, so both get the same time (equal-time comparison). After a pass (the only
// moment the film is consistent) it publishes the film's mean as a frame, at most every
// kFrameSeconds; during a restart's first pass it publishes the tiles finished so far every
// kTileFrameSeconds (ViewFrame::partial). restart() sets the renderer's stop flag, which it checks
// before every tile, and the worker starts over with the new settings.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "strata/image/image.h"
#include "strata/render/render_scene.h"

namespace strata {

struct ViewFrame {
  Image image;              // the film's means and their variances (imageFromFilm)
  int spp = 0;              // every pixel's samples
  double seconds = 0;       // render time of this side since the restart
  uint64_t generation = 0;  // the restart it belongs to (ViewSession::restart's number)
  bool done = false;        // reached the settings' spp: nothing more is rendered
  // The first pass of a restart, shown tile by tile: its tiles finished so far over the last
  // image (spp 0). Without them a key's effect would wait for a whole spp of the film.
  bool partial = false;
  uint64_t samples() const { return uint64_t(spp) * image.width * image.height; }
};

class ViewSession {
 public:
  static constexpr double kPassSeconds = 0.05, kSliceSeconds = 0.2, kFrameSeconds = 0.1,
                          kTileFrameSeconds = 0.03;

  // `base`'s scene and ray-query structure are shared by every restart's render scenes.
  ViewSession(const RenderScene& base, int threads);
  ~ViewSession();
  ViewSession(const ViewSession&) = delete;
  ViewSession& operator=(const ViewSession&) = delete;

  // Starts accumulating anew: one film per settings (one side, or two for split view), all under
  // `camera` and of the same film size. Returns the restart's generation number.
  uint64_t restart(const std::vector<Settings>& sides, const CameraDesc& camera);

  // The newest frame of each side of the current restart (null where none is published yet).
  std::vector<std::shared_ptr<const ViewFrame>> frames() const;

 private:
  void work();

  const RenderScene& base_;
  const int threads_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::vector<Settings> sides_;
  CameraDesc camera_;
  uint64_t generation_ = 0;
  bool quit_ = false;
  std::vector<std::shared_ptr<const ViewFrame>> frames_;
  std::atomic<bool> stop_{false};  // RenderControl::stop: set by restart() and at a slice's end
  std::thread worker_;
};

}  // namespace strata
