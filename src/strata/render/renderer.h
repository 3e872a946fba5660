// Drives the integrator over the film: progressive sample passes (1, 2, 4, … spp, capped), each
// pass over the whole image in parallel 16×16 tiles (oneTBB). After every pass the film holds a
// valid image of all passes so far. Pixel p's sample i always uses the random numbers of
// (seed, p, i), and a pixel's samples are added in index order, so the result is bit-identical
// for any thread count and any tile schedule.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>

#include "strata/image/film.h"
#include "strata/integrators/path_integrator.h"
#include "strata/scene/camera.h"

namespace strata {

struct RenderOptions {
  int spp = 16;
  uint64_t seed = 0;
  int threads = 0;  // 0: all cores
  int maxSamplesPerPass = 64;
};

// Live counters another thread may read while rendering (progress display).
struct RenderProgress {
  std::atomic<uint64_t> samplesDone{0};
  uint64_t samplesTotal = 0;
};

struct RenderStats {
  int spp = 0;  // samples per pixel completed
  uint64_t samples = 0;
  uint64_t rays = 0;
  double seconds = 0;
  int threads = 0;
  uint64_t droppedSamples = 0;  // non-finite or negative radiance samples, never added to the film
  uint64_t firstDroppedPixel = 0, firstDroppedSample = 0;  // valid when droppedSamples > 0
};

// The number of samples in pass k (0-based) after `done` samples of `target`: 1, 2, 4, … capped.
int samplesInPass(int passIndex, int done, int target, int maxPerPass);

RenderStats render(const Camera& camera, const PathIntegrator& integrator, Film& film,
                   const RenderOptions& options, RenderProgress* progress = nullptr);

}  // namespace strata
