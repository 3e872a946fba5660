#include "strata/render/renderer.h"

#include <tbb/blocked_range2d.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>

namespace strata {

int samplesInPass(int passIndex, int done, int target, int maxPerPass) {
  const int doubling = passIndex < 30 ? (1 << passIndex) : maxPerPass;
  return std::min({doubling, maxPerPass, target - done});
}

namespace {
// The dropped sample with the smallest (sample index, pixel) — deterministic whatever the threads.
struct FirstDropped {
  std::atomic<uint64_t> key{UINT64_MAX};
  uint64_t pixels = 0;
  void record(uint64_t pixel, uint64_t sample) {
    const uint64_t k = sample * pixels + pixel;
    uint64_t current = key.load();
    while (k < current && !key.compare_exchange_weak(current, k)) {
    }
  }
};
}  // namespace

RenderStats render(const Camera& camera, const PathIntegrator& integrator, Film& film,
                   const RenderOptions& options, RenderProgress* progress) {
  const auto start = std::chrono::steady_clock::now();
  const int threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
  // Allow more threads than cores when asked (determinism tests use 3 on 2 cores).
  tbb::global_control allow(tbb::global_control::max_allowed_parallelism, threads);
  tbb::task_arena arena(threads);
  std::atomic<uint64_t> rays{0}, dropped{0};
  FirstDropped firstDropped;
  firstDropped.pixels = uint64_t(film.width()) * film.height();
  const int width = film.width(), height = film.height();
  constexpr int kTile = 16;

  RenderStats stats;
  stats.threads = threads;
  for (int pass = 0; stats.spp < options.spp; ++pass) {
    const int first = stats.spp;
    const int count = samplesInPass(pass, first, options.spp, options.maxSamplesPerPass);
    arena.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range2d<int>(0, height, kTile, 0, width, kTile),
          [&](const tbb::blocked_range2d<int>& tile) {
            PathCounters counters;
            for (int y = tile.rows().begin(); y < tile.rows().end(); ++y)
              for (int x = tile.cols().begin(); x < tile.cols().end(); ++x) {
                const uint64_t pixelIndex = uint64_t(y) * width + x;
                PixelStats& pixel = film.at(x, y);
                for (int i = first; i < first + count; ++i) {
                  Sampler sampler(options.seed, pixelIndex, uint64_t(i));
                  const Ray ray = camera.generateRay(x, y, sampler.get2D());
                  const Color L = integrator.radiance(ray, sampler, counters);
                  // A NaN or negative sample would poison the pixel for good: drop and count it.
                  if (!isFinite(L) || minComponent(L) < 0) {
                    ++counters.droppedSamples;
                    firstDropped.record(pixelIndex, uint64_t(i));
                    continue;
                  }
                  pixel.add(L);
                }
              }
            rays += counters.rays;
            dropped += counters.droppedSamples;
            if (progress)
              progress->samplesDone += uint64_t(tile.rows().size()) * tile.cols().size() * count;
          },
          tbb::simple_partitioner());
    });
    stats.spp += count;
  }
  stats.samples = uint64_t(width) * height * stats.spp;
  stats.rays = rays;
  stats.droppedSamples = dropped;
  if (stats.droppedSamples > 0) {
    const uint64_t key = firstDropped.key.load();
    stats.firstDroppedPixel = key % (uint64_t(width) * height);
    stats.firstDroppedSample = key / (uint64_t(width) * height);
  }
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

}  // namespace strata
